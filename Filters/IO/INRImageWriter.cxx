// SPDX-License-Identifier: BSD-3-Clause
#include "INRImageWriter.h"

#include "INRFormat.h"

#include "vtkDataArray.h"
#include "vtkErrorCode.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"

#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <string>

vtkStandardNewMacro(INRImageWriter);

namespace
{
// The INR value type of a VTK array type; false when INR cannot hold it.
bool INRType(int vtkType, tissuemesh::inr::Header& header)
{
  using tissuemesh::inr::ValueKind;
  switch (vtkType)
  {
    case VTK_CHAR:
      header.Kind = std::numeric_limits<char>::is_signed ? ValueKind::Signed : ValueKind::Unsigned;
      header.BytesPerValue = 1;
      return true;
    case VTK_SIGNED_CHAR:
    case VTK_SHORT:
    case VTK_INT:
    case VTK_LONG:
    case VTK_LONG_LONG:
    case VTK_ID_TYPE:
      header.Kind = ValueKind::Signed;
      break;
    case VTK_UNSIGNED_CHAR:
    case VTK_UNSIGNED_SHORT:
    case VTK_UNSIGNED_INT:
    case VTK_UNSIGNED_LONG:
    case VTK_UNSIGNED_LONG_LONG:
      header.Kind = ValueKind::Unsigned;
      break;
    case VTK_FLOAT:
    case VTK_DOUBLE:
      header.Kind = ValueKind::Float;
      break;
    default:
      return false;
  }
  header.BytesPerValue = vtkDataArray::GetDataTypeSize(vtkType);
  return header.BytesPerValue == 1 || header.BytesPerValue == 2 || header.BytesPerValue == 4 ||
    header.BytesPerValue == 8;
}

bool EndsWithGz(const std::string& name)
{
  if (name.size() < 3)
  {
    return false;
  }
  const std::string end = name.substr(name.size() - 3);
  return end == ".gz" || end == ".GZ" || end == ".Gz" || end == ".gZ";
}
} // namespace

INRImageWriter::INRImageWriter() = default;

INRImageWriter::~INRImageWriter()
{
  this->SetFileName(nullptr);
}

void INRImageWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "ByteOrder: " << (this->ByteOrder == BigEndian ? "BigEndian" : "LittleEndian")
     << "\n";
  os << indent << "CompressionLevel: " << this->CompressionLevel << "\n";
}

vtkImageData* INRImageWriter::GetInput()
{
  return vtkImageData::SafeDownCast(this->Superclass::GetInput());
}

int INRImageWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

void INRImageWriter::WriteData()
{
  this->SetErrorCode(vtkErrorCode::NoError);
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro(<< "No file name given.");
    this->SetErrorCode(vtkErrorCode::NoFileNameError);
    return;
  }
  vtkImageData* input = this->GetInput();
  if (!input || input->GetNumberOfPoints() == 0)
  {
    vtkErrorMacro(<< "No input image to write to '" << this->FileName << "'.");
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  vtkPointData* pd = input->GetPointData();
  vtkDataArray* scalars = pd->GetScalars();
  if (!scalars && pd->GetNumberOfArrays() == 1)
  {
    scalars = pd->GetArray(0);
  }
  if (!scalars)
  {
    vtkErrorMacro(<< "The input image has no point scalars to write.");
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro(<< "Array '" << (scalars->GetName() ? scalars->GetName() : "") << "' has "
                  << scalars->GetNumberOfComponents()
                  << " components; only images with one value per voxel are written.");
    return;
  }
  if (scalars->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    vtkErrorMacro(<< "The scalars do not cover the image's points.");
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }

  tissuemesh::inr::Header header;
  if (!INRType(scalars->GetDataType(), header))
  {
    vtkErrorMacro(<< "INR cannot store values of type " << scalars->GetDataTypeAsString() << ".");
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  int dims[3];
  input->GetDimensions(dims);
  double spacing[3];
  input->GetSpacing(spacing);
  for (int axis = 0; axis < 3; ++axis)
  {
    header.Dimensions[axis] = dims[axis];
    if (!std::isfinite(spacing[axis]) || spacing[axis] == 0.0)
    {
      vtkWarningMacro(<< "Spacing " << spacing[axis] << " written as 1.");
      spacing[axis] = 1.0;
    }
    else if (spacing[axis] < 0.0)
    {
      vtkWarningMacro(<< "Negative spacing " << spacing[axis] << " written as positive.");
      spacing[axis] = -spacing[axis];
    }
    header.Spacing[axis] = spacing[axis];
  }
  double origin[3];
  input->GetOrigin(origin);
  if (origin[0] != 0.0 || origin[1] != 0.0 || origin[2] != 0.0)
  {
    vtkWarningMacro(<< "INR does not store the image origin (" << origin[0] << ", " << origin[1]
                    << ", " << origin[2] << "): it reads back as 0.");
  }
  header.BigEndian = this->ByteOrder == BigEndian;

  tissuemesh::inr::Diagnostics diag;
  try
  {
    tissuemesh::inr::WriteFile(this->FileName, header, scalars->GetVoidPointer(0),
      EndsWithGz(this->FileName), this->CompressionLevel, diag);
  }
  catch (const std::exception& e)
  {
    diag.Error = e.what();
  }
  if (!diag.Error.empty())
  {
    this->SetErrorCode(vtkErrorCode::CannotOpenFileError);
    vtkErrorMacro(<< "Cannot write INR image: " << diag.Error);
  }
}
