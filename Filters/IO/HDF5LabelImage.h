// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file HDF5LabelImage.h
 * Label images stored in HDF5 files, the layout PlantSeg writes, without VTK: listing the
 * datasets of a file, choosing the label dataset, and reading it.
 *
 * The layout: a 3-D integer dataset (often "segmentation" or "label"), stored z, y, x (C order,
 * x varying fastest), with an optional attribute `element_size_um` of three numbers, the voxel
 * size in z, y, x order. Read in C order, the values are already in VTK's order (x fastest), so
 * nothing is transposed: only the dimensions and the voxel size are reversed.
 *
 * Every call keeps HDF5 from printing its error stack while it works (and restores the caller's
 * printing after), and turns HDF5's failures into one message.
 */
#ifndef HDF5LabelImage_h
#define HDF5LabelImage_h

#include "TissueMeshFiltersModule.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tissuemesh
{
namespace hdf5
{
/// How a dataset's values are stored.
enum class ValueKind
{
  Unsigned,
  Signed,
  Float,
  Other ///< strings, compounds, ...: never a label image
};

/// One dataset of a file.
struct TISSUEMESHFILTERS_EXPORT Dataset
{
  std::string Path;                  ///< full path inside the file, e.g. "/segmentation"
  std::vector<std::uint64_t> Shape;  ///< dimensions in the file's order (z, y, x for 3-D)
  ValueKind Kind = ValueKind::Other; ///< value class
  int BytesPerValue = 0;             ///< 1, 2, 4 or 8 for numbers

  /// A 3-D dataset of integers.
  bool IsLabelImage() const;
  /// Its base name suggests labels: contains "label", "seg" or "cell" (any case).
  bool NameSuggestsLabels() const;
  /// "uint16", "int32", "float32", ... for messages.
  std::string TypeName() const;
};

/// What the reader hands VTK: the image in VTK's order.
struct TISSUEMESHFILTERS_EXPORT Image
{
  Dataset Source;                                      ///< the dataset read
  std::array<std::int64_t, 3> Dimensions{ { 0, 0, 0 } }; ///< x, y, z
  std::array<double, 3> Spacing{ { 1.0, 1.0, 1.0 } };    ///< x, y, z (from element_size_um)
  bool SpacingFromFile = false;                        ///< element_size_um was present
  std::vector<std::string> Warnings;                   ///< usable but worth saying
};

/// 1 when `name` is an HDF5 file (by its signature), 0 otherwise. Quiet.
TISSUEMESHFILTERS_EXPORT bool IsHDF5File(const std::string& name);

/// Every dataset of the file in HDF5's name order (groups walked depth first). On failure
/// returns false and sets `error`.
TISSUEMESHFILTERS_EXPORT bool ListDatasets(
  const std::string& name, std::vector<Dataset>& datasets, std::string& error);

/// The index of the first 3-D integer dataset whose name suggests labels, or -1.
TISSUEMESHFILTERS_EXPORT int ChooseLabelDataset(const std::vector<Dataset>& datasets);

/// Finds `path` ("/a/b" or "a/b") in `datasets`; -1 when absent.
TISSUEMESHFILTERS_EXPORT int FindDataset(
  const std::vector<Dataset>& datasets, const std::string& path);

/// Looks at the file and picks the dataset to read: `path`, or the automatic choice when it is
/// empty. Fills `image` (dimensions, spacing) without reading the values. False and `error` when
/// the file cannot be opened, the dataset is absent, not 3-D, or not of integers.
TISSUEMESHFILTERS_EXPORT bool DescribeImage(
  const std::string& name, const std::string& path, Image& image, std::string& error);

/// Gives the memory for `bytes` bytes of values, or nullptr.
using Allocator = std::function<void*(std::uint64_t bytes)>;

/// Reads the values of image.Source (as DescribeImage filled it) into memory from `allocate`,
/// in the machine's byte order, x fastest. False and `error` when HDF5 cannot read them (a
/// truncated or damaged file) or the memory cannot be had.
TISSUEMESHFILTERS_EXPORT bool ReadValues(
  const std::string& name, const Image& image, const Allocator& allocate, std::string& error);
} // namespace hdf5
} // namespace tissuemesh

#endif
