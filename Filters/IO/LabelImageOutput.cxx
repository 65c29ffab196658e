// SPDX-License-Identifier: BSD-3-Clause
#include "LabelImageOutput.h"

#include "ArrayRanges.h"
#include "PieceRequest.h"

#include "vtkAlgorithm.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <cstdlib>
#include <limits>

namespace tissuemesh
{
int LabelValueVTKType(int bytes, bool isSigned, bool isFloat)
{
  switch (bytes)
  {
    case 1:
      return isFloat ? VTK_VOID : (isSigned ? VTK_SIGNED_CHAR : VTK_UNSIGNED_CHAR);
    case 2:
      return isFloat ? VTK_VOID : (isSigned ? VTK_SHORT : VTK_UNSIGNED_SHORT);
    case 4:
      return isFloat ? VTK_FLOAT : (isSigned ? VTK_INT : VTK_UNSIGNED_INT);
    case 8:
      return isFloat ? VTK_DOUBLE : (isSigned ? VTK_LONG_LONG : VTK_UNSIGNED_LONG_LONG);
    default:
      return VTK_VOID;
  }
}

void SetLabelImageInformation(vtkInformation* outInfo, const std::array<int64_t, 3>& dimensions,
  const double spacing[3], const char* arrayName, int vtkType)
{
  const int extent[6] = { 0, static_cast<int>(dimensions[0] - 1), 0,
    static_cast<int>(dimensions[1] - 1), 0, static_cast<int>(dimensions[2] - 1) };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  const double origin[3] = { 0.0, 0.0, 0.0 };
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  vtkDataObject::SetActiveAttributeInfo(outInfo, vtkDataObject::FIELD_ASSOCIATION_POINTS,
    vtkDataSetAttributes::SCALARS, arrayName, vtkType, 1, -1);
}

void SetEmptyLabelImageInformation(vtkInformation* outInfo)
{
  const int empty[6] = { 0, -1, 0, -1, 0, -1 };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), empty, 6);
}

VoxelBuffer::~VoxelBuffer()
{
  std::free(this->Data);
}

void* VoxelBuffer::Resize(std::uint64_t bytes)
{
  if (bytes > std::numeric_limits<std::size_t>::max())
  {
    return nullptr;
  }
  // At least one byte: realloc to 0 bytes may free the block and return null.
  void* grown = std::realloc(this->Data, static_cast<std::size_t>(bytes > 0 ? bytes : 1));
  if (grown)
  {
    this->Data = grown;
  }
  return grown;
}

bool BeginLabelImageRead(vtkAlgorithm* reader, vtkInformationVector* outputVector,
  bool informationFailed, const char* progressText, vtkImageData*& output, int& result)
{
  output = vtkImageData::GetData(outputVector, 0);
  if (!output)
  {
    vtkErrorWithObjectMacro(reader, << "No output image.");
    result = 0;
    return false;
  }
  output->Initialize();
  result = 1;
  if (informationFailed || IsSecondaryPiece(outputVector))
  {
    return false;
  }
  reader->SetProgressText(progressText);
  reader->UpdateProgress(0.0);
  return true;
}

void SetLabelImageVoxels(vtkImageData* output, VoxelBuffer& buffer, int vtkType,
  const std::array<int64_t, 3>& dimensions, const double spacing[3], const char* arrayName)
{
  vtkSmartPointer<vtkDataArray> array;
  array.TakeReference(vtkDataArray::CreateDataArray(vtkType));
  array->SetNumberOfComponents(1);
  const vtkIdType count = static_cast<vtkIdType>(dimensions[0] * dimensions[1] * dimensions[2]);
  array->SetVoidArray(buffer.Data, count, 0, vtkAbstractArray::VTK_DATA_ARRAY_FREE);
  buffer.Data = nullptr; // the array owns it now
  array->SetName(arrayName);
  output->SetExtent(0, static_cast<int>(dimensions[0] - 1), 0,
    static_cast<int>(dimensions[1] - 1), 0, static_cast<int>(dimensions[2] - 1));
  output->SetSpacing(spacing);
  output->SetOrigin(0.0, 0.0, 0.0);
  output->GetPointData()->SetScalars(array);
  CacheArrayRanges(array);
}
} // namespace tissuemesh
