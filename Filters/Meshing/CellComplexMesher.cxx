// SPDX-License-Identifier: BSD-3-Clause
#include "CellComplexMesher.h"
#include "PieceRequest.h"
#include "ScalarTypes.h"
#include "ThreadedFor.h"

#include "CellComplexMeshing.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <exception>
#include <sstream>

vtkStandardNewMacro(CellComplexMesher);

namespace
{

// One VTK array of the given type holding `values`, one component each.
template <typename ArrayType, typename Value>
vtkSmartPointer<ArrayType> ValueArray(const char* name, const std::vector<Value>& values)
{
  vtkNew<ArrayType> array;
  array->SetName(name);
  array->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (size_t i = 0; i < values.size(); ++i)
  {
    array->SetValue(static_cast<vtkIdType>(i), values[i]);
  }
  return array;
}

vtkSmartPointer<vtkTypeInt64Array> Int64Array(const char* name, const std::vector<int64_t>& values)
{
  return ValueArray<vtkTypeInt64Array>(name, values);
}

vtkSmartPointer<vtkDoubleArray> DoubleArray(const char* name, const std::vector<double>& values)
{
  return ValueArray<vtkDoubleArray>(name, values);
}

vtkSmartPointer<vtkPoints> MakePoints(const std::vector<double>& xyz)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(xyz.size() / 3));
  for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i)
  {
    points->SetPoint(i, &xyz[static_cast<size_t>(3 * i)]);
  }
  return points;
}
}

CellComplexMesher::CellComplexMesher()
{
  const tissuemesh::CellComplexMeshingParameters defaults;
  this->FacetDistance = defaults.FacetDistance;
  this->FacetSize = defaults.FacetSize;
  this->FacetAngle = defaults.FacetAngle;
  this->CellRadiusEdgeRatio = defaults.CellRadiusEdgeRatio;
  this->TetrahedronSize = defaults.TetrahedronSize;
  this->BackgroundLabel = defaults.BackgroundLabel;
  this->MinimumCellVoxels = static_cast<vtkIdType>(defaults.MinimumCellVoxels);
  this->RandomSeed = static_cast<int>(defaults.RandomSeed);
  this->UseParallel = defaults.UseParallel;
  this->MaximumNumberOfVertices = static_cast<vtkIdType>(defaults.MaximumNumberOfVertices);
  this->MaximumSeedingRounds = defaults.MaximumSeedingRounds;
  this->ProtectJunctions = defaults.ProtectJunctions;
  this->JunctionEdgeSize = defaults.JunctionEdgeSize;
  this->JunctionBallRadius = defaults.JunctionBallRadius;
  this->JunctionMergeDistance = defaults.JunctionMergeDistance;
  this->CoarsenSurface = defaults.CoarsenSurface;
  this->SurfaceEdgeLength = defaults.SurfaceEdgeLength;
  this->CoarseningDistanceRatio = defaults.CoarseningDistanceRatio;
  this->SpacedJunctionBalls = defaults.SpacedJunctionBalls;
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(2);
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

bool CellComplexMesher::HasParallelSupport()
{
  return tissuemesh::CellComplexMeshingHasParallel();
}

double CellComplexMesher::GetFacetDistanceLimit() const
{
  return tissuemesh::CellComplexMeshingParameters::FacetDistanceLimit;
}

double CellComplexMesher::GetFacetAngleLimit() const
{
  return tissuemesh::CellComplexMeshingParameters::FacetAngleLimit;
}

int CellComplexMesher::GetMaximumSeedingRoundsLimit() const
{
  return tissuemesh::CellComplexMeshingParameters::MaximumSeedingRoundsLimit;
}

vtkUnstructuredGrid* CellComplexMesher::GetTetrahedra()
{
  return vtkUnstructuredGrid::SafeDownCast(this->GetOutputDataObject(1));
}

int CellComplexMesher::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int CellComplexMesher::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 0 ? "vtkPolyData" : "vtkUnstructuredGrid");
  return 1;
}

int CellComplexMesher::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // One conformal mesh of the whole image, on piece 0 only (PieceRequest.h).
  tissuemesh::RequestWholeImageOnFirstPiece(
    inputVector[0]->GetInformationObject(0), tissuemesh::IsSecondaryPiece(outputVector));
  return 1;
}

namespace
{
// Port 0: the tissue mesh, with its labels, its points' cell counts and junctions, and the
// field arrays that say what was meshed.
void FillSurface(const tissuemesh::CellComplexMeshingResult& result, bool withJunctions,
  vtkPolyData* surface)
{
  const auto& stats = result.Statistics;
  surface->SetPoints(MakePoints(result.SurfacePoints));
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(static_cast<vtkIdType>(result.Triangles.size()),
    static_cast<vtkIdType>(3 * result.Triangles.size()));
  for (const auto& t : result.Triangles)
  {
    const vtkIdType ids[3] = { t[0], t[1], t[2] };
    polys->InsertNextCell(3, ids);
  }
  surface->SetPolys(polys);
  vtkNew<vtkTypeInt64Array> cellLabels;
  cellLabels->SetName("CellLabels");
  cellLabels->SetNumberOfComponents(2);
  cellLabels->SetNumberOfTuples(static_cast<vtkIdType>(result.TriangleLabels.size()));
  for (size_t t = 0; t < result.TriangleLabels.size(); ++t)
  {
    cellLabels->SetTypedComponent(static_cast<vtkIdType>(t), 0, result.TriangleLabels[t][0]);
    cellLabels->SetTypedComponent(static_cast<vtkIdType>(t), 1, result.TriangleLabels[t][1]);
  }
  surface->GetCellData()->AddArray(cellLabels);
  surface->GetPointData()->AddArray(
    ValueArray<vtkUnsignedCharArray>("CellCount", result.PointCellCount));
  if (withJunctions && !result.PointJunction.empty())
  {
    surface->GetPointData()->AddArray(
      ValueArray<vtkIntArray>("JunctionLine", result.PointJunction));
    vtkNew<vtkTypeInt64Array> junctionLabels;
    junctionLabels->SetName("JunctionLabels");
    junctionLabels->SetNumberOfComponents(3);
    junctionLabels->SetNumberOfTuples(static_cast<vtkIdType>(result.JunctionLabels.size()));
    for (size_t l = 0; l < result.JunctionLabels.size(); ++l)
    {
      for (int k = 0; k < 3; ++k)
      {
        junctionLabels->SetTypedComponent(static_cast<vtkIdType>(l), k, result.JunctionLabels[l][k]);
      }
    }
    surface->GetFieldData()->AddArray(junctionLabels);
  }
  surface->GetFieldData()->AddArray(Int64Array("Labels", result.Labels));
  surface->GetFieldData()->AddArray(Int64Array("MissingLabels", result.MissingLabels));
  // The refinement rounds after the first, and the triangles they added (counted before the
  // coarsening): their extra seeds make small triangles around the re-seeded cells, which every
  // criterion that counts triangles sees.
  surface->GetFieldData()->AddArray(
    Int64Array("RefinementRounds", { std::max<int64_t>(0, stats.NumberOfRounds - 1) }));
  surface->GetFieldData()->AddArray(Int64Array("RefinementTriangles",
    { std::max<int64_t>(0, stats.NumberOfMesh3Triangles - stats.NumberOfFirstRoundTriangles) }));
  surface->GetFieldData()->AddArray(
    Int64Array("RepairedSurfaceCorners", { stats.NumberOfRepairedCorners }));
  // The sizes the run used, automatic ones included, in voxels of the smallest spacing.
  surface->GetFieldData()->AddArray(DoubleArray("FacetDistanceUsed", { stats.FacetDistanceVoxels }));
  surface->GetFieldData()->AddArray(
    DoubleArray("SurfaceEdgeLengthUsed", { stats.SurfaceEdgeLengthVoxels }));
}

// Port 1: the labelled tetrahedra.
void FillTetrahedra(const tissuemesh::CellComplexMeshingResult& result, vtkUnstructuredGrid* volume)
{
  volume->SetPoints(MakePoints(result.VolumePoints));
  vtkNew<vtkCellArray> tets;
  tets->AllocateExact(static_cast<vtkIdType>(result.Tetrahedra.size()),
    static_cast<vtkIdType>(4 * result.Tetrahedra.size()));
  for (const auto& t : result.Tetrahedra)
  {
    const vtkIdType ids[4] = { t[0], t[1], t[2], t[3] };
    tets->InsertNextCell(4, ids);
  }
  volume->SetCells(VTK_TETRA, tets);
  volume->GetCellData()->AddArray(Int64Array("Label", result.TetrahedronLabels));
  volume->GetFieldData()->AddArray(Int64Array("Labels", result.Labels));
  volume->GetFieldData()->AddArray(Int64Array("MissingLabels", result.MissingLabels));
}
} // namespace

//------------------------------------------------------------------------------
vtkDataArray* CellComplexMesher::FindLabels(vtkInformationVector** inputVector, vtkImageData* input)
{
  vtkDataArray* scalars = this->GetInputArrayToProcess(0, inputVector);
  vtkInformation* selection = this->GetInputArrayInformation(0);
  const char* requested = selection && selection->Has(vtkDataObject::FIELD_NAME())
    ? selection->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (scalars == nullptr)
  {
    // No array chosen, or one the image does not have (pvpython may preselect an array of the
    // previously active source): the point scalars.
    scalars = input->GetPointData()->GetScalars();
    if (scalars != nullptr && requested != nullptr && *requested != '\0')
    {
      vtkWarningMacro(<< "The image has no point array named '" << requested
                      << "': the labels are read from its point scalars '"
                      << (scalars->GetName() ? scalars->GetName() : "") << "'.");
    }
  }
  if (scalars == nullptr)
  {
    vtkErrorMacro(<< "The label image has no point scalars (choose the label array).");
  }
  return scalars;
}

//------------------------------------------------------------------------------
tissuemesh::CellComplexMeshingParameters CellComplexMesher::MeshingParameters() const
{
  tissuemesh::CellComplexMeshingParameters parameters;
  parameters.FacetDistance = this->FacetDistance;
  parameters.FacetSize = this->FacetSize;
  parameters.FacetAngle = this->FacetAngle;
  parameters.CellRadiusEdgeRatio = this->CellRadiusEdgeRatio;
  parameters.TetrahedronSize = this->TetrahedronSize;
  parameters.BackgroundLabel = this->BackgroundLabel;
  parameters.MinimumCellVoxels = this->MinimumCellVoxels;
  parameters.RandomSeed = static_cast<uint32_t>(this->RandomSeed);
  parameters.UseParallel = this->UseParallel;
  parameters.MaximumNumberOfVertices = this->MaximumNumberOfVertices;
  parameters.MaximumSeedingRounds = this->MaximumSeedingRounds;
  parameters.ProtectJunctions = this->ProtectJunctions;
  parameters.JunctionEdgeSize = this->JunctionEdgeSize;
  parameters.JunctionBallRadius = this->JunctionBallRadius;
  parameters.JunctionMergeDistance = this->JunctionMergeDistance;
  parameters.CoarsenSurface = this->CoarsenSurface;
  parameters.SurfaceEdgeLength = this->SurfaceEdgeLength;
  parameters.CoarseningDistanceRatio = this->CoarseningDistanceRatio;
  parameters.SpacedJunctionBalls = this->SpacedJunctionBalls;
  return parameters;
}

//------------------------------------------------------------------------------
void CellComplexMesher::KeepStatistics(const tissuemesh::CellComplexMeshingStatistics& stats)
{
  this->FacetDistanceUsed = stats.FacetDistanceVoxels;
  this->NumberOfRounds = stats.NumberOfRounds;
  this->NumberOfAddedSeeds = stats.NumberOfAddedSeeds;
  this->NumberOfTriangulationVertices = stats.NumberOfVertices;
  this->LabelSeconds = stats.TimeLabels;
  this->SeedSeconds = stats.TimeSeeds;
  this->RefineSeconds = stats.TimeRefine;
  this->NumberOfJunctionLines = stats.NumberOfJunctionLines;
  this->NumberOfUnprotectedLines = stats.NumberOfUnprotectedLines;
  this->NumberOfProtectingVertices = stats.NumberOfProtectingVertices;
  this->JunctionSeconds = stats.TimeJunctions + stats.TimeProtect;
  this->ExtractSeconds = stats.TimeExtract;
  this->CoarsenSeconds = stats.TimeCoarsen;
}

//------------------------------------------------------------------------------
int CellComplexMesher::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* input = vtkImageData::GetData(inputVector[0], 0);
  vtkPolyData* surface = vtkPolyData::GetData(outputVector, 0);
  vtkUnstructuredGrid* volume = vtkUnstructuredGrid::GetData(outputVector, 1);
  if (input == nullptr || surface == nullptr || volume == nullptr)
  {
    vtkErrorMacro(<< "CellComplexMesher needs a vtkImageData input.");
    return 0;
  }
  if (tissuemesh::IsSecondaryPiece(outputVector))
  {
    surface->Initialize();
    volume->Initialize();
    return 1; // piece 0 meshes the whole image (PieceRequest.h)
  }
  int dims[3];
  input->GetDimensions(dims);
  if (input->GetNumberOfPoints() == 0 || dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0)
  {
    vtkErrorMacro(<< "The label image is empty.");
    return 0;
  }
  vtkDataArray* scalars = this->FindLabels(inputVector, input);
  if (scalars == nullptr)
  {
    return 0;
  }
  tissuemesh::LabelScalar type;
  if (!tissuemesh::ToLabelScalar(scalars->GetDataType(), type))
  {
    vtkErrorMacro(<< "Labels must be integers (8 to 64 bits); array '"
                  << (scalars->GetName() ? scalars->GetName() : "") << "' is "
                  << scalars->GetDataTypeAsString() << ".");
    return 0;
  }
  if (scalars->GetNumberOfComponents() != 1 ||
    scalars->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    vtkErrorMacro(<< "The label array must have one component per image point.");
    return 0;
  }
  const vtkSmartPointer<vtkDataArray> contiguous = tissuemesh::ContiguousArray(scalars);

  tissuemesh::LabelImageBuffer view;
  view.Data = contiguous->GetVoidPointer(0);
  view.Type = type;
  double spacing[3], origin[3];
  input->GetSpacing(spacing);
  input->GetOrigin(origin);
  int extent[6];
  input->GetExtent(extent);
  for (int a = 0; a < 3; ++a)
  {
    view.Dimensions[a] = dims[a];
    view.Spacing[a] = spacing[a];
    // The first point of the extent, which need not be index 0.
    view.Origin[a] = origin[a] + extent[2 * a] * spacing[a];
  }
  if (input->GetDirectionMatrix() != nullptr && !input->GetDirectionMatrix()->IsIdentity())
  {
    vtkWarningMacro(<< "The image direction matrix is ignored (the mesh is axis-aligned).");
  }

  const tissuemesh::CellComplexMeshingParameters parameters = this->MeshingParameters();

  const tissuemesh::StageCallbacks callbacks = tissuemesh::AlgorithmCallbacks(this);

  tissuemesh::CellComplexMeshingResult result;
  std::string error;
  bool ok = false;
  try
  {
    ok = tissuemesh::MeshCellComplex(view, parameters, result, error, callbacks);
  }
  catch (...)
  {
    error = "meshing failed with an unexpected exception";
  }
  this->SetProgressText(nullptr);
  if (!ok)
  {
    vtkErrorMacro(<< "CellComplexMesher: " << error);
    return 0;
  }
  this->KeepStatistics(result.Statistics);
  for (const std::string& warning : result.Warnings)
  {
    vtkWarningMacro(<< warning);
  }

  FillSurface(result, this->ProtectJunctions, surface);
  FillTetrahedra(result, volume);
  return 1;
}

void CellComplexMesher::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FacetDistance: " << this->FacetDistance << "\n";
  os << indent << "FacetSize: " << this->FacetSize << "\n";
  os << indent << "FacetAngle: " << this->FacetAngle << "\n";
  os << indent << "CellRadiusEdgeRatio: " << this->CellRadiusEdgeRatio << "\n";
  os << indent << "TetrahedronSize: " << this->TetrahedronSize << "\n";
  os << indent << "BackgroundLabel: " << this->BackgroundLabel << "\n";
  os << indent << "MinimumCellVoxels: " << this->MinimumCellVoxels << "\n";
  os << indent << "RandomSeed: " << this->RandomSeed << "\n";
  os << indent << "UseParallel: " << this->UseParallel << "\n";
  os << indent << "MaximumNumberOfVertices: " << this->MaximumNumberOfVertices << "\n";
  os << indent << "MaximumSeedingRounds: " << this->MaximumSeedingRounds << "\n";
  os << indent << "ProtectJunctions: " << (this->ProtectJunctions ? "on" : "off") << "\n";
  os << indent << "JunctionEdgeSize: " << this->JunctionEdgeSize << "\n";
  os << indent << "JunctionBallRadius: " << this->JunctionBallRadius << "\n";
  os << indent << "JunctionMergeDistance: " << this->JunctionMergeDistance << "\n";
  os << indent << "CoarsenSurface: " << (this->CoarsenSurface ? "on" : "off") << "\n";
  os << indent << "SurfaceEdgeLength: " << this->SurfaceEdgeLength << "\n";
  os << indent << "CoarseningDistanceRatio: " << this->CoarseningDistanceRatio << "\n";
  os << indent << "SpacedJunctionBalls: " << (this->SpacedJunctionBalls ? "on" : "off") << "\n";
}
