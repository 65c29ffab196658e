// SPDX-License-Identifier: BSD-3-Clause
#include "LabelGradientFilter.h"
#include "ScalarTypes.h"

#include "ArrayRanges.h"
#include "CornerWindows.h"
#include "ImageCellComplex.h"
#include "JunctionLinesPolyData.h"
#include "LabelBall.h"
#include "LabelCount.h"
#include "LabelPieces.h"
#include "LabelVoxelCounts.h"
#include "LargeBuffer.h"
#include "PieceRequest.h"
#include "PseudoGradient.h"
#include "ThreadedFor.h"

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
#include <cmath>
#include <exception>
#include <map>
#include <sstream>
#include <string>
#include <new>
#include <unordered_map>
#include <type_traits>
#include <vector>

vtkStandardNewMacro(LabelGradientFilter);

namespace
{
using namespace tissuemesh::gradient;
using tissuemesh::Dimensions;
using tissuemesh::LabelImageView;

using tissuemesh::gradient::PseudoGradientJob;

// Field arrays `CellVolumeLabels` (int64, ascending) and `CellVolumes` (double, voxel count x
// voxel volume) of every cell label of the image (BackgroundLabel and 0 left out): the image
// volumes that EnergyMeshOptimizer's volume term pulls the mesh cells to. Counted in blocks in
// parallel and merged in block order.
void AddCellVolumes(vtkDataArray* labels, const double spacing[3], int64_t background, vtkImageData* output)
{
  const int64_t n = labels->GetNumberOfTuples();
  const int64_t blocks = std::max<int64_t>(1, std::min<int64_t>(64, n / 65536));
  std::vector<std::unordered_map<int64_t, int64_t>> partial(blocks);
  vtkSMPTools::For(0, blocks, 1, [&](vtkIdType b0, vtkIdType b1) {
    for (vtkIdType b = b0; b < b1; ++b)
    {
      const int64_t first = n * b / blocks, last = n * (b + 1) / blocks;
      tissuemesh::WithLabelArray(labels,
        [&](const auto* values) { tissuemesh::CountLabels(values + first, last - first, partial[b]); });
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

// Why the image cannot be processed, or "" (extent, dimensions).
std::string CheckExtent(const int ext[6], const Dimensions& dims)
{
  std::ostringstream msg;
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0)
  {
    msg << "The label image is empty (extent " << ext[0] << " " << ext[1] << " " << ext[2] << " "
        << ext[3] << " " << ext[4] << " " << ext[5] << ").";
  }
  else if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2)
  {
    msg << "The label image is " << dims[0] << " x " << dims[1] << " x " << dims[2]
        << " voxels: LabelGradientFilter needs a 3-D image with at least 2 voxels along each axis "
           "(2-D images are not supported).";
  }
  return msg.str();
}

// Why the label array cannot be used, or "".
std::string CheckLabels(vtkDataArray* labels, int64_t n)
{
  std::ostringstream msg;
  const char* name = labels->GetName() ? labels->GetName() : "(unnamed)";
  if (!tissuemesh::IsIntegerScalarType(labels->GetDataType()))
  {
    msg << "The label array '" << name << "' holds " << labels->GetDataTypeAsString()
        << " values: a label image needs integer labels (8, 16, 32 or 64 bits).";
  }
  else if (labels->GetNumberOfComponents() != 1)
  {
    msg << "The label array '" << name << "' has " << labels->GetNumberOfComponents()
        << " components: a label image has one.";
  }
  else if (labels->GetNumberOfTuples() != n)
  {
    msg << "The label array '" << name << "' has " << labels->GetNumberOfTuples() << " values for "
        << n << " voxels: it must be a point array of the image.";
  }
  return msg.str();
}

// Why the spacing or the radius cannot be used, or "".
std::string CheckSpacingAndRadius(const double spacing[3], double radius, const Dimensions& dims)
{
  std::ostringstream msg;
  for (int a = 0; a < 3; ++a)
  {
    if (!(std::abs(spacing[a]) > 0.0) || !std::isfinite(spacing[a]))
    {
      msg << "The image spacing " << spacing[0] << " " << spacing[1] << " " << spacing[2]
          << " has a zero or invalid value.";
      return msg.str();
    }
  }
  if (!(radius > 0.0) || radius > tissuemesh::gradient::MaximumRadius)
  {
    msg << "Radius is " << radius << " voxels: it must be > 0 and at most "
        << tissuemesh::gradient::MaximumRadius << " voxels.";
    return msg.str();
  }
  const std::array<double, 3> ratios = tissuemesh::gradient::SpacingRatios(spacing);
  for (int a = 0; a < 3; ++a)
  {
    if (radius / ratios[a] > static_cast<double>(dims[a]))
    {
      msg << "Radius " << radius << " voxels is larger than the image, which has " << dims[a]
          << " voxels along axis " << a << ".";
      return msg.str();
    }
  }
  return "";
}

// A float array of n x components values in memory of AllocateLarge, or null.
vtkSmartPointer<vtkFloatArray> LargeFloatArray(const char* name, int64_t n, int components)
{
  auto array = vtkSmartPointer<vtkFloatArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  float* memory = static_cast<float*>(tissuemesh::AllocateLarge(static_cast<size_t>(n * components) * sizeof(float)));
  if (!memory)
  {
    return nullptr;
  }
  array->SetArray(memory, n * components, 0, vtkFloatArray::VTK_DATA_ARRAY_FREE);
  return array;
}

// Port 1: the image corners at their physical places, with CornerLabels and WindowCount.
void FillCornersOutput(const CornerResult& result, vtkImageData* grid, vtkPolyData* out)
{
  int ext[6];
  grid->GetExtent(ext);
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
    grid->TransformContinuousIndexToPhysicalPoint(
      c.Index[0] + ext[0], c.Index[1] + ext[2], c.Index[2] + ext[4], xyz);
    points->SetPoint(i, xyz);
    for (int k = 0; k < 4; ++k)
    {
      cornerLabels->SetTypedComponent(i, k, c.Labels[k]);
    }
    windows->SetValue(i, static_cast<int>(std::min<int64_t>(c.Windows, VTK_INT_MAX)));
    vertices->InsertNextCell(1, &i);
  }
  out->SetPoints(points);
  out->SetVerts(vertices);
  out->GetPointData()->AddArray(cornerLabels);
  out->GetPointData()->AddArray(windows);
  vtkNew<vtkTypeInt64Array> fourWindows;
  fourWindows->SetName("FourLabelWindows");
  fourWindows->InsertNextValue(result.FourLabelWindows);
  vtkNew<vtkTypeInt64Array> manyWindows;
  manyWindows->SetName("ManyLabelWindows");
  manyWindows->InsertNextValue(result.ManyLabelWindows);
  out->GetFieldData()->AddArray(fourWindows);
  out->GetFieldData()->AddArray(manyWindows);
}

// The rotation from image axes to world axes (the transposed inverse of the direction matrix,
// for gradients), in `storage`; null when the direction is the identity.
const double* WorldFromAxes(vtkMatrix3x3* direction, double storage[9])
{
  if (!direction || direction->IsIdentity())
  {
    return nullptr;
  }
  double inverse[9];
  vtkMatrix3x3::Invert(direction->GetData(), inverse);
  vtkMatrix3x3::Transpose(inverse, storage);
  return storage;
}

// Warnings about the cell complex: why port 2 is empty, no junction (unless the image holds a
// single label, said already), lines too close.
std::vector<std::string> ComplexWarnings(
  const tissuemesh::ImageCellComplex& complex, const std::string& error, bool singleLabel)
{
  std::vector<std::string> warnings;
  if (!error.empty())
  {
    warnings.push_back(error + " The junction lines (port 2) are empty; the other outputs are complete.");
    return warnings;
  }
  if (!singleLabel)
  {
    warnings.insert(warnings.end(), complex.Warnings.begin(), complex.Warnings.end());
  }
  if (!complex.Violations.empty())
  {
    const tissuemesh::ComplexViolation& v = complex.Violations[0];
    const auto& a = complex.Lines[v.LineA].Labels;
    const auto& b = complex.Lines[v.LineB].Labels;
    std::ostringstream msg;
    msg << complex.Violations.size() << " pairs of junction lines come closer than "
        << tissuemesh::ImageCellComplexParameters().ValidityDistance
        << " voxel away from their ends (JunctionViolations); the first: line " << v.LineA << " ("
        << a[0] << " " << a[1] << " " << a[2] << ") and line " << v.LineB << " (" << b[0] << " "
        << b[1] << " " << b[2] << ").";
    warnings.push_back(msg.str());
  }
  return warnings;
}

// Cell labels are unsigned 32-bit ids (as mesh.ply and the segmentation tools store them).
constexpr int64_t MaximumLabel = 4294967295LL;
// A warning names at most this many labels.
constexpr size_t NamedLabels = 10;

LabelPieceReport FindPieces(vtkDataArray* labels, const Dimensions& dims, int64_t background)
{
  LabelPieceReport report;
  tissuemesh::WithLabelArray(labels, [&](const auto* values) {
    using T = std::remove_const_t<std::remove_pointer_t<decltype(values)>>;
    report = FindLabelPieces(tissuemesh::LabelImageView<T>{ values, dims, background });
  });
  return report;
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

// Field array SplitLabels (int64 x2: label, pieces) of the corners output.
vtkSmartPointer<vtkTypeInt64Array> SplitLabelsArray(const std::vector<SplitLabel>& split)
{
  auto array = vtkSmartPointer<vtkTypeInt64Array>::New();
  array->SetName("SplitLabels");
  array->SetNumberOfComponents(2);
  array->SetComponentName(0, "Label");
  array->SetComponentName(1, "Pieces");
  for (const SplitLabel& label : split)
  {
    const vtkTypeInt64 tuple[2] = { label.Label, label.Pieces };
    array->InsertNextTypedTuple(tuple);
  }
  return array;
}

// The job's parameters from the filter's properties and the input grid. The complex is computed
// in index space scaled by the spacing (origin 0), then placed with the output grid's origin
// and direction.
void SetJobParameters(LabelGradientFilter* filter, vtkImageData* input, double worldFromAxes[9], PseudoGradientJob& job)
{
  job.Radius = filter->GetRadius();
  job.RefineCorners = filter->GetRefineCorners();
  job.Background = filter->GetBackgroundLabel();
  job.WorldFromAxes = WorldFromAxes(input->GetDirectionMatrix(), worldFromAxes);
  job.ComplexParameters.Spacing = { std::abs(job.Spacing[0]), std::abs(job.Spacing[1]),
    std::abs(job.Spacing[2]) };
  job.ComputeJunctionLines = filter->GetComputeJunctionLines();
  job.ComplexParameters.SmoothingHalfWidth = filter->GetJunctionSmoothing();
  job.ComplexParameters.SimplificationTolerance = filter->GetJunctionTolerance();
  job.ComplexParameters.MergeDistance = filter->GetJunctionMergeDistance();
}

// Fills the three outputs from a finished job; returns the warnings to report.
std::vector<std::string> FillOutputs(vtkImageData* input, vtkDataArray* labels,
  const LabelPieceReport& pieces, PseudoGradientJob& job, vtkFloatArray* field, vtkFloatArray* vectors,
  vtkImageData* output, vtkPolyData* cornersOut, vtkPolyData* junctionsOut)
{
  output->SetExtent(input->GetExtent());
  output->SetOrigin(input->GetOrigin());
  output->SetSpacing(input->GetSpacing());
  output->SetDirectionMatrix(input->GetDirectionMatrix());
  output->GetPointData()->SetScalars(field);
  if (vectors)
  {
    output->GetPointData()->SetVectors(vectors);
  }
  AddCellVolumes(labels, input->GetSpacing(), job.Background, output);
  FillCornersOutput(job.Corners, output, cornersOut);
  cornersOut->GetFieldData()->AddArray(SplitLabelsArray(pieces.Split));
  std::vector<std::string> warnings;
  if (job.Corners.MixedWindows == 0)
  {
    warnings.push_back("The label image holds a single label (the exterior counted as one): the "
                       "pseudo-gradient is constant and there are no corners.");
  }
  for (const std::string& warning : ComplexWarnings(job.Complex, job.ComplexError,
         job.Corners.MixedWindows == 0 || !job.ComputeJunctionLines))
  {
    warnings.push_back(warning);
  }
  if (job.ComplexError.empty() && job.ComputeJunctionLines)
  {
    const auto& spacing = job.ComplexParameters.Spacing;
    const double absSpacing[3] = { spacing[0], spacing[1], spacing[2] };
    tissuemesh::gradient::JunctionLinesToPolyData(job.Complex, absSpacing, output, junctionsOut);
  }
  tissuemesh::CacheArrayRanges(field);
  tissuemesh::CacheArrayRanges(vectors);
  return warnings;
}

} // namespace

LabelGradientFilter::LabelGradientFilter()
{
  const tissuemesh::gradient::PseudoGradientJob defaults;
  this->Radius = defaults.Radius;
  this->BackgroundLabel = defaults.Background;
  this->RefineCorners = defaults.RefineCorners;
  this->JunctionSmoothing = defaults.ComplexParameters.SmoothingHalfWidth;
  this->JunctionTolerance = defaults.ComplexParameters.SimplificationTolerance;
  this->JunctionMergeDistance = defaults.ComplexParameters.MergeDistance;
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(3);
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

double LabelGradientFilter::GetRadiusLimit() const
{
  return tissuemesh::gradient::MaximumRadius;
}

void LabelGradientFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Radius: " << this->Radius << "\n";
  os << indent << "BackgroundLabel: " << this->BackgroundLabel << "\n";
  os << indent << "RefineCorners: " << (this->RefineCorners ? "on" : "off") << "\n";
  os << indent << "ComputeGradientVectors: " << (this->ComputeGradientVectors ? "on" : "off")
     << "\n";
  os << indent << "ComputeJunctionLines: " << (this->ComputeJunctionLines ? "on" : "off") << "\n";
  os << indent << "JunctionSmoothing: " << this->JunctionSmoothing << "\n";
  os << indent << "JunctionTolerance: " << this->JunctionTolerance << "\n";
  os << indent << "JunctionMergeDistance: " << this->JunctionMergeDistance << "\n";
}

vtkImageData* LabelGradientFilter::GetGradientOutput()
{
  return vtkImageData::SafeDownCast(this->GetOutputDataObject(0));
}

vtkPolyData* LabelGradientFilter::GetCornersOutput()
{
  return vtkPolyData::SafeDownCast(this->GetOutputDataObject(1));
}

vtkPolyData* LabelGradientFilter::GetJunctionsOutput()
{
  return vtkPolyData::SafeDownCast(this->GetOutputDataObject(2));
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
  // Port 0 lies on the input grid; ports 1 and 2 are unstructured, so they carry no extent.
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
  for (int port = 1; port < 3; ++port)
  {
    vtkInformation* info = outputVector->GetInformationObject(port);
    info->Remove(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT());
    info->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  }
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

vtkDataArray* LabelGradientFilter::FindLabels(
  vtkInformationVector** inputVector, vtkImageData* input, std::string& problem)
{
  vtkDataArray* labels = this->GetInputArrayToProcess(0, inputVector);
  vtkInformation* selection = this->GetInputArrayInformation(0);
  const char* requested = selection && selection->Has(vtkDataObject::FIELD_NAME())
    ? selection->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (problem.empty() && !labels && requested && *requested)
  {
    problem = std::string("The image has no point array named '") + requested + "' to read labels from.";
  }
  if (!labels)
  {
    // No name chosen (e.g. a proxy created in pvpython before its reader ran): the point scalars.
    labels = input->GetPointData()->GetScalars();
  }
  if (problem.empty() && !labels)
  {
    problem = "The image has no label array: it needs integer point scalars (or select the label "
              "array with SetInputArrayToProcess).";
  }
  return labels;
}

int LabelGradientFilter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* input = vtkImageData::GetData(inputVector[0], 0);
  vtkImageData* output = vtkImageData::GetData(outputVector, 0);
  vtkPolyData* cornersOut = vtkPolyData::GetData(outputVector, 1);
  vtkPolyData* junctionsOut = vtkPolyData::GetData(outputVector, 2);
  if (!input || !output || !cornersOut || !junctionsOut)
  {
    vtkErrorMacro(<< "LabelGradientFilter needs a vtkImageData input.");
    return 0;
  }
  output->Initialize();
  cornersOut->Initialize();
  junctionsOut->Initialize();
  if (tissuemesh::IsSecondaryPiece(outputVector))
  {
    return 1; // piece 0 computes the whole image (PieceRequest.h)
  }

  // Check.
  int ext[6];
  input->GetExtent(ext);
  const Dimensions dims{ int64_t(ext[1]) - ext[0] + 1, int64_t(ext[3]) - ext[2] + 1,
    int64_t(ext[5]) - ext[4] + 1 };
  std::string problem = CheckExtent(ext, dims);
  const int64_t n = dims[0] * dims[1] * dims[2];
  vtkDataArray* labels = this->FindLabels(inputVector, input, problem);
  PseudoGradientJob job;
  job.Dims = dims;
  input->GetSpacing(job.Spacing);
  if (problem.empty())
  {
    problem = CheckLabels(labels, n);
  }
  if (problem.empty())
  {
    problem = CheckSpacingAndRadius(job.Spacing, this->Radius, dims);
  }
  if (!problem.empty())
  {
    vtkErrorMacro(<< problem);
    return 0;
  }

  // Convert.
  double worldFromAxes[9];
  SetJobParameters(this, input, worldFromAxes, job);

  try
  {
    // Labels in another memory layout than VTK's usual one are copied once.
    const vtkSmartPointer<vtkDataArray> contiguous = tissuemesh::ContiguousArray(labels);
    // Labels are cell ids from 0 to 2^32 - 1; a label in separate pieces is one cell still (its
    // surface has several parts), and is named in a warning.
    const LabelPieceReport pieces = FindPieces(contiguous, dims, this->BackgroundLabel);
    if (pieces.Minimum < 0 || pieces.Maximum > MaximumLabel || pieces.AboveInt64)
    {
      vtkErrorMacro(<< "The label image holds label "
                    << (pieces.Minimum < 0 ? std::to_string(pieces.Minimum)
                                           : "above " + std::to_string(MaximumLabel))
                    << ": cell labels are whole numbers from 0 to " << MaximumLabel << ".");
      return 0;
    }
    if (!pieces.Split.empty())
    {
      vtkWarningMacro(<< DescribeSplitLabels(pieces.Split));
    }
    vtkSmartPointer<vtkFloatArray> field = LargeFloatArray("LabelGradient", n, 1);
    vtkSmartPointer<vtkFloatArray> vectors =
      this->ComputeGradientVectors ? LargeFloatArray("LabelGradientVector", n, 3) : nullptr;
    if (!field || (this->ComputeGradientVectors && !vectors))
    {
      vtkErrorMacro(<< "Not enough memory for the pseudo-gradient of " << n << " voxels.");
      return 0;
    }
    job.Field = field->GetPointer(0);
    job.Vectors = vectors ? vectors->GetPointer(0) : nullptr;

    // Compute.
    const tissuemesh::StageCallbacks callbacks = tissuemesh::AlgorithmCallbacks(this);
    tissuemesh::LabelScalar type;
    tissuemesh::ToLabelScalar(contiguous->GetDataType(), type); // CheckLabels accepted it
    const bool completed = tissuemesh::gradient::ComputePseudoGradient(
      type, contiguous->GetVoidPointer(0), job, callbacks);
    if (!completed)
    {
      return 1; // aborted by the user: empty outputs, no error
    }

    // Fill.
    for (const std::string& warning : FillOutputs(
           input, contiguous, pieces, job, field, vectors, output, cornersOut, junctionsOut))
    {
      vtkWarningMacro(<< warning);
    }
  }
  catch (const std::bad_alloc&)
  {
    problem = "Not enough memory for the pseudo-gradient of " + std::to_string(n) + " voxels.";
  }
  catch (const std::exception& e)
  {
    problem = std::string("The pseudo-gradient computation failed: ") + e.what();
  }
  catch (...)
  {
    problem = "The pseudo-gradient computation failed.";
  }
  if (!problem.empty())
  {
    output->Initialize();
    cornersOut->Initialize();
    junctionsOut->Initialize();
    vtkErrorMacro(<< problem);
    return 0;
  }
  return 1;
}
