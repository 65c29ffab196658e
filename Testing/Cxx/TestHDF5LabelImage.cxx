// SPDX-License-Identifier: BSD-3-Clause
// The VTK-free HDF5 label-image core: which dataset is a label image, which one the reader picks
// by default or by name, and the errors for files that are not HDF5. Files with datasets are
// written by h5py in Testing/Python/test_hdf5_reader.py.
#include "HDF5LabelImage.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace h5 = tissuemesh::hdf5;

namespace
{
h5::Dataset Make(const std::string& path, std::vector<std::uint64_t> shape, h5::ValueKind kind,
  int bytes)
{
  h5::Dataset d;
  d.Path = path;
  d.Shape = std::move(shape);
  d.Kind = kind;
  d.BytesPerValue = bytes;
  return d;
}
} // namespace

TEST(HDF5LabelImage, LabelImagesAre3DIntegers)
{
  EXPECT_TRUE(Make("/s", { 4, 5, 6 }, h5::ValueKind::Unsigned, 2).IsLabelImage());
  EXPECT_TRUE(Make("/s", { 4, 5, 6 }, h5::ValueKind::Signed, 8).IsLabelImage());
  EXPECT_FALSE(Make("/s", { 4, 5, 6 }, h5::ValueKind::Float, 4).IsLabelImage());
  EXPECT_FALSE(Make("/s", { 4, 5 }, h5::ValueKind::Unsigned, 2).IsLabelImage());
  EXPECT_FALSE(Make("/s", { 2, 4, 5, 6 }, h5::ValueKind::Unsigned, 2).IsLabelImage());
  EXPECT_FALSE(Make("/s", { 4, 5, 6 }, h5::ValueKind::Other, 16).IsLabelImage());
  EXPECT_EQ(Make("/s", { 1 }, h5::ValueKind::Signed, 4).TypeName(), "int32");
  EXPECT_EQ(Make("/s", { 1 }, h5::ValueKind::Float, 8).TypeName(), "float64");
}

TEST(HDF5LabelImage, NamesThatSuggestLabels)
{
  for (const char* path : { "/segmentation", "/label", "/Labels", "/volumes/labels",
         "/cells", "/predictions_seg" })
  {
    EXPECT_TRUE(Make(path, { 2, 2, 2 }, h5::ValueKind::Unsigned, 1).NameSuggestsLabels())
      << path;
  }
  // Only the dataset's own name counts, not its group's.
  for (const char* path : { "/raw", "/predictions", "/labels/raw", "/image" })
  {
    EXPECT_FALSE(Make(path, { 2, 2, 2 }, h5::ValueKind::Unsigned, 1).NameSuggestsLabels())
      << path;
  }
}

TEST(HDF5LabelImage, DefaultChoiceIsTheFirst3DIntegerLabelDataset)
{
  const std::vector<h5::Dataset> file = {
    Make("/label", { 4, 5 }, h5::ValueKind::Unsigned, 2),          // 2-D
    Make("/predictions", { 4, 5, 6 }, h5::ValueKind::Float, 4),    // floats
    Make("/raw", { 4, 5, 6 }, h5::ValueKind::Unsigned, 2),         // integers, not labels
    Make("/segfloat", { 4, 5, 6 }, h5::ValueKind::Float, 4),       // labels' name, floats
    Make("/segmentation", { 4, 5, 6 }, h5::ValueKind::Unsigned, 4),
    Make("/zlabels", { 4, 5, 6 }, h5::ValueKind::Unsigned, 2),
  };
  EXPECT_EQ(h5::ChooseLabelDataset(file), 4);
  const std::vector<h5::Dataset> none = { file[0], file[1], file[2], file[3] };
  EXPECT_EQ(h5::ChooseLabelDataset(none), -1);
  EXPECT_EQ(h5::ChooseLabelDataset({}), -1);
}

TEST(HDF5LabelImage, FindDatasetWithOrWithoutTheLeadingSlash)
{
  const std::vector<h5::Dataset> file = { Make("/raw", { 1, 1, 1 }, h5::ValueKind::Unsigned, 1),
    Make("/volumes/labels", { 1, 1, 1 }, h5::ValueKind::Unsigned, 1) };
  EXPECT_EQ(h5::FindDataset(file, "volumes/labels"), 1);
  EXPECT_EQ(h5::FindDataset(file, "/volumes/labels"), 1);
  EXPECT_EQ(h5::FindDataset(file, "/raw"), 0);
  EXPECT_EQ(h5::FindDataset(file, "labels"), -1);
}

TEST(HDF5LabelImage, FilesThatAreNotHDF5)
{
  const std::string garbage = testing::TempDir() + "tissuemesh-not-hdf5.h5";
  {
    std::ofstream out(garbage, std::ios::binary);
    out << std::string(4096, 'x');
  }
  EXPECT_FALSE(h5::IsHDF5File(garbage));
  h5::Image image;
  std::string error;
  EXPECT_FALSE(h5::DescribeImage(garbage, "", image, error));
  EXPECT_EQ(error, "not an HDF5 file");
  std::remove(garbage.c_str());

  error.clear();
  EXPECT_FALSE(h5::IsHDF5File(garbage));
  EXPECT_FALSE(h5::DescribeImage(garbage, "segmentation", image, error));
  EXPECT_EQ(error, "the file does not exist or cannot be read");
}
