// SPDX-License-Identifier: BSD-3-Clause
#include "TissueQualityMetrics.h"
#include "PieceRequest.h"
#include "ScalarTypes.h"
#include "ThreadedFor.h"
#include "TissueMeshInput.h"
#include "TissueMeshVersion.h"
#include "TissueQuality.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

vtkStandardNewMacro(TissueQualityMetrics);

namespace
{
namespace q = tissuemesh::quality;
const double NaN = std::numeric_limits<double>::quiet_NaN();

// Reads an n x components integer-valued cell or point array into int64.
bool ReadInt64Tuples(vtkDataArray* array, vtkIdType first, vtkIdType count, int components,
  std::vector<int64_t>& out)
{
  if (!array || array->GetNumberOfComponents() != components ||
    array->GetNumberOfTuples() < first + count)
  {
    return false;
  }
  out.resize(static_cast<size_t>(count) * components);
  if (auto* a64 = vtkTypeInt64Array::FastDownCast(array))
  {
    const auto* p = a64->GetPointer(0) + first * components;
    std::copy(p, p + out.size(), out.begin());
    return true;
  }
  for (vtkIdType i = 0; i < count; ++i)
  {
    for (int k = 0; k < components; ++k)
    {
      out[static_cast<size_t>(i) * components + k] =
        static_cast<int64_t>(std::llround(array->GetComponent(first + i, k)));
    }
  }
  return true;
}

} // namespace

const char* TissueQualityMetrics::CriterionName(int row)
{
  return q::CriterionRowName(row);
}

int TissueQualityMetrics::NumberOfCriteria()
{
  return q::NumberOfCriterionRows;
}

const char* TissueQualityMetrics::GetLibraryVersion()
{
  return TISSUEMESH_GIT_DESCRIBE;
}

double TissueQualityMetrics::GetCriterionSeconds(int row) const
{
  return row >= 0 && row < q::NumberOfCriterionRows ? this->Seconds[row] : 0.0;
}

TissueQualityMetrics::TissueQualityMetrics()
{
  const tissuemesh::quality::QualityInput defaults;
  this->BackgroundLabel = defaults.BackgroundLabel;
  this->ComputeDice = defaults.ComputeDice;
  this->ComputeImageReference = defaults.ComputeImageReference;
  this->SetNumberOfInputPorts(3);
  this->SetNumberOfOutputPorts(3);
  // The label image's active point scalars (port 1).
  this->SetInputArrayToProcess(
    0, 1, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

void TissueQualityMetrics::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "BackgroundLabel: " << this->BackgroundLabel << "\n";
  os << indent << "TargetValue: " << this->TargetValue << "\n";
  os << indent << "ComputeDice: " << (this->ComputeDice ? "On" : "Off") << "\n";
  os << indent << "ComputeImageReference: " << (this->ComputeImageReference ? "On" : "Off") << "\n";
}

int TissueQualityMetrics::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 0)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  }
  else if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  else
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPointSet");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

int TissueQualityMetrics::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 2 ? "vtkPolyData" : "vtkTable");
  return 1;
}

int TissueQualityMetrics::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // The whole label image is needed (cell volumes), on piece 0 only (PieceRequest.h).
  tissuemesh::RequestWholeImageOnFirstPiece(
    inputVector[1]->GetInformationObject(0), tissuemesh::IsSecondaryPiece(outputVector));
  return 1;
}


namespace
{
// The mesh's points, triangles and labels (TissueMeshInput.h, the adapter shared with
// EnergyMeshOptimizer); LabelProblem says why the labels are unusable. Returns the number of cells
// that are not triangles (left out), or -1 with `error` set when the mesh cannot be read.
vtkIdType ReadMesh(vtkPolyData* mesh, q::QualityInput& in, std::string& error)
{
  tissuemesh::TissueMeshArrays arrays;
  if (!tissuemesh::ReadTissueMesh(mesh, arrays, error))
  {
    return -1;
  }
  in.Points = std::move(arrays.Points);
  in.Triangles = std::move(arrays.Triangles);
  in.Labels = std::move(arrays.Labels);
  in.LabelProblem = arrays.LabelProblem;
  const vtkIdType skipped = arrays.OtherCells;
  // What the mesher's refinement rounds added (CellComplexMesher's field data, passed on).
  vtkFieldData* fd = mesh->GetFieldData();
  vtkDataArray* rounds = fd ? fd->GetArray("RefinementRounds") : nullptr;
  vtkDataArray* added = fd ? fd->GetArray("RefinementTriangles") : nullptr;
  if (rounds && added && rounds->GetNumberOfTuples() > 0 && added->GetNumberOfTuples() > 0)
  {
    in.RefinementRounds = static_cast<int>(rounds->GetComponent(0, 0));
    in.RefinementTriangles = static_cast<int64_t>(added->GetComponent(0, 0));
  }
  return skipped;
}

// The image as the quality code reads it; ImageProblem says why it is unusable.
void ReadImage(vtkImageData* image, vtkDataArray* scalars, q::QualityInput& in)
{
  in.HaveImage = true;
  double spacing[3], origin[3];
  int extent[6];
  image->GetSpacing(spacing);
  image->GetOrigin(origin);
  image->GetExtent(extent);
  for (int i = 0; i < 3; ++i)
  {
    in.Image.Dimensions[i] = std::max(0, extent[2 * i + 1] - extent[2 * i] + 1);
    in.Image.Spacing[i] = spacing[i];
    in.Image.Origin[i] = origin[i] + extent[2 * i] * spacing[i];
  }
  std::string& problem = in.ImageProblem;
  if (!scalars)
  {
    problem = "the label image has no point scalars";
  }
  else if (!tissuemesh::IsIntegerScalarType(scalars->GetDataType()) ||
    scalars->GetNumberOfComponents() != 1 || !tissuemesh::ToLabelScalar(scalars->GetDataType(), in.Image.Type))
  {
    problem = std::string("the label image's array '") +
      (scalars->GetName() ? scalars->GetName() : "") + "' is not one integer component (" +
      scalars->GetDataTypeAsString() + " x" + std::to_string(scalars->GetNumberOfComponents()) + ")";
  }
  else if (scalars->GetNumberOfTuples() != image->GetNumberOfPoints())
  {
    problem = "the label image's scalars do not match its points";
  }
  else if (!(std::min({ spacing[0], spacing[1], spacing[2] }) > 0.0))
  {
    problem = "the label image's spacing is not positive";
  }
  else
  {
    in.Image.Data = scalars->GetVoidPointer(0);
  }
}

void ReadCorners(vtkPointSet* corners, q::QualityInput& in)
{
  in.HaveCorners = true;
  const vtkIdType n = corners->GetNumberOfPoints();
  in.Corners.resize(3 * static_cast<size_t>(n));
  for (vtkIdType i = 0; i < n; ++i)
  {
    corners->GetPoint(i, &in.Corners[3 * i]);
  }
  std::vector<int64_t> flat;
  if (n > 0 && ReadInt64Tuples(corners->GetPointData()->GetArray("CornerLabels"), 0, n, 4, flat))
  {
    in.HaveCornerLabels = true;
    in.CornerLabels.resize(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      in.CornerLabels[i] = { { flat[4 * i], flat[4 * i + 1], flat[4 * i + 2], flat[4 * i + 3] } };
    }
  }
}

void FillCriteria(const q::QualityReport& report, double targetValue, vtkTable* table)
{
  vtkNew<vtkStringArray> name;
  name->SetName("Criterion");
  vtkNew<vtkDoubleArray> value, target, reference;
  value->SetName("Value");
  target->SetName("Target");
  reference->SetName("ImageReference");
  vtkNew<vtkIntArray> computed;
  computed->SetName("Computed");
  vtkNew<vtkTypeInt64Array> count;
  count->SetName("Count");
  vtkNew<vtkStringArray> note;
  note->SetName("Note");
  for (int r = 0; r < q::NumberOfCriterionRows; ++r)
  {
    const q::Criterion& row = report.Rows[r];
    name->InsertNextValue(q::CriterionRowName(r));
    value->InsertNextValue(row.Computed ? row.Value : NaN);
    target->InsertNextValue(targetValue);
    computed->InsertNextValue(row.Computed ? 1 : 0);
    count->InsertNextValue(row.Count);
    note->InsertNextValue(row.Note);
    reference->InsertNextValue(row.ImageReference);
  }
  for (vtkAbstractArray* a : std::initializer_list<vtkAbstractArray*>{ name, value, target,
         computed, count, note, reference })
  {
    table->AddColumn(a);
  }
  vtkNew<vtkTypeInt64Array> spurious, folded, box;
  spurious->SetName("SpuriousCorners");
  spurious->InsertNextValue(report.SpuriousCorners);
  folded->SetName("FoldedCorners");
  folded->InsertNextValue(report.FoldedCorners);
  table->GetFieldData()->AddArray(folded);
  box->SetName("BoxCorners");
  box->InsertNextValue(report.BoxCorners);
  vtkNew<vtkStringArray> version;
  version->SetName("TissueMeshVersion");
  version->InsertNextValue(TISSUEMESH_GIT_DESCRIBE);
  table->GetFieldData()->AddArray(spurious);
  table->GetFieldData()->AddArray(box);
  table->GetFieldData()->AddArray(version);
}

void FillCells(const q::QualityReport& report, vtkTable* table)
{
  const vtkIdType n = static_cast<vtkIdType>(report.CellLabel.size());
  auto addDouble = [&](const char* name, const std::vector<double>& v) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->SetNumberOfValues(n);
    std::copy(v.begin(), v.end(), a->GetPointer(0));
    table->AddColumn(a);
  };
  auto addInt = [&](const char* name, const auto& v) {
    vtkNew<vtkIntArray> a;
    a->SetName(name);
    a->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      a->SetValue(i, static_cast<int>(v[i]));
    }
    table->AddColumn(a);
  };
  vtkNew<vtkTypeInt64Array> label;
  label->SetName("Label");
  label->SetNumberOfValues(n);
  std::copy(report.CellLabel.begin(), report.CellLabel.end(), label->GetPointer(0));
  table->AddColumn(label);
  addDouble("MeshVolume", report.MeshVolume);
  addDouble("ImageVolume", report.ImageVolume);
  addDouble("HullVolume", report.HullVolume);
  addDouble("Convexity", report.Convexity);
  addInt("Triangles", report.Triangles);
  addInt("Neighbors", report.Neighbors);
  addDouble("SurfaceArea", report.SurfaceArea);
  addDouble("ExteriorArea", report.ExteriorArea);
  addInt("OnSurface", report.OnSurface);
  addInt("Closed", report.Closed);
  addInt("InImage", report.InImage);
  addDouble("Dice", report.Dice);
  addDouble("VoxelConvexity", report.VoxelConvexity);
  addInt("OnImageBox", report.OnBox);
}

// The scored mesh: the input with the per-point corner marks.
void FillScoredMesh(vtkPolyData* input, const q::QualityReport& report, vtkPolyData* output)
{
  output->ShallowCopy(input);
  if (report.CornerMark.size() != static_cast<size_t>(input->GetNumberOfPoints()))
  {
    return;
  }
  vtkNew<vtkUnsignedCharArray> mark, spurious;
  mark->SetName("SurfaceCorner");
  spurious->SetName("SpuriousCorner");
  const vtkIdType n = input->GetNumberOfPoints();
  mark->SetNumberOfValues(n);
  spurious->SetNumberOfValues(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    mark->SetValue(i, report.CornerMark[i]);
    spurious->SetValue(i, report.CornerMark[i] == q::SpuriousCorner ? 1 : 0);
  }
  vtkNew<vtkDoubleArray> deviation;
  deviation->SetName("CornerAngleDeviation");
  deviation->SetNumberOfValues(n);
  std::copy(report.CornerDeviation.begin(), report.CornerDeviation.end(), deviation->GetPointer(0));
  output->GetPointData()->AddArray(mark);
  output->GetPointData()->AddArray(spurious);
  output->GetPointData()->AddArray(deviation);
}
} // namespace

vtkDataArray* TissueQualityMetrics::LabelArray(vtkImageData* image)
{
  // The array named by SetInputArrayToProcess(0, ...), looked up in the image whatever port the
  // caller wrote (ParaView's array selection does not always say port 1); otherwise the active
  // point scalars. An empty name is no choice at all (ParaView's default before the user picks).
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
  const char* name = arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME())
    ? arrayInfo->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (name && *name != '\0')
  {
    scalars = image->GetPointData()->GetArray(name);
    if (!scalars)
    {
      vtkWarningMacro(<< "The label image has no point array '" << name
                      << "'; its active scalars are used.");
      scalars = image->GetPointData()->GetScalars();
    }
  }
  return scalars;
}

int TissueQualityMetrics::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* mesh = vtkPolyData::GetData(inputVector[0], 0);
  vtkImageData* image = vtkImageData::GetData(inputVector[1], 0);
  vtkPointSet* corners = vtkPointSet::GetData(inputVector[2], 0);
  vtkTable* criteriaTable = vtkTable::GetData(outputVector, 0);
  vtkTable* cellTable = vtkTable::GetData(outputVector, 1);
  vtkPolyData* scoredMesh = vtkPolyData::GetData(outputVector, 2);
  if (!mesh || !criteriaTable || !cellTable || !scoredMesh)
  {
    vtkErrorMacro(<< "Input must be a vtkPolyData tissue mesh.");
    return 0;
  }
  if (tissuemesh::IsSecondaryPiece(outputVector))
  {
    criteriaTable->Initialize();
    cellTable->Initialize();
    scoredMesh->Initialize();
    return 1; // piece 0 scores the whole mesh (PieceRequest.h)
  }
  std::fill(std::begin(this->Seconds), std::end(this->Seconds), 0.0);
  this->PreparationSeconds = 0.0;
  this->SetProgressText("Reading the mesh");
  this->UpdateProgress(0.0);

  q::QualityInput in;
  q::QualityReport report;
  try
  {
    in.BackgroundLabel = this->BackgroundLabel;
    in.ComputeDice = this->ComputeDice;
    in.ComputeImageReference = this->ComputeImageReference;
    std::string meshError;
    const vtkIdType skipped = ReadMesh(mesh, in, meshError);
    if (skipped < 0)
    {
      vtkErrorMacro(<< "Cannot read the mesh: " << meshError);
      return 0;
    }
    if (skipped > 0)
    {
      vtkWarningMacro(<< skipped << " cells of the mesh are not triangles and were ignored "
                      << "(a tissue mesh holds triangles only).");
    }
    if (image)
    {
      ReadImage(image, this->LabelArray(image), in);
      if (image->GetDirectionMatrix() && !image->GetDirectionMatrix()->IsIdentity())
      {
        vtkWarningMacro(<< "The label image has a direction matrix; it is ignored.");
      }
    }
    if (corners)
    {
      ReadCorners(corners, in);
    }

    // ThreadedFor: an exception in a loop body reaches this thread (vtkSMPTools' workers would
    // end the process).
    const tissuemesh::StageCallbacks callbacks = tissuemesh::AlgorithmCallbacks(this);
    report = q::ComputeTissueQuality(in, callbacks);
  }
  catch (const std::exception& e)
  {
    report.Fatal = std::string("Quality criteria failed: ") + e.what();
  }
  for (const std::string& e : report.Errors)
  {
    vtkErrorMacro(<< e);
  }
  for (const std::string& w : report.Warnings)
  {
    vtkWarningMacro(<< w);
  }
  if (!report.Fatal.empty())
  {
    vtkErrorMacro(<< report.Fatal);
    return 0;
  }
  if (report.Aborted)
  {
    return 1;
  }
  std::copy(report.Seconds.begin(), report.Seconds.end(), std::begin(this->Seconds));
  this->PreparationSeconds = report.PreparationSeconds;
  FillCriteria(report, this->TargetValue, criteriaTable);
  FillCells(report, cellTable);
  FillScoredMesh(mesh, report, scoredMesh);
  this->SetProgressText(nullptr);
  this->UpdateProgress(1.0);
  return 1;
}
