// SPDX-License-Identifier: BSD-3-Clause
#include "INRImageReader.h"

#include "ArrayRanges.h"
#include "PieceRequest.h"

#include "INRFormat.h"
#include "LabelImageInformation.h"

#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkErrorCode.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <cstdint>
#include <cstdlib>
#include <exception>
#include <limits>

vtkStandardNewMacro(INRImageReader);

namespace
{
// The VTK array type of an INR value type.
int VTKType(const tissuemesh::inr::Header& header)
{
  using tissuemesh::inr::ValueKind;
  switch (header.BytesPerValue)
  {
    case 1:
      return header.Kind == ValueKind::Signed ? VTK_SIGNED_CHAR : VTK_UNSIGNED_CHAR;
    case 2:
      return header.Kind == ValueKind::Signed ? VTK_SHORT : VTK_UNSIGNED_SHORT;
    case 4:
      return header.Kind == ValueKind::Float
        ? VTK_FLOAT
        : (header.Kind == ValueKind::Signed ? VTK_INT : VTK_UNSIGNED_INT);
    case 8:
      return header.Kind == ValueKind::Float
        ? VTK_DOUBLE
        : (header.Kind == ValueKind::Signed ? VTK_LONG_LONG : VTK_UNSIGNED_LONG_LONG);
    default:
      return VTK_VOID;
  }
}
} // namespace

INRImageReader::INRImageReader()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(1);
}

INRImageReader::~INRImageReader()
{
  this->SetFileName(nullptr);
}

void INRImageReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
}

int INRImageReader::CanReadFile(const char* name)
{
  if (!name || !*name)
  {
    return 0;
  }
  tissuemesh::inr::Header header;
  tissuemesh::inr::Diagnostics diag;
  return tissuemesh::inr::ReadFileHeader(name, header, diag) ? 1 : 0;
}

int INRImageReader::FillOutputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkImageData");
  return 1;
}

int INRImageReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  this->InformationError.clear();
  this->SetErrorCode(vtkErrorCode::NoError);

  tissuemesh::inr::Header header;
  tissuemesh::inr::Diagnostics diag;
  if (!this->FileName || !*this->FileName)
  {
    diag.Error = "no file name given";
  }
  else
  {
    tissuemesh::inr::ReadFileHeader(this->FileName, header, diag);
  }
  if (!diag.Error.empty())
  {
    // Report once here; RequestData then leaves the output empty without repeating it.
    // An empty extent (rather than a failed request) makes sure no stale image survives.
    this->InformationError = diag.Error;
    this->SetErrorCode(vtkErrorCode::FileFormatError);
    vtkErrorMacro(<< "Cannot read INR image '" << (this->FileName ? this->FileName : "")
                  << "': " << diag.Error);
    const int empty[6] = { 0, -1, 0, -1, 0, -1 };
    outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), empty, 6);
    return 1;
  }
  tissuemesh::SetLabelImageInformation(
    outInfo, header.Dimensions, header.Spacing.data(), "ImageScalars", VTKType(header));
  return 1;
}

int INRImageReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkImageData* output = vtkImageData::GetData(outputVector, 0);
  if (!output)
  {
    vtkErrorMacro(<< "No output image.");
    return 0;
  }
  output->Initialize();
  if (!this->InformationError.empty())
  {
    return 1; // already reported by RequestInformation; the output stays empty
  }
  if (tissuemesh::IsSecondaryPiece(outputVector))
  {
    return 1; // the whole image goes to piece 0 (PieceRequest.h)
  }
  this->SetProgressText("Reading INR image");
  this->UpdateProgress(0.0);

  // The voxels go into a malloc'd buffer that grows with realloc while compressed data is
  // decoded (cheap: large blocks are remapped, not copied), then the array adopts it.
  struct Buffer
  {
    void* Data = nullptr;
    ~Buffer() { std::free(this->Data); }
  } buffer;
  tissuemesh::inr::Header header;
  tissuemesh::inr::Diagnostics diag;
  try
  {
    const tissuemesh::inr::Allocator allocate = [&buffer](const tissuemesh::inr::Header&,
                                                  std::uint64_t bytes) -> void*
    {
      if (bytes > std::numeric_limits<std::size_t>::max())
      {
        return nullptr;
      }
      void* grown = std::realloc(buffer.Data, static_cast<std::size_t>(bytes));
      if (grown)
      {
        buffer.Data = grown;
      }
      return grown;
    };
    tissuemesh::inr::ReadFile(this->FileName, header, allocate, diag);
  }
  catch (const std::exception& e)
  {
    diag.Error = e.what();
  }
  catch (...)
  {
    diag.Error = "unexpected failure";
  }
  if (!diag.Error.empty())
  {
    this->SetErrorCode(vtkErrorCode::FileFormatError);
    vtkErrorMacro(<< "Cannot read INR image '" << this->FileName << "': " << diag.Error);
    output->Initialize();
    return 1; // the error is reported; an empty output, not a failed pipeline request
  }
  for (const std::string& warning : diag.Warnings)
  {
    vtkWarningMacro(<< "INR image '" << this->FileName << "': " << warning);
  }

  vtkSmartPointer<vtkDataArray> array;
  array.TakeReference(vtkDataArray::CreateDataArray(VTKType(header)));
  array->SetNumberOfComponents(1);
  array->SetVoidArray(buffer.Data, static_cast<vtkIdType>(header.ValueCount()), 0,
    vtkAbstractArray::VTK_DATA_ARRAY_FREE);
  buffer.Data = nullptr; // the array owns it now
  array->SetName("ImageScalars");
  output->SetExtent(0, static_cast<int>(header.Dimensions[0] - 1), 0,
    static_cast<int>(header.Dimensions[1] - 1), 0, static_cast<int>(header.Dimensions[2] - 1));
  output->SetSpacing(header.Spacing.data());
  output->SetOrigin(0.0, 0.0, 0.0);
  output->GetPointData()->SetScalars(array);
  tissuemesh::CacheArrayRanges(array); // ParaView's data information would scan it again
  this->UpdateProgress(1.0);
  return 1;
}
