// SPDX-License-Identifier: BSD-3-Clause
// What the label image readers share around their file formats: the information they announce,
// the start of their RequestData, and the image their voxels become.
#ifndef LabelImageOutput_h
#define LabelImageOutput_h

#include <array>
#include <cstdint>

class vtkAlgorithm;
class vtkImageData;
class vtkInformation;
class vtkInformationVector;

namespace tissuemesh
{
/// The VTK array type of values of `bytes` bytes (1, 2, 4 or 8), signed or not, or floating
/// point (4 or 8 bytes); VTK_VOID for any other size.
int LabelValueVTKType(int bytes, bool isSigned, bool isFloat);

/// RequestInformation of a readable image: the whole extent of `dimensions` voxels at the
/// origin, its spacing, and its one scalar array.
void SetLabelImageInformation(vtkInformation* outInfo, const std::array<int64_t, 3>& dimensions,
  const double spacing[3], const char* arrayName, int vtkType);

/// RequestInformation of an image that cannot be read: an empty whole extent, so that no stale
/// image survives (the error is reported once, by the reader).
void SetEmptyLabelImageInformation(vtkInformation* outInfo);

/// The voxels being read: a malloc'd block that the image's array adopts at the end, freed
/// if the read fails first.
struct VoxelBuffer
{
  void* Data = nullptr;
  VoxelBuffer() = default;
  VoxelBuffer(const VoxelBuffer&) = delete;
  VoxelBuffer& operator=(const VoxelBuffer&) = delete;
  ~VoxelBuffer();
  /// Grows (or first allocates) the block to `bytes`, keeping its contents (realloc: large
  /// blocks are remapped, not copied); nullptr when that fails.
  void* Resize(std::uint64_t bytes);
};

/// The start of a reader's RequestData: empties the output image (returned in `output`) and,
/// when there is something to read, announces `progressText` at progress 0 and returns true.
/// Otherwise `result` is what RequestData returns: 0 without an output image (an error is
/// reported), 1 after an error RequestInformation already reported (`informationFailed`) or on
/// pieces other than 0 (the whole image goes to piece 0, PieceRequest.h).
bool BeginLabelImageRead(vtkAlgorithm* reader, vtkInformationVector* outputVector,
  bool informationFailed, const char* progressText, vtkImageData*& output, int& result);

/// The end of a successful read: the image of `dimensions` voxels at the origin with the given
/// spacing, its scalars an array `arrayName` of `vtkType` that adopts the buffer's block (its
/// cached value range set, so that ParaView's data information does not scan it again).
void SetLabelImageVoxels(vtkImageData* output, VoxelBuffer& buffer, int vtkType,
  const std::array<int64_t, 3>& dimensions, const double spacing[3], const char* arrayName);
} // namespace tissuemesh

#endif
