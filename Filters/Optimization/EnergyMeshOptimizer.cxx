// SPDX-License-Identifier: BSD-3-Clause
#include "EnergyMeshOptimizer.h"
#include "PieceRequest.h"
#include "ScalarTypes.h"
#include "TissueMeshInput.h"

#include "CornerMatching.h"
#include "GradientEnergy.h"
#include "LabelImageView.h"
#include "MeshOptimization.h"
#include "SpatialOrder.h"
#include "ThreadedFor.h"
#include "TissueTopology.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTypeInt64Array.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <vector>

vtkStandardNewMacro(EnergyMeshOptimizer);

namespace
{
// An uninitialised array of `tuples` x 3 doubles.
vtkSmartPointer<vtkDoubleArray> NewVectorArray(vtkIdType tuples)
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(tuples);
  return a;
}

vtkSmartPointer<vtkDoubleArray> Series(const char* name, const std::vector<double>& values)
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (size_t i = 0; i < values.size(); ++i)
  {
    a->SetValue(static_cast<vtkIdType>(i), values[i]);
  }
  return a;
}

vtkSmartPointer<vtkTypeInt64Array> Counts(const char* name, const std::vector<int64_t>& values)
{
  auto a = vtkSmartPointer<vtkTypeInt64Array>::New();
  a->SetName(name);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (size_t i = 0; i < values.size(); ++i)
  {
    a->SetValue(static_cast<vtkIdType>(i), values[i]);
  }
  return a;
}
// The optimiser's energies, one value per iteration, as field arrays.
void AddEnergyHistory(const std::vector<tissuemesh::EnergyValues>& history, vtkFieldData* fd)
{
  std::vector<double> eg, ep, el, eq, es, et;
  for (const auto& e : history)
  {
    eg.push_back(e.Gradient);
    ep.push_back(e.Planarity);
    el.push_back(e.Line);
    eq.push_back(e.Quality);
    es.push_back(e.Size);
    et.push_back(e.Total);
  }
  fd->AddArray(Series("EnergyGradient", eg));
  fd->AddArray(Series("EnergyPlanarity", ep));
  fd->AddArray(Series("EnergyLine", el));
  fd->AddArray(Series("EnergyQuality", eq));
  fd->AddArray(Series("EnergySize", es));
  fd->AddArray(Series("EnergyTotal", et));
}
// The protected points (JunctionLine not -1) the optimiser must keep on their junction, in the
// new numbering: line points and corners, leaving out matched corners (they travel) and unused
// points.
void JunctionPoints(vtkDataArray* junction, const std::vector<int64_t>& oldToNew,
  const tissuemesh::TissueTopology& topology, const std::vector<tissuemesh::CornerMatch>& matches,
  std::vector<int32_t>& lineVertices, std::vector<int32_t>& heldCorners)
{
  const vtkIdType nPoints = static_cast<vtkIdType>(oldToNew.size());
  std::vector<char> matched(static_cast<size_t>(nPoints), 0);
  for (const tissuemesh::CornerMatch& m : matches)
  {
    matched[static_cast<size_t>(m.Vertex)] = 1;
  }
  for (vtkIdType old = 0; old < nPoints; ++old)
  {
    const int64_t v = oldToNew[old];
    const double line = junction->GetComponent(old, 0);
    if (line != -1.0 && !matched[static_cast<size_t>(v)] &&
      topology.VertexTriangles.Size(static_cast<int32_t>(v)) > 0)
    {
      (line >= 0.0 ? lineVertices : heldCorners).push_back(static_cast<int32_t>(v));
    }
  }
}

// The optimised points in the input's numbering and physical units, and their Displacement.
void SetMovedPoints(const std::vector<double>& physical, const std::vector<double>& points,
  const std::vector<double>& result, const std::vector<int64_t>& oldToNew, double unit,
  vtkPolyData* output)
{
  const vtkIdType nPoints = static_cast<vtkIdType>(oldToNew.size());
  vtkSmartPointer<vtkDoubleArray> pointArray = NewVectorArray(nPoints);
  vtkNew<vtkPoints> outPoints;
  outPoints->SetData(pointArray);
  vtkSmartPointer<vtkDoubleArray> displacement = NewVectorArray(nPoints);
  displacement->SetName("Displacement");
  double* outP = pointArray->GetPointer(0);
  double* outD = displacement->GetPointer(0);
  for (vtkIdType i = 0; i < nPoints; ++i)
  {
    const int64_t j = oldToNew[i];
    for (int k = 0; k < 3; ++k)
    {
      // From the move in the optimiser's unit: an unmoved vertex keeps its exact input position.
      const double d = (result[3 * j + k] - points[3 * j + k]) * unit;
      outP[3 * i + k] = physical[3 * i + k] + d;
      outD[3 * i + k] = d;
    }
  }
  output->SetPoints(outPoints);
  output->GetPointData()->AddArray(displacement);
}

} // namespace

EnergyMeshOptimizer::EnergyMeshOptimizer()
{
  const tissuemesh::OptimizerSettings defaults;
  this->Iterations = defaults.Iterations;
  this->VolumeConstraint = defaults.VolumeConstraint;
  this->AdaptiveStep = defaults.AdaptiveStep;
  this->GradientWeight = defaults.GradientWeight;
  this->PlanarityWeight = defaults.PlanarityWeight;
  this->LineWeight = defaults.LineWeight;
  this->QualityWeight = defaults.QualityWeight;
  this->SizeWeight = defaults.SizeWeight;
  this->PreventFoldOvers = defaults.PreventFoldOvers;
  this->KeepImageBorder = defaults.KeepImageBorder;
  this->BackgroundLabel = tissuemesh::DefaultBackgroundLabel;
  this->SetNumberOfInputPorts(3);
  this->SetNumberOfOutputPorts(1);
}

int EnergyMeshOptimizer::FillInputPortInformation(int port, vtkInformation* info)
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
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

int EnergyMeshOptimizer::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // Nothing may escape into the pipeline (an exception kills ParaView).
  try
  {
    return this->Execute(inputVector, outputVector);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< "optimisation failed: " << e.what());
  }
  catch (...)
  {
    vtkErrorMacro(<< "optimisation failed with an unknown error");
  }
  return 0;
}

bool EnergyMeshOptimizer::CheckSettings()
{
  // The setters clamp, but a clamp lets NaN through and turns infinity into the largest double:
  // each real setting must be a number within its range, or the run stops here.
  struct Setting
  {
    const char* Name;
    double Value, Highest;
  };
  const Setting settings[] = { { "MaximumStep", this->MaximumStep, MaximumStepLimit },
    { "LengthUnit", this->LengthUnit, LengthUnitLimit },
    { "VolumeConstraint", this->VolumeConstraint, 1.0 },
    { "GradientWeight", this->GradientWeight, WeightLimit },
    { "PlanarityWeight", this->PlanarityWeight, WeightLimit },
    { "LineWeight", this->LineWeight, WeightLimit },
    { "QualityWeight", this->QualityWeight, WeightLimit },
    { "SizeWeight", this->SizeWeight, WeightLimit } };
  for (const Setting& setting : settings)
  {
    if (!(setting.Value >= 0.0 && setting.Value <= setting.Highest))
    {
      vtkErrorMacro(<< setting.Name << " is " << setting.Value
                    << ": it must be a number from 0 to " << setting.Highest);
      return false;
    }
  }
  return true;
}

//------------------------------------------------------------------------------
// The mesh: triangles with two integer labels each (label 0 read as the background), finite
// points (TissueMeshInput.h, the adapter shared with TissueQualityMetrics).
bool EnergyMeshOptimizer::ReadMesh(vtkPolyData* input, std::vector<std::array<int64_t, 3>>& triangles,
  std::vector<std::array<int64_t, 2>>& labels, std::vector<double>& physical)
{
  tissuemesh::TissueMeshArrays mesh;
  std::string error;
  if (!tissuemesh::ReadTissueMesh(input, mesh, error))
  {
    vtkErrorMacro(<< error);
    return false;
  }
  if (mesh.NonFinitePoint >= 0)
  {
    vtkErrorMacro(<< "point " << mesh.NonFinitePoint << " has a non-finite coordinate");
    return false;
  }
  if (mesh.OtherCells > 0)
  {
    vtkErrorMacro(<< "the mesh must hold triangles only; it has " << mesh.OtherCells
                  << " other cells (vertices, lines, strips or polygons)");
    return false;
  }
  if (!mesh.LabelProblem.empty())
  {
    vtkErrorMacro(<< mesh.LabelProblem);
    return false;
  }
  for (auto& l : mesh.Labels)
  {
    for (int64_t& label : l)
    {
      label = label == 0 ? this->BackgroundLabel : label;
    }
  }
  triangles = std::move(mesh.Triangles);
  labels = std::move(mesh.Labels);
  physical = std::move(mesh.Points);
  return true;
}

//------------------------------------------------------------------------------
// The Gradient input as a field to sample (`converted` holds it when it is not float), and its
// smallest spacing.
bool EnergyMeshOptimizer::ReadGradient(vtkImageData* gradientImage, double unit,
  tissuemesh::LabelGradientField& field, std::vector<float>& converted, double& voxel)
{
  double spacing[3], origin[3];
  int dims[3];
  gradientImage->GetSpacing(spacing);
  gradientImage->GetOrigin(origin);
  gradientImage->GetDimensions(dims);
  vtkDataArray* values = gradientImage->GetPointData()->GetArray("LabelGradient");
  if (values == nullptr || values->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro(<< "the Gradient input has no one-component point array 'LabelGradient' "
                     "(LabelGradientFilter port 0)");
    return false;
  }
  const vtkIdType nv = static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2];
  if (values->GetNumberOfTuples() != nv || nv <= 0)
  {
    vtkErrorMacro(<< "'LabelGradient' has " << values->GetNumberOfTuples()
                  << " values for an image of " << nv << " points");
    return false;
  }
  spacing[0] = std::fabs(spacing[0]);
  spacing[1] = std::fabs(spacing[1]);
  spacing[2] = std::fabs(spacing[2]);
  voxel = std::min({ spacing[0], spacing[1], spacing[2] });
  if (!(voxel > 0.0) || !std::isfinite(voxel))
  {
    vtkErrorMacro(<< "the Gradient image has a non-positive spacing");
    return false;
  }
  const float* data = nullptr;
  if (auto* f = vtkFloatArray::SafeDownCast(values))
  {
    data = f->GetPointer(0);
  }
  else
  {
    converted.resize(nv);
    for (vtkIdType i = 0; i < nv; ++i)
    {
      converted[i] = static_cast<float>(values->GetComponent(i, 0));
    }
    data = converted.data();
  }
  if (!field.Set(data, dims, origin, spacing, unit))
  {
    vtkErrorMacro(<< "the Gradient image cannot be sampled (empty or bad spacing)");
    return false;
  }
  return true;
}

//------------------------------------------------------------------------------
// The image corners (Corners input) matched to mesh corners; `points` in the optimiser's unit.
bool EnergyMeshOptimizer::MatchImageCorners(vtkPolyData* corners,
  const tissuemesh::TissueTopology& topology, const std::vector<double>& points, double unit,
  std::vector<tissuemesh::CornerMatch>& matches)
{
  vtkDataArray* cl = corners->GetPointData()->GetArray("CornerLabels");
  if (cl == nullptr || cl->GetNumberOfComponents() != 4 || !tissuemesh::IsIntegerScalarType(cl->GetDataType()))
  {
    vtkErrorMacro(<< "the Corners input has no integer point array 'CornerLabels' with 4 "
                     "components (LabelGradientFilter port 1)");
    return false;
  }
  // In their own type, as the mesh's labels; label 0 read as the background, as MatchCorners
  // reads it too.
  const vtkIdType nc = corners->GetNumberOfPoints();
  std::vector<std::array<int64_t, 4>> cornerLabels(static_cast<size_t>(nc));
  const int64_t background = this->BackgroundLabel;
  tissuemesh::WithLabelArray(tissuemesh::ContiguousArray(cl), [&](const auto* values) {
    for (size_t i = 0; i < cornerLabels.size(); ++i)
    {
      for (int k = 0; k < 4; ++k)
      {
        const auto l = values[4 * i + k];
        cornerLabels[i][k] = l == 0 ? background : static_cast<int64_t>(l);
      }
    }
  });
  std::vector<double> cornerPositions = tissuemesh::ReadPointCoordinates(corners->GetPoints());
  for (double& x : cornerPositions)
  {
    x /= unit;
  }
  matches = tissuemesh::MatchCorners(
    topology, points.data(), cornerLabels, cornerPositions, this->BackgroundLabel);
  return true;
}

//------------------------------------------------------------------------------
// False, with an error, when no vertex of the mesh lies in the Gradient image (`points` in the
// optimiser's unit, as the field is); a warning when some lie more than a voxel outside.
bool EnergyMeshOptimizer::CheckFieldCovers(const tissuemesh::LabelGradientField& field,
  const tissuemesh::TissueTopology& topology, const std::vector<double>& points)
{
  const vtkIdType nPoints = static_cast<vtkIdType>(points.size() / 3);
  vtkIdType used = 0, outside = 0;
  for (vtkIdType i = 0; i < nPoints; ++i)
  {
    if (topology.VertexTriangles.Size(static_cast<int32_t>(i)) == 0)
    {
      continue;
    }
    ++used;
    // The mesher puts the walls of cells cut by the image border up to about half a voxel
    // outside the last voxel centres: only vertices more than one voxel out are reported.
    if (!field.Contains(tissuemesh::Vec3::From(points.data() + 3 * i), 1.0))
    {
      ++outside;
    }
  }
  if (used > 0 && outside == used)
  {
    vtkErrorMacro(<< "the Gradient image does not cover the mesh at all (check its origin and "
                     "spacing against the mesh's coordinates)");
    return false;
  }
  if (outside > 0)
  {
    vtkWarningMacro(<< outside << " of " << used
                    << " mesh vertices lie more than one voxel outside the Gradient image; they "
                       "are sampled on the image border and feel no image force across it");
  }
  return true;
}

//------------------------------------------------------------------------------
tissuemesh::OptimizerSettings EnergyMeshOptimizer::Settings(double voxel, double unit) const
{
  tissuemesh::OptimizerSettings settings;
  settings.GradientWeight = this->GradientWeight;
  settings.PlanarityWeight = this->PlanarityWeight;
  settings.LineWeight = this->LineWeight;
  settings.QualityWeight = this->QualityWeight;
  settings.SizeWeight = this->SizeWeight;
  settings.MaximumStep = this->MaximumStep * voxel / unit; // MaximumStep is in voxels
  settings.Iterations = this->Iterations;
  settings.VolumeConstraint = this->VolumeConstraint;
  settings.AdaptiveStep = this->AdaptiveStep;
  settings.PreventFoldOvers = this->PreventFoldOvers;
  settings.KeepImageBorder = this->KeepImageBorder;
  return settings;
}

//------------------------------------------------------------------------------
// The cells' image volumes (Gradient field arrays) by compact cell index, in the optimiser's unit
// cubed; empty, with a warning, when the Gradient input has none.
std::vector<double> EnergyMeshOptimizer::ImageVolumes(vtkImageData* gradientImage,
  const tissuemesh::TissueTopology& topology, double unit)
{
  std::vector<double> targets;
  vtkDataArray* ids = gradientImage->GetFieldData()->GetArray("CellVolumeLabels");
  vtkDataArray* volumes = gradientImage->GetFieldData()->GetArray("CellVolumes");
  if (ids == nullptr || volumes == nullptr || ids->GetNumberOfTuples() != volumes->GetNumberOfTuples() ||
    ids->GetNumberOfComponents() != 1 || volumes->GetNumberOfComponents() != 1)
  {
    vtkWarningMacro(<< "the Gradient input has no field arrays 'CellVolumeLabels' and "
                       "'CellVolumes' of one value per cell (LabelGradientFilter writes them): "
                       "the cell volumes are left free");
  }
  else
  {
    targets.assign(topology.Labels.size(), 0.0);
    const double unit3 = unit * unit * unit;
    for (vtkIdType i = 0; i < ids->GetNumberOfTuples(); ++i)
    {
      const int32_t cell = topology.CellIndex(static_cast<int64_t>(ids->GetComponent(i, 0)));
      if (cell >= 0)
      {
        targets[cell] = volumes->GetComponent(i, 0) / unit3;
      }
    }
  }
  return targets;
}

//------------------------------------------------------------------------------
// What the run did, as field arrays of the output, and the warnings it calls for.
void EnergyMeshOptimizer::AddRunRecord(const tissuemesh::MeshOptimizer& optimizer,
  const std::vector<tissuemesh::EnergyValues>& history, const std::vector<int64_t>& rejected,
  double unit, double voxel, vtkPolyData* output)
{
  const int64_t volumeTargets = optimizer.NumberOfConstrainedCells();
  vtkFieldData* fd = output->GetFieldData();
  AddEnergyHistory(history, fd);
  fd->AddArray(Counts("RejectedMoves", rejected));
  const tissuemesh::TriangleDefects defects = optimizer.CountDefects();
  fd->AddArray(Counts("InvertedTriangles", { defects.Inverted }));
  fd->AddArray(Counts("DegenerateTriangles", { defects.Degenerate }));
  fd->AddArray(Counts("MatchedCorners", { optimizer.NumberOfMatchedCorners() }));
  fd->AddArray(Series("OptimizerLengthUnit", { unit }));
  fd->AddArray(Series("OptimizerVoxelSize", { voxel }));
  std::vector<double> volumeError;
  for (const auto& e : history)
  {
    volumeError.push_back(e.VolumeError);
  }
  fd->AddArray(Series("VolumeError", volumeError));
  fd->AddArray(Counts("VolumeTargets", { volumeTargets }));
  // A mesh of the same segmentation starts within a few per cent of its image volumes; far more
  // means the Gradient input comes from another image.
  if (volumeTargets > 0 && !history.empty() && history.front().VolumeError > 0.25)
  {
    vtkWarningMacro(<< "the mesh's cells differ from the Gradient input's CellVolumes by "
                    << static_cast<int>(std::lround(100.0 * history.front().VolumeError))
                    << " % on average before optimisation: was the Gradient computed from the "
                       "label image the mesh was made from? The volumes were pulled to it all "
                       "the same (VolumeConstraint 0 leaves them free)");
  }
  if (optimizer.NumberOfFailedVolumeCorrections() > 0)
  {
    vtkWarningMacro(<< "the volume correction could not be computed in "
                    << optimizer.NumberOfFailedVolumeCorrections() << " of " << rejected.size()
                    << " iterations (singular system); those steps left the volumes free");
  }
  if (defects.Inverted > 0 || defects.Degenerate > 0)
  {
    vtkWarningMacro(<< "the optimised mesh has " << defects.Inverted << " inverted and "
                    << defects.Degenerate << " degenerate triangles");
  }
}

namespace
{
// The energies' length unit: LengthUnit, or the mean edge length when it is 0 (1 for a mesh
// without an edge of non-zero length: nothing to measure).
double EnergyUnit(double lengthUnit, const tissuemesh::TissueTopology& topology,
  const std::vector<double>& points)
{
  double unit = lengthUnit;
  if (!(unit > 0.0))
  {
    unit = tissuemesh::MeanEdgeLength(topology, points.data(), points.size());
  }
  return unit > 0.0 && std::isfinite(unit) ? unit : 1.0;
}
} // namespace

int EnergyMeshOptimizer::Execute(
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkImageData* gradientImage = vtkImageData::GetData(inputVector[1], 0);
  vtkPolyData* corners = vtkPolyData::GetData(inputVector[2], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (input == nullptr || output == nullptr)
  {
    vtkErrorMacro(<< "no input mesh");
    return 0;
  }
  if (!this->CheckSettings())
  {
    return 0;
  }
  if (tissuemesh::IsSecondaryPiece(outputVector))
  {
    output->Initialize();
    return 1; // piece 0 optimises the whole mesh (PieceRequest.h)
  }

  // --- The mesh: triangles with two integer labels each, finite points.
  const vtkIdType nPoints = input->GetNumberOfPoints();
  std::vector<std::array<int64_t, 3>> triangles;
  std::vector<std::array<int64_t, 2>> labels;
  std::vector<double> physical;
  if (!this->ReadMesh(input, triangles, labels, physical))
  {
    return 0;
  }
  // Renumber for cache locality; the output keeps the input's numbering.
  std::vector<int64_t> newToOld, oldToNew;
  tissuemesh::RenumberForLocality(physical, nPoints, triangles, labels, newToOld, oldToNew);
  tissuemesh::TissueTopology topology;
  std::string error;
  const tissuemesh::ParallelTasks tasks = tissuemesh::ThreadedTasks();
  if (!topology.Build(nPoints, triangles.data(), labels.data(), triangles.size(),
        this->BackgroundLabel, error, tasks))
  {
    vtkErrorMacro(<< "invalid tissue mesh: " << error);
    return 0;
  }

  // --- The energies' length unit (see LengthUnit), the voxel and the gradient field.
  std::vector<double> points = tissuemesh::PointsInOrder(physical, newToOld);
  const double unit = EnergyUnit(this->LengthUnit, topology, points);
  double voxel = 1.0;
  tissuemesh::LabelGradientField field;
  std::vector<float> converted;
  if (gradientImage != nullptr && !this->ReadGradient(gradientImage, unit, field, converted, voxel))
  {
    return 0;
  }

  for (double& x : points)
  {
    x /= unit;
  }
  if (field.IsSet() && !this->CheckFieldCovers(field, topology, points))
  {
    return 0;
  }

  // --- Image corners.
  std::vector<tissuemesh::CornerMatch> matches;
  if (corners != nullptr && corners->GetNumberOfPoints() > 0 &&
    !this->MatchImageCorners(corners, topology, points, unit, matches))
  {
    return 0;
  }

  // --- Protected junction corners stay where the mesher put them (matched corners travel);
  // the vertices of the lines between them slide along their line.
  std::vector<int32_t> lineVertices, heldCorners;
  vtkDataArray* junction = input->GetPointData()->GetArray("JunctionLine");
  if (this->HoldJunctions && junction != nullptr && junction->GetNumberOfComponents() == 1 &&
    junction->GetNumberOfTuples() == nPoints)
  {
    JunctionPoints(junction, oldToNew, topology, matches, lineVertices, heldCorners);
  }
  auto hold = [&](int32_t v) {
    tissuemesh::CornerMatch m;
    m.Vertex = v;
    std::copy(points.data() + 3 * v, points.data() + 3 * v + 3, m.Target);
    matches.push_back(m);
  };
  for (int32_t v : heldCorners)
  {
    hold(v);
  }

  // --- Optimise.
  const tissuemesh::OptimizerSettings settings = this->Settings(voxel, unit);

  // Image volumes by compact cell index, in the optimiser's unit cubed.
  std::vector<double> targets;
  if (gradientImage != nullptr && settings.VolumeConstraint > 0.0)
  {
    targets = this->ImageVolumes(gradientImage, topology, unit);
  }
  tissuemesh::MeshOptimizer optimizer;
  optimizer.SetParallelFor(tissuemesh::ThreadedFor());
  optimizer.SetParallelTasks(tasks);
  if (!optimizer.Setup(topology, points.data(), points.size(), field.IsSet() ? &field : nullptr,
        settings, targets, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  // A line vertex that is not between exactly two junction neighbours (on the image box, or
  // where lines meet without a corner) cannot slide: it is held.
  std::vector<int32_t> sliding;
  for (int32_t v : lineVertices)
  {
    if (optimizer.GetJunctionNeighbors().Size(v) == 2)
    {
      sliding.push_back(v);
    }
    else
    {
      hold(v);
    }
  }
  optimizer.SetCornerTargets(matches);
  optimizer.SetSlidingVertices(sliding);
  this->SetProgressText("Optimising the tissue mesh");
  this->UpdateProgress(0.0);
  std::vector<tissuemesh::EnergyValues> history;
  std::vector<int64_t> rejected;
  const bool finished = optimizer.Run(history, rejected, tissuemesh::AlgorithmCallbacks(this));
  if (!finished)
  {
    vtkWarningMacro(<< "optimisation aborted after " << rejected.size() << " iterations");
  }

  // --- Output: the input's arrays, new points, displacement and the energy history.
  output->ShallowCopy(input);
  SetMovedPoints(physical, points, optimizer.GetPoints(), oldToNew, unit, output);

  this->AddRunRecord(optimizer, history, rejected, unit, voxel, output);
  this->UpdateProgress(1.0);
  return 1;
}

void EnergyMeshOptimizer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Iterations: " << this->Iterations << "\n";
  os << indent << "MaximumStep: " << this->MaximumStep << "\n";
  os << indent << "AdaptiveStep: " << (this->AdaptiveStep ? "on" : "off") << "\n";
  os << indent << "LengthUnit: " << this->LengthUnit << "\n";
  os << indent << "GradientWeight: " << this->GradientWeight << "\n";
  os << indent << "VolumeConstraint: " << this->VolumeConstraint << "\n";
  os << indent << "PlanarityWeight: " << this->PlanarityWeight << "\n";
  os << indent << "LineWeight: " << this->LineWeight << "\n";
  os << indent << "QualityWeight: " << this->QualityWeight << "\n";
  os << indent << "SizeWeight: " << this->SizeWeight << "\n";
  os << indent << "BackgroundLabel: " << this->BackgroundLabel << "\n";
  os << indent << "PreventFoldOvers: " << (this->PreventFoldOvers ? "on" : "off") << "\n";
  os << indent << "KeepImageBorder: " << (this->KeepImageBorder ? "on" : "off") << "\n";
  os << indent << "HoldJunctions: " << (this->HoldJunctions ? "on" : "off") << "\n";
}
