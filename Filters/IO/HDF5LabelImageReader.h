// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class HDF5LabelImageReader
 * @brief Reads a label image from an HDF5 file (.h5, .hdf5), the format PlantSeg writes.
 *
 * The output is a vtkImageData with one point-scalar array, named after the dataset, of the
 * dataset's integer type (signed or unsigned, 8 to 64 bits, either byte order in the file).
 * The dataset is stored z, y, x; the image comes out with x varying fastest, as VTK expects,
 * and the `element_size_um` attribute (z, y, x order, on the dataset or the file) as spacing
 * along x, y, z. Without it the spacing is 1 and a warning says so. Origin 0.
 *
 * DatasetName picks the dataset; empty (the default) takes the first 3-D integer dataset, in
 * the file's name order, whose name contains "label", "seg" or "cell" (PlantSeg's
 * "segmentation", "label", ...). GetDatasetNames() lists the 3-D integer datasets.
 *
 * A file that cannot be read (missing, not HDF5, truncated), a dataset that is absent, not
 * 3-D, or of floats, gives one error and an empty output, and sets the error code
 * (vtkErrorCode::FileFormatError). The request itself does not fail, so that the pipeline does
 * not add a second message and no stale image survives.
 */
#ifndef HDF5LabelImageReader_h
#define HDF5LabelImageReader_h

#include "TissueMeshFiltersModule.h"
#include "vtkImageAlgorithm.h"
#include "vtkNew.h"
#include "vtkStringArray.h" // for vtkNew<vtkStringArray>

#include <string>

class TISSUEMESHFILTERS_EXPORT HDF5LabelImageReader : public vtkImageAlgorithm
{
public:
  static HDF5LabelImageReader* New();
  vtkTypeMacro(HDF5LabelImageReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The file to read (.h5 or .hdf5). Default: none.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// Path of the dataset to read inside the file, e.g. "segmentation" or "/volumes/labels".
  /// Default: empty, the first 3-D integer dataset whose name suggests labels.
  vtkSetStringMacro(DatasetName);
  vtkGetStringMacro(DatasetName);
  ///@}

  /// The 3-D integer datasets of the file (full paths), filled by UpdateInformation(); an
  /// empty entry first stands for the automatic choice.
  vtkStringArray* GetDatasetNames();

  /// 1 when name is an HDF5 file, 0 otherwise. Quiet: no error.
  int CanReadFile(const char* name);

protected:
  HDF5LabelImageReader();
  ~HDF5LabelImageReader() override;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  char* FileName = nullptr;
  char* DatasetName = nullptr;

private:
  HDF5LabelImageReader(const HDF5LabelImageReader&) = delete;
  void operator=(const HDF5LabelImageReader&) = delete;

  void ListDatasetNames();
  void ReportError(const std::string& message);

  vtkNew<vtkStringArray> DatasetNames;
  std::string ListedFile;        // the file DatasetNames was filled from
  std::string DatasetRead;       // set by RequestInformation, the dataset RequestData reads
  std::string InformationError;  // reported by RequestInformation, not again by RequestData
};

#endif
