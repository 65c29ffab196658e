// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class INRImageReader
 * @brief Reads an INRimage file (.inr or .inr.gz), the label-image format of the MARS and
 * timagetk segmentation tools.
 *
 * The output is a vtkImageData with one point-scalar array named "ImageScalars", of the type
 * the header gives (unsigned or signed 8/16/32/64-bit integers, 32/64-bit floats, either byte
 * order), the voxel size VX/VY/VZ as spacing and origin 0. gzip compression is recognised by
 * the file's first bytes, whatever its name. Only VDIM=1 images are read.
 *
 * A file that cannot be read (missing, empty, garbage, truncated, a header that announces more
 * voxels than the file holds, ...) gives one error and an empty output, and sets the error code
 * (GetErrorCode() == vtkErrorCode::FileFormatError). The request itself does not fail, so that
 * the pipeline does not add its own second message and no stale image survives.
 */
#ifndef INRImageReader_h
#define INRImageReader_h

#include "TissueMeshFiltersModule.h"
#include "vtkImageAlgorithm.h"

#include <string>

class TISSUEMESHFILTERS_EXPORT INRImageReader : public vtkImageAlgorithm
{
public:
  static INRImageReader* New();
  vtkTypeMacro(INRImageReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The file to read (.inr or .inr.gz). Default: none.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  /// 1 when name holds a readable INR header (plain or gzip), 0 otherwise. Quiet: no error.
  int CanReadFile(const char* name);

protected:
  INRImageReader();
  ~INRImageReader() override;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  char* FileName = nullptr;

private:
  INRImageReader(const INRImageReader&) = delete;
  void operator=(const INRImageReader&) = delete;

  // The error RequestInformation reported, so that RequestData does not report it again.
  std::string InformationError;
};

#endif
