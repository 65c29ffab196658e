// SPDX-License-Identifier: BSD-3-Clause
#include "HDF5LabelImageReader.h"

#include "HDF5LabelImage.h"
#include "LabelImageOutput.h"

#include "vtkDataObject.h"
#include "vtkErrorCode.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"

#include <cstdint>
#include <exception>

vtkStandardNewMacro(HDF5LabelImageReader);

namespace
{
// The VTK array type of a dataset's integer type.
int VTKType(const tissuemesh::hdf5::Dataset& dataset)
{
  return tissuemesh::LabelValueVTKType(
    dataset.BytesPerValue, dataset.Kind == tissuemesh::hdf5::ValueKind::Signed, false);
}

std::string BaseName(const std::string& path)
{
  return path.substr(path.find_last_of('/') + 1);
}
} // namespace

HDF5LabelImageReader::HDF5LabelImageReader()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(1);
}

HDF5LabelImageReader::~HDF5LabelImageReader()
{
  this->SetFileName(nullptr);
  this->SetDatasetName(nullptr);
}

void HDF5LabelImageReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "DatasetName: "
     << (this->DatasetName && *this->DatasetName ? this->DatasetName : "(automatic)") << "\n";
}

int HDF5LabelImageReader::CanReadFile(const char* name)
{
  return name && *name && tissuemesh::hdf5::IsHDF5File(name) ? 1 : 0;
}

vtkStringArray* HDF5LabelImageReader::GetDatasetNames()
{
  return this->DatasetNames;
}

void HDF5LabelImageReader::ListDatasetNames()
{
  this->DatasetNames->Initialize();
  this->DatasetNames->InsertNextValue(""); // the automatic choice
  std::vector<tissuemesh::hdf5::Dataset> datasets;
  std::string ignored; // RequestInformation reports a file that cannot be opened
  if (this->FileName && *this->FileName &&
    tissuemesh::hdf5::ListDatasets(this->FileName, datasets, ignored))
  {
    for (const auto& dataset : datasets)
    {
      if (dataset.IsLabelImage())
      {
        this->DatasetNames->InsertNextValue(dataset.Path);
      }
    }
  }
}

void HDF5LabelImageReader::ReportError(const std::string& message)
{
  this->InformationError = message;
  this->DatasetRead.clear();
  this->SetErrorCode(vtkErrorCode::FileFormatError);
  vtkErrorMacro(<< "Cannot read a label image from '" << (this->FileName ? this->FileName : "")
                << "': " << message);
}

int HDF5LabelImageReader::FillOutputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkImageData");
  return 1;
}

int HDF5LabelImageReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  this->InformationError.clear();
  this->DatasetRead.clear();
  this->SetErrorCode(vtkErrorCode::NoError);
  this->ListDatasetNames();

  tissuemesh::hdf5::Image image;
  std::string error;
  if (!this->FileName || !*this->FileName)
  {
    error = "no file name given";
  }
  else
  {
    try
    {
      tissuemesh::hdf5::DescribeImage(
        this->FileName, this->DatasetName ? this->DatasetName : "", image, error);
    }
    catch (const std::exception& e)
    {
      error = e.what();
    }
  }
  if (!error.empty())
  {
    // Reported once here; RequestData leaves the output empty. An empty extent rather than a
    // failed request makes sure no stale image survives.
    this->ReportError(error);
    tissuemesh::SetEmptyLabelImageInformation(outInfo);
    return 1;
  }
  for (const std::string& warning : image.Warnings)
  {
    vtkWarningMacro(<< "'" << this->FileName << "', " << image.Source.Path << ": " << warning);
  }
  if (!image.SpacingFromFile && image.Warnings.empty())
  {
    vtkWarningMacro(<< "'" << this->FileName << "', " << image.Source.Path
                    << ": no element_size_um attribute; voxel size 1 x 1 x 1 used");
  }
  this->DatasetRead = image.Source.Path;
  tissuemesh::SetLabelImageInformation(outInfo, image.Dimensions, image.Spacing.data(),
    BaseName(image.Source.Path).c_str(), VTKType(image.Source));
  return 1;
}

int HDF5LabelImageReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkImageData* output = nullptr;
  int result = 1;
  if (!tissuemesh::BeginLabelImageRead(
        this, outputVector, !this->InformationError.empty(), "Reading HDF5 label image", output, result))
  {
    return result;
  }

  tissuemesh::VoxelBuffer buffer;
  tissuemesh::hdf5::Image image;
  std::string error;
  try
  {
    // Described again: the file may have changed since RequestInformation.
    if (tissuemesh::hdf5::DescribeImage(this->FileName, this->DatasetRead, image, error))
    {
      const tissuemesh::hdf5::Allocator allocate = [&buffer](std::uint64_t bytes) -> void*
      { return buffer.Resize(bytes); };
      tissuemesh::hdf5::ReadValues(this->FileName, image, allocate, error);
    }
  }
  catch (const std::exception& e)
  {
    error = e.what();
  }
  if (!error.empty())
  {
    this->ReportError(error);
    output->Initialize();
    return 1; // the error is reported; an empty output, not a failed pipeline request
  }

  tissuemesh::SetLabelImageVoxels(output, buffer, VTKType(image.Source), image.Dimensions,
    image.Spacing.data(), BaseName(image.Source.Path).c_str());
  this->UpdateProgress(1.0);
  return 1;
}
