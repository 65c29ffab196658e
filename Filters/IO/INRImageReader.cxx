// SPDX-License-Identifier: BSD-3-Clause
#include "INRImageReader.h"

#include "INRFormat.h"
#include "LabelImageOutput.h"

#include "vtkDataObject.h"
#include "vtkErrorCode.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"

#include <cstdint>
#include <exception>

vtkStandardNewMacro(INRImageReader);

namespace
{
// The VTK array type of an INR value type.
int VTKType(const tissuemesh::inr::Header& header)
{
  using tissuemesh::inr::ValueKind;
  return tissuemesh::LabelValueVTKType(
    header.BytesPerValue, header.Kind == ValueKind::Signed, header.Kind == ValueKind::Float);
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
    tissuemesh::SetEmptyLabelImageInformation(outInfo);
    return 1;
  }
  tissuemesh::SetLabelImageInformation(
    outInfo, header.Dimensions, header.Spacing.data(), "ImageScalars", VTKType(header));
  return 1;
}

int INRImageReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkImageData* output = nullptr;
  int result = 1;
  if (!tissuemesh::BeginLabelImageRead(
        this, outputVector, !this->InformationError.empty(), "Reading INR image", output, result))
  {
    return result;
  }

  // The voxels grow in the buffer while compressed data is decoded; the array adopts it.
  tissuemesh::VoxelBuffer buffer;
  tissuemesh::inr::Header header;
  tissuemesh::inr::Diagnostics diag;
  try
  {
    const tissuemesh::inr::Allocator allocate =
      [&buffer](const tissuemesh::inr::Header&, std::uint64_t bytes) -> void*
    { return buffer.Resize(bytes); };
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

  tissuemesh::SetLabelImageVoxels(
    output, buffer, VTKType(header), header.Dimensions, header.Spacing.data(), "ImageScalars");
  this->UpdateProgress(1.0);
  return 1;
}
