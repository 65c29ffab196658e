// SPDX-License-Identifier: BSD-3-Clause
#include "LabelGradientFilter.h"
#include "ScalarTypes.h"

#include "CornerRefinement.h"
#include "CornerWindows.h"
#include "LabelBall.h"
#include "LabelCount.h"
#include "LabelPieces.h"
#include "LabelVoxelCounts.h"
#include "LargeBuffer.h"
#include "PhysicalGradient.h"
#include "PieceRequest.h"
#include "SeparableGaussian.h"
#include "TissueMeshSMP.h"

#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTypeInt64Array.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <new>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(LabelGradientFilter);

namespace
{
using namespace tissuemesh::gradient;

using BlockRunner = std::function<bool(
  int64_t, double, double, const char*, const std::function<void(int64_t, int64_t)>&)>;

struct Job
{
  Dimensions Dims;
  double Spacing[3];
  double Radius;
  int64_t Background;
  const double* WorldFromAxes; // null: identity direction
  bool RefineCorners;
  float* Field;
  float* Vectors;
  CornerResult Corners;
};

// Cell labels are unsigned 32-bit ids (as mesh.ply and the segmentation tools store them).
constexpr int64_t MaximumLabel = 4294967295LL;
// A warning names at most this many labels.
constexpr size_t NamedLabels = 10;

LabelPieceReport FindPieces(vtkDataArray* labels, const Dimensions& dims, int64_t background)
{
  void* values = labels->GetVoidPointer(0);
#define TISSUEMESH_PIECES(T)                                                                       \
  return FindLabelPieces(LabelImageView<T>{ static_cast<const T*>(values), dims, background })
  switch (labels->GetDataType())
  {
    vtkTemplateMacroCase(VTK_CHAR, char, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_SIGNED_CHAR, signed char, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_UNSIGNED_CHAR, unsigned char, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_SHORT, short, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_UNSIGNED_SHORT, unsigned short, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_INT, int, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_UNSIGNED_INT, unsigned int, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_LONG, long, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_UNSIGNED_LONG, unsigned long, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_LONG_LONG, long long, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_UNSIGNED_LONG_LONG, unsigned long long, TISSUEMESH_PIECES(VTK_TT));
    vtkTemplateMacroCase(VTK_ID_TYPE, vtkIdType, TISSUEMESH_PIECES(VTK_TT));
    default:
      break;
  }
#undef TISSUEMESH_PIECES
  return LabelPieceReport();
}

std::string DescribeSplitLabels(const std::vector<SplitLabel>& split)
{
  std::ostringstream s;
  s << split.size() << " label(s) lie in separate pieces (not joined face to face); each is "
    << "meshed as one cell with a surface in several parts, so relabel the pieces if they are "
    << "different cells: label(pieces)";
  for (size_t i = 0; i < split.size() && i < NamedLabels; ++i)
  {
    s << ' ' << split[i].Label << '(' << split[i].Pieces << ')';
  }
  if (split.size() > NamedLabels)
  {
    s << " and " << split.size() - NamedLabels << " more (field array SplitLabels)";
  }
  return s.str();
}

// The whole computation for one label type; false when aborted.
template <typename T>
bool Execute(const T* values, Job& job, const BlockRunner& run)
{
  const Dimensions& d = job.Dims;
  const int64_t n = d[0] * d[1] * d[2];
  const LabelImageView<T> image{ values, d, job.Background };
  const std::array<double, 3> ratios = SpacingRatios(job.Spacing);

  // Corners first: cheap, and they tell whether the image holds more than one label.
  std::vector<CornerScan> scans(static_cast<size_t>(d[2] - 1));
  if (!run(d[2] - 1, 0.0, 0.1, "Image corners", [&](int64_t b, int64_t e) {
        for (int64_t z = b; z < e; ++z)
        {
          ScanCornerWindows(image, z, z + 1, scans[z]);
        }
      }))
  {
    return false;
  }
  job.Corners = MergeCornerScans(scans);
  scans.clear();
  if (job.RefineCorners && !job.Corners.Corners.empty())
  {
    std::vector<Corner>& corners = job.Corners.Corners;
    if (!run(static_cast<int64_t>(corners.size()), 0.1, 0.12, "Image corners: sub-voxel refinement",
          [&](int64_t b, int64_t e) { RefineCorners(image, corners, b, e); }))
    {
      return false;
    }
  }

  const Ball ball = MakeBall(job.Radius, ratios);
  {
    LargeArray<uint8_t> flags = MakeLargeArray<uint8_t>(static_cast<size_t>(n));
    if (!flags)
    {
      throw std::bad_alloc();
    }
    if (!run(d[2], 0.12, 0.2, "Label count: uniform neighbourhoods", [&](int64_t b, int64_t e) {
          ComputeUniformBoxFlags(image, ball.HalfWidth, flags.get(), b, e);
        }))
    {
      return false;
    }
    if (!run(d[2], 0.2, 0.45, "Label count", [&](int64_t b, int64_t e) {
          CountLabelsInBall(image, ball, flags.get(), job.Field, b, e);
        }))
    {
      return false;
    }
  }

  static const char* const passNames[3] = { "Gaussian smoothing (x)", "Gaussian smoothing (y)",
    "Gaussian smoothing (z)" };
  for (int axis = 0; axis < 3; ++axis)
  {
    // sigma = Radius voxels of the smallest spacing, i.e. Radius / ratio voxels of this axis.
    const GaussianKernel kernel = MakeGaussianKernel(job.Radius / ratios[axis]);
    const std::vector<float> norm = BorderNormalisation(kernel, d[axis]);
    if (!run(axis == 2 ? d[1] : d[2], 0.45 + 0.1 * axis, 0.55 + 0.1 * axis, passNames[axis],
          [&](int64_t b, int64_t e) { GaussianPass(job.Field, d, axis, kernel, norm, b, e); }))
    {
      return false;
    }
  }

  return run(d[2], 0.75, 1.0, "Gradient", [&](int64_t b, int64_t e) {
    ComputePhysicalGradient(job.Field, d, job.Spacing, job.WorldFromAxes, job.Vectors, b, e);
  });
}

// Field arrays `CellVolumeLabels` (int64, ascending) and `CellVolumes` (double, voxel count x
// voxel volume) of every cell label of the image (BackgroundLabel and 0 left out): the image
// volumes that EnergyMeshOptimizer's volume term pulls the mesh cells to. Counted in blocks in
// parallel and merged in block order.
void AddCellVolumes(vtkDataArray* labels, const double spacing[3], int64_t background, vtkImageData* output)
{
  const int64_t n = labels->GetNumberOfTuples();
  const int64_t blocks = std::max<int64_t>(1, std::min<int64_t>(64, n / 65536));
  std::vector<std::unordered_map<int64_t, int64_t>> partial(blocks);
  void* raw = labels->GetVoidPointer(0);
  vtkSMPTools::For(0, blocks, 1, [&](vtkIdType b0, vtkIdType b1) {
    for (vtkIdType b = b0; b < b1; ++b)
    {
      const int64_t first = n * b / blocks, last = n * (b + 1) / blocks;
      switch (labels->GetDataType())
      {
        vtkTemplateMacro(tissuemesh::CountLabels(
          static_cast<const VTK_TT*>(raw) + first, last - first, partial[b]));
      }
    }
  });
  std::map<int64_t, int64_t> counts;
  for (const auto& m : partial)
  {
    for (const auto& kv : m)
    {
      counts[kv.first] += kv.second;
    }
  }
  counts.erase(background);
  counts.erase(0);
  const double voxelVolume = std::fabs(spacing[0] * spacing[1] * spacing[2]);
  vtkNew<vtkTypeInt64Array> ids;
  ids->SetName("CellVolumeLabels");
  ids->SetNumberOfTuples(static_cast<vtkIdType>(counts.size()));
  vtkNew<vtkDoubleArray> volumes;
  volumes->SetName("CellVolumes");
  volumes->SetNumberOfTuples(static_cast<vtkIdType>(counts.size()));
  vtkIdType i = 0;
  for (const auto& kv : counts)
  {
    ids->SetValue(i, kv.first);
    volumes->SetValue(i, static_cast<double>(kv.second) * voxelVolume);
    ++i;
  }
  output->GetFieldData()->AddArray(ids);
  output->GetFieldData()->AddArray(volumes);
}
} // namespace

LabelGradientFilter::LabelGradientFilter()
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(2);
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

void LabelGradientFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Radius: " << this->Radius << "\n";
  os << indent << "BackgroundLabel: " << this->BackgroundLabel << "\n";
  os << indent << "RefineCorners: " << (this->RefineCorners ? "on" : "off") << "\n";
}

vtkImageData* LabelGradientFilter::GetGradientOutput()
{
  return vtkImageData::SafeDownCast(this->GetOutputDataObject(0));
}

vtkPolyData* LabelGradientFilter::GetCornersOutput()
{
  return vtkPolyData::SafeDownCast(this->GetOutputDataObject(1));
}

void LabelGradientFilter::SetInputData(vtkDataObject* input)
{
  this->SetInputDataInternal(0, input);
}

int LabelGradientFilter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int LabelGradientFilter::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 0 ? "vtkImageData" : "vtkPolyData");
  return 1;
}

vtkTypeBool LabelGradientFilter::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA()))
  {
    return this->RequestData(request, inputVector, outputVector);
  }
  if (request->Has(vtkStreamingDemandDrivenPipeline::REQUEST_UPDATE_EXTENT()))
  {
    return this->RequestUpdateExtent(request, inputVector, outputVector);
  }
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_INFORMATION()))
  {
    return this->RequestInformation(request, inputVector, outputVector);
  }
  return this->Superclass::ProcessRequest(request, inputVector, outputVector);
}

int LabelGradientFilter::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  vtkInformation* imageInfo = outputVector->GetInformationObject(0);
  vtkInformation* cornerInfo = outputVector->GetInformationObject(1);
  // Port 0 lies on the input grid; port 1 is unstructured, so it carries no extent.
  if (inInfo && inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    imageInfo->CopyEntry(inInfo, vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT());
  }
  if (inInfo && inInfo->Has(vtkDataObject::SPACING()))
  {
    imageInfo->CopyEntry(inInfo, vtkDataObject::SPACING());
  }
  if (inInfo && inInfo->Has(vtkDataObject::ORIGIN()))
  {
    imageInfo->CopyEntry(inInfo, vtkDataObject::ORIGIN());
  }
  if (inInfo && inInfo->Has(vtkDataObject::DIRECTION()))
  {
    imageInfo->CopyEntry(inInfo, vtkDataObject::DIRECTION());
  }
  cornerInfo->Remove(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT());
  cornerInfo->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  return 1;
}

int LabelGradientFilter::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // Windows, balls and the Gaussian reach across any split: the whole image, on piece 0 only
  // (PieceRequest.h).
  tissuemesh::RequestWholeImageOnFirstPiece(
    inputVector[0]->GetInformationObject(0), tissuemesh::IsSecondaryPiece(outputVector));
  return 1;
}

bool LabelGradientFilter::RunInBlocks(
  int64_t n, double from, double to, const std::function<void(int64_t, int64_t)>& body)
{
  // A few blocks run one after the other, each in parallel: progress and abort are handled on
  // this thread between blocks (VTK's progress events must not come from worker threads).
  const int64_t blocks = std::max<int64_t>(1, std::min<int64_t>(n, 8));
  std::atomic<bool> failed{ false };
  for (int64_t b = 0; b < blocks; ++b)
  {
    const int64_t first = n * b / blocks, last = n * (b + 1) / blocks;
    vtkSMPTools::For(first, last, 1, [&](vtkIdType s, vtkIdType e) {
      try
      {
        body(s, e);
      }
      catch (...)
      {
        failed = true;
      }
    });
    if (failed)
    {
      this->Failure = true;
      return false;
    }
    this->UpdateProgress(from + (to - from) * static_cast<double>(b + 1) / blocks);
    if (this->CheckAbort())
    {
      return false;
    }
  }
  return true;
}

int LabelGradientFilter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* input = vtkImageData::GetData(inputVector[0], 0);
  vtkImageData* output = vtkImageData::GetData(outputVector, 0);
  vtkPolyData* cornersOut = vtkPolyData::GetData(outputVector, 1);
  if (!input || !output || !cornersOut)
  {
    vtkErrorMacro(<< "LabelGradientFilter needs a vtkImageData input.");
    return 0;
  }
  output->Initialize();
  cornersOut->Initialize();
  if (tissuemesh::IsSecondaryPiece(outputVector))
  {
    return 1; // piece 0 computes the whole image (PieceRequest.h)
  }

  int ext[6];
  input->GetExtent(ext);
  const Dimensions dims{ int64_t(ext[1]) - ext[0] + 1, int64_t(ext[3]) - ext[2] + 1,
    int64_t(ext[5]) - ext[4] + 1 };
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0)
  {
    vtkErrorMacro(<< "The label image is empty (extent " << ext[0] << " " << ext[1] << " "
                  << ext[2] << " " << ext[3] << " " << ext[4] << " " << ext[5] << ").");
    return 0;
  }
  if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2)
  {
    vtkErrorMacro(<< "The label image is " << dims[0] << " x " << dims[1] << " x " << dims[2]
                  << " voxels: LabelGradientFilter needs a 3-D image with at least 2 voxels "
                     "along each axis (2-D images are not supported).");
    return 0;
  }
  const int64_t n = dims[0] * dims[1] * dims[2];

  vtkDataArray* labels = this->GetInputArrayToProcess(0, inputVector);
  vtkInformation* selection = this->GetInputArrayInformation(0);
  const char* requested = selection && selection->Has(vtkDataObject::FIELD_NAME())
    ? selection->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (!labels && requested && *requested)
  {
    vtkErrorMacro(<< "The image has no point array named '" << requested << "' to read labels from.");
    return 0;
  }
  if (!labels)
  {
    // No name chosen (e.g. a proxy created in pvpython before its reader ran): the point scalars.
    labels = input->GetPointData()->GetScalars();
  }
  if (!labels)
  {
    vtkErrorMacro(<< "The image has no label array: it needs integer point scalars (or select "
                     "the label array with SetInputArrayToProcess).");
    return 0;
  }
  const char* name = labels->GetName() ? labels->GetName() : "(unnamed)";
  if (!tissuemesh::IsIntegerScalarType(labels->GetDataType()))
  {
    vtkErrorMacro(<< "The label array '" << name << "' holds " << labels->GetDataTypeAsString()
                  << " values: a label image needs integer labels (8, 16, 32 or 64 bits).");
    return 0;
  }
  if (labels->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro(<< "The label array '" << name << "' has " << labels->GetNumberOfComponents()
                  << " components: a label image has one.");
    return 0;
  }
  if (labels->GetNumberOfTuples() != n)
  {
    vtkErrorMacro(<< "The label array '" << name << "' has " << labels->GetNumberOfTuples()
                  << " values for " << n << " voxels: it must be a point array of the image.");
    return 0;
  }

  Job job;
  job.Dims = dims;
  input->GetSpacing(job.Spacing);
  for (int a = 0; a < 3; ++a)
  {
    if (!(std::abs(job.Spacing[a]) > 0.0) || !std::isfinite(job.Spacing[a]))
    {
      vtkErrorMacro(<< "The image spacing " << job.Spacing[0] << " " << job.Spacing[1] << " "
                    << job.Spacing[2] << " has a zero or invalid value.");
      return 0;
    }
  }
  if (!(this->Radius > 0.0) || this->Radius > tissuemesh::gradient::MaximumRadius)
  {
    vtkErrorMacro(<< "Radius is " << this->Radius << " voxels: it must be > 0 and at most "
                  << tissuemesh::gradient::MaximumRadius << " voxels.");
    return 0;
  }
  const std::array<double, 3> ratios = tissuemesh::gradient::SpacingRatios(job.Spacing);
  for (int a = 0; a < 3; ++a)
  {
    if (this->Radius / ratios[a] > static_cast<double>(dims[a]))
    {
      vtkErrorMacro(<< "Radius " << this->Radius << " voxels is larger than the image, which has "
                    << dims[a] << " voxels along axis " << a << ".");
      return 0;
    }
  }
  job.Radius = this->Radius;
  job.RefineCorners = this->RefineCorners;
  job.Background = this->BackgroundLabel;

  double worldFromAxes[9];
  job.WorldFromAxes = nullptr;
  if (vtkMatrix3x3* direction = input->GetDirectionMatrix())
  {
    if (!direction->IsIdentity())
    {
      double inverse[9];
      vtkMatrix3x3::Invert(direction->GetData(), inverse);
      vtkMatrix3x3::Transpose(inverse, worldFromAxes);
      job.WorldFromAxes = worldFromAxes;
    }
  }

  this->Failure = false;
  bool completed = false;
  try
  {
    // Labels in another memory layout than VTK's usual one are copied once.
    vtkSmartPointer<vtkDataArray> contiguous = labels;
    if (!labels->HasStandardMemoryLayout())
    {
      contiguous = vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(labels->GetDataType()));
      contiguous->DeepCopy(labels);
    }

    // Labels are cell ids from 0 to 2^32 - 1; a label in separate pieces is one cell still (its
    // surface has several parts), and is named in a warning.
    const LabelPieceReport pieces = FindPieces(contiguous, dims, this->BackgroundLabel);
    if (pieces.Minimum < 0 || pieces.Maximum > MaximumLabel || pieces.AboveInt64)
    {
      vtkErrorMacro(<< "The label image holds label "
                    << (pieces.Minimum < 0 ? std::to_string(pieces.Minimum) : "above " +
                          std::to_string(MaximumLabel))
                    << ": cell labels are whole numbers from 0 to " << MaximumLabel << ".");
      return 0;
    }
    if (!pieces.Split.empty())
    {
      vtkWarningMacro(<< DescribeSplitLabels(pieces.Split));
    }

    vtkNew<vtkFloatArray> field;
    field->SetName("LabelGradient");
    vtkNew<vtkFloatArray> vectors;
    vectors->SetName("LabelGradientVector");
    vectors->SetNumberOfComponents(3);
    float* fieldMemory = static_cast<float*>(AllocateLarge(static_cast<size_t>(n) * sizeof(float)));
    if (fieldMemory)
    {
      field->SetArray(fieldMemory, n, 0, vtkFloatArray::VTK_DATA_ARRAY_FREE);
    }
    float* vectorMemory = static_cast<float*>(AllocateLarge(static_cast<size_t>(3 * n) * sizeof(float)));
    if (vectorMemory)
    {
      vectors->SetArray(vectorMemory, 3 * n, 0, vtkFloatArray::VTK_DATA_ARRAY_FREE);
    }
    if (!fieldMemory || !vectorMemory)
    {
      vtkErrorMacro(<< "Not enough memory for the pseudo-gradient of " << n << " voxels.");
      return 0;
    }
    job.Field = field->GetPointer(0);
    job.Vectors = vectors->GetPointer(0);

    tissuemesh::UseThreadedSMPBackend();
    const BlockRunner run = [this](int64_t count, double from, double to, const char* text,
                              const std::function<void(int64_t, int64_t)>& body) {
      this->SetProgressText(text);
      return this->RunInBlocks(count, from, to, body);
    };
    void* values = contiguous->GetVoidPointer(0);
    switch (contiguous->GetDataType())
    {
      vtkTemplateMacroCase(VTK_CHAR, char, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_SIGNED_CHAR, signed char, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_UNSIGNED_CHAR, unsigned char, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_SHORT, short, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_UNSIGNED_SHORT, unsigned short, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_INT, int, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_UNSIGNED_INT, unsigned int, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_LONG, long, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_UNSIGNED_LONG, unsigned long, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_LONG_LONG, long long, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_UNSIGNED_LONG_LONG, unsigned long long, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      vtkTemplateMacroCase(VTK_ID_TYPE, vtkIdType, completed = Execute(static_cast<const VTK_TT*>(values), job, run));
      default:
        break;
    }
    if (this->Failure)
    {
      vtkErrorMacro(<< "The pseudo-gradient computation failed (out of memory?).");
      return 0;
    }
    if (!completed)
    {
      // Aborted by the user: empty outputs, no error.
      return 1;
    }

    output->SetExtent(ext);
    output->SetOrigin(input->GetOrigin());
    output->SetSpacing(input->GetSpacing());
    output->SetDirectionMatrix(input->GetDirectionMatrix());
    output->GetPointData()->SetScalars(field);
    output->GetPointData()->SetVectors(vectors);
    AddCellVolumes(contiguous, input->GetSpacing(), this->BackgroundLabel, output);

    const CornerResult& result = job.Corners;
    const vtkIdType count = static_cast<vtkIdType>(result.Corners.size());
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(count);
    vtkNew<vtkTypeInt64Array> cornerLabels;
    cornerLabels->SetName("CornerLabels");
    cornerLabels->SetNumberOfComponents(4);
    cornerLabels->SetNumberOfTuples(count);
    vtkNew<vtkIntArray> windows;
    windows->SetName("WindowCount");
    windows->SetNumberOfTuples(count);
    vtkNew<vtkCellArray> vertices;
    vertices->AllocateExact(count, count);
    for (vtkIdType i = 0; i < count; ++i)
    {
      const Corner& c = result.Corners[i];
      double xyz[3];
      output->TransformContinuousIndexToPhysicalPoint(
        c.Index[0] + ext[0], c.Index[1] + ext[2], c.Index[2] + ext[4], xyz);
      points->SetPoint(i, xyz);
      for (int k = 0; k < 4; ++k)
      {
        cornerLabels->SetTypedComponent(i, k, c.Labels[k]);
      }
      windows->SetValue(i, static_cast<int>(std::min<int64_t>(c.Windows, VTK_INT_MAX)));
      vertices->InsertNextCell(1, &i);
    }
    cornersOut->SetPoints(points);
    cornersOut->SetVerts(vertices);
    cornersOut->GetPointData()->AddArray(cornerLabels);
    cornersOut->GetPointData()->AddArray(windows);
    vtkNew<vtkTypeInt64Array> fourWindows;
    fourWindows->SetName("FourLabelWindows");
    fourWindows->InsertNextValue(result.FourLabelWindows);
    vtkNew<vtkTypeInt64Array> manyWindows;
    manyWindows->SetName("ManyLabelWindows");
    manyWindows->InsertNextValue(result.ManyLabelWindows);
    cornersOut->GetFieldData()->AddArray(fourWindows);
    vtkNew<vtkTypeInt64Array> split;
    split->SetName("SplitLabels");
    split->SetNumberOfComponents(2);
    split->SetComponentName(0, "Label");
    split->SetComponentName(1, "Pieces");
    for (const SplitLabel& label : pieces.Split)
    {
      const vtkTypeInt64 tuple[2] = { label.Label, label.Pieces };
      split->InsertNextTypedTuple(tuple);
    }
    cornersOut->GetFieldData()->AddArray(split);
    cornersOut->GetFieldData()->AddArray(manyWindows);

    if (result.MixedWindows == 0)
    {
      vtkWarningMacro(<< "The label image holds a single label (the exterior counted as one): the "
                         "pseudo-gradient is constant and there are no corners.");
    }
  }
  catch (const std::bad_alloc&)
  {
    output->Initialize();
    cornersOut->Initialize();
    vtkErrorMacro(<< "Not enough memory for the pseudo-gradient of " << n << " voxels.");
    return 0;
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    cornersOut->Initialize();
    vtkErrorMacro(<< "The pseudo-gradient computation failed: " << e.what());
    return 0;
  }
  catch (...)
  {
    output->Initialize();
    cornersOut->Initialize();
    vtkErrorMacro(<< "The pseudo-gradient computation failed.");
    return 0;
  }
  return 1;
}
