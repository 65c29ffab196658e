// SPDX-License-Identifier: BSD-3-Clause
#include "SyntheticTissueSource.h"

#include "SyntheticTissue.h"
#include "ThreadedFor.h"

#include "vtkCellArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTable.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <exception>
#include <string>

vtkStandardNewMacro(SyntheticTissueSource);

namespace
{
tissuemesh::SyntheticTissueParameters ParametersOf(int cells, double size, int layers,
  const double spacing[3], int seed)
{
  tissuemesh::SyntheticTissueParameters p;
  p.NumberOfCells = cells;
  p.CellSize = size;
  p.NumberOfLayers = layers;
  p.Spacing = { { spacing[0], spacing[1], spacing[2] } };
  // The seed is an int in ParaView; its 32 bits feed the 64-bit engine.
  p.RandomSeed = uint64_t(uint32_t(seed));
  return p;
}

vtkSmartPointer<vtkDoubleArray> Scalar(const char* name, double value)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->InsertNextValue(value);
  return a.GetPointer();
}
} // namespace

SyntheticTissueSource::SyntheticTissueSource()
{
  const tissuemesh::SyntheticTissueParameters defaults;
  this->NumberOfCells = defaults.NumberOfCells;
  this->CellSize = defaults.CellSize;
  this->NumberOfLayers = defaults.NumberOfLayers;
  for (int a = 0; a < 3; ++a)
  {
    this->Spacing[a] = defaults.Spacing[a];
  }
  this->RandomSeed = static_cast<int>(defaults.RandomSeed);
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(3);
}

int SyntheticTissueSource::GetNumberOfCellsLimit() const
{
  return tissuemesh::SyntheticTissue::MaximumCells;
}

double SyntheticTissueSource::GetCellSizeLimit() const
{
  return tissuemesh::SyntheticTissue::MaximumCellSize;
}

int SyntheticTissueSource::GetNumberOfLayersLimit() const
{
  return tissuemesh::SyntheticTissue::MaximumLayers;
}

void SyntheticTissueSource::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfCells: " << this->NumberOfCells << "\n";
  os << indent << "CellSize: " << this->CellSize << "\n";
  os << indent << "NumberOfLayers: " << this->NumberOfLayers << "\n";
  os << indent << "Spacing: " << this->Spacing[0] << " " << this->Spacing[1] << " "
     << this->Spacing[2] << "\n";
  os << indent << "RandomSeed: " << this->RandomSeed << "\n";
}

vtkImageData* SyntheticTissueSource::GetImageOutput()
{
  return vtkImageData::SafeDownCast(this->GetOutputDataObject(0));
}

vtkPolyData* SyntheticTissueSource::GetCornersOutput()
{
  return vtkPolyData::SafeDownCast(this->GetOutputDataObject(1));
}

vtkTable* SyntheticTissueSource::GetCellsOutput()
{
  return vtkTable::SafeDownCast(this->GetOutputDataObject(2));
}

int SyntheticTissueSource::FillOutputPortInformation(int port, vtkInformation* info)
{
  const char* types[3] = { "vtkImageData", "vtkPolyData", "vtkTable" };
  if (port < 0 || port > 2)
  {
    return 0;
  }
  info->Set(vtkDataObject::DATA_TYPE_NAME(), types[port]);
  return 1;
}

vtkTypeBool SyntheticTissueSource::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputs, vtkInformationVector* outputs)
{
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_INFORMATION()))
  {
    return this->RequestInformation(request, inputs, outputs);
  }
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA()))
  {
    return this->RequestData(request, inputs, outputs);
  }
  return this->Superclass::ProcessRequest(request, inputs, outputs);
}

int SyntheticTissueSource::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputs)
{
  tissuemesh::SyntheticTissue tissue;
  std::string error;
  if (!tissue.Plan(ParametersOf(this->NumberOfCells, this->CellSize, this->NumberOfLayers,
                     this->Spacing, this->RandomSeed),
        error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  vtkInformation* info = outputs->GetInformationObject(0);
  const int extent[6] = { 0, tissue.Dimensions[0] - 1, 0, tissue.Dimensions[1] - 1, 0,
    tissue.Dimensions[2] - 1 };
  const double origin[3] = { 0.0, 0.0, 0.0 };
  info->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  info->Set(vtkDataObject::SPACING(), tissue.Spacing.data(), 3);
  info->Set(vtkDataObject::ORIGIN(), origin, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(info, VTK_UNSIGNED_SHORT, 1);
  // The whole tissue is made at once.
  info->Set(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT(), 0);
  return 1;
}

namespace
{
// Port 1: the ground-truth corners as vertices, with their four labels and statistics.
void FillCorners(const tissuemesh::SyntheticTissue& tissue, vtkPolyData* corners)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkTypeInt64Array> cornerLabels;
  cornerLabels->SetName("CornerLabels");
  cornerLabels->SetNumberOfComponents(4);
  vtkNew<vtkIntArray> onSurface;
  onSurface->SetName("OnSurface");
  const vtkIdType nc = vtkIdType(tissue.Corners.size());
  points->SetNumberOfPoints(nc);
  cornerLabels->SetNumberOfTuples(nc);
  onSurface->SetNumberOfValues(nc);
  for (vtkIdType i = 0; i < nc; ++i)
  {
    const tissuemesh::SyntheticTissueCorner& c = tissue.Corners[i];
    points->SetPoint(i, c.Position.data());
    for (int k = 0; k < 4; ++k)
    {
      cornerLabels->SetTypedComponent(i, k, c.Labels[k]);
    }
    onSurface->SetValue(i, c.OnSurface ? 1 : 0);
    verts->InsertNextCell(1, &i);
  }
  corners->SetPoints(points);
  corners->SetVerts(verts);
  corners->GetPointData()->AddArray(cornerLabels);
  corners->GetPointData()->AddArray(onSurface);
  corners->GetFieldData()->AddArray(Scalar("DroppedCorners", tissue.DroppedCorners));
  corners->GetFieldData()->AddArray(Scalar("AmbiguousCorners", tissue.AmbiguousCorners));
  corners->GetFieldData()->AddArray(Scalar("MinimumCornerDistance", tissue.MinimumCornerDistance));
  corners->GetFieldData()->AddArray(Scalar("RemainingDegeneracies", tissue.RemainingDegeneracies));
  corners->GetFieldData()->AddArray(Scalar("RepairRounds", tissue.RepairRounds));
  corners->GetFieldData()->AddArray(Scalar("MinimumSeedDistance", tissue.MinimumSeedDistance));
}

// Port 2: one row per cell.
void FillCellTable(const tissuemesh::SyntheticTissue& tissue, vtkTable* table)
{
  const vtkIdType n = vtkIdType(tissue.Cells.size());
  vtkNew<vtkTypeInt64Array> label, voxelCount;
  label->SetName("Label");
  voxelCount->SetName("VoxelCount");
  vtkNew<vtkDoubleArray> voxelVolume, exactVolume, seed;
  voxelVolume->SetName("VoxelVolume");
  exactVolume->SetName("ExactVolume");
  seed->SetName("Seed");
  seed->SetNumberOfComponents(3);
  vtkNew<vtkIntArray> layer, surface;
  layer->SetName("Layer");
  surface->SetName("OnSurface");
  for (vtkIdType i = 0; i < n; ++i)
  {
    const tissuemesh::SyntheticTissueCell& c = tissue.Cells[i];
    label->InsertNextValue(c.Label);
    voxelCount->InsertNextValue(c.VoxelCount);
    voxelVolume->InsertNextValue(c.VoxelVolume);
    exactVolume->InsertNextValue(c.ExactVolume);
    seed->InsertNextTuple(c.Seed.data());
    layer->InsertNextValue(c.Layer);
    surface->InsertNextValue(c.OnSurface ? 1 : 0);
  }
  table->AddColumn(label);
  table->AddColumn(voxelCount);
  table->AddColumn(voxelVolume);
  table->AddColumn(exactVolume);
  table->AddColumn(seed);
  table->AddColumn(layer);
  table->AddColumn(surface);
}
} // namespace

int SyntheticTissueSource::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputs)
{
  vtkImageData* image = vtkImageData::GetData(outputs, 0);
  vtkPolyData* corners = vtkPolyData::GetData(outputs, 1);
  vtkTable* table = vtkTable::GetData(outputs, 2);
  if (!image || !corners || !table)
  {
    vtkErrorMacro(<< "missing output data objects");
    return 0;
  }
  try
  {
    tissuemesh::SyntheticTissue tissue;
    std::string error;
    this->SetProgressText("Placing cell seeds");
    this->UpdateProgress(0.0);
    if (!tissue.Plan(ParametersOf(this->NumberOfCells, this->CellSize, this->NumberOfLayers,
                       this->Spacing, this->RandomSeed),
          error))
    {
      vtkErrorMacro(<< error);
      return 0;
    }
    // The seed placement is the first 20 % of the progress.
    if (!tissue.PlaceSeeds(error, tissuemesh::AlgorithmCallbacks(this, 0.0, 0.2)))
    {
      if (!this->GetAbortExecute())
      {
        vtkErrorMacro(<< error);
      }
      return 0;
    }
    this->UpdateProgress(0.2);

    // Voxels, in batches of slices between which progress and abort are checked.
    this->SetProgressText("Labelling voxels");
    image->SetExtent(0, tissue.Dimensions[0] - 1, 0, tissue.Dimensions[1] - 1, 0,
      tissue.Dimensions[2] - 1);
    image->SetSpacing(tissue.Spacing.data());
    image->SetOrigin(0.0, 0.0, 0.0);
    vtkNew<vtkUnsignedShortArray> scalars;
    scalars->SetName("ImageScalars");
    scalars->SetNumberOfValues(tissue.NumberOfVoxels());
    uint16_t* labels = scalars->GetPointer(0);
    const int nz = tissue.Dimensions[2];
    const int batches = std::min(nz, 20);
    for (int b = 0; b < batches; ++b)
    {
      const int z0 = int(int64_t(nz) * b / batches), z1 = int(int64_t(nz) * (b + 1) / batches);
      vtkSMPTools::For(z0, z1, 1, [&](vtkIdType zb, vtkIdType ze) {
        tissue.LabelSlices(labels, int(zb), int(ze));
      });
      this->UpdateProgress(0.2 + 0.7 * double(b + 1) / batches);
      if (this->CheckAbort())
      {
        return 0;
      }
    }
    image->GetPointData()->SetScalars(scalars);
    this->SetProgressText("Measuring cells");
    tissue.Measure(labels);

    vtkNew<vtkDoubleArray> center;
    center->SetName("DomeCenter");
    center->SetNumberOfComponents(3);
    center->InsertNextTuple(tissue.Center.data());
    image->GetFieldData()->AddArray(center);
    image->GetFieldData()->AddArray(Scalar("DomeRadius", tissue.Radius));
    image->GetFieldData()->AddArray(Scalar("LayerThickness", tissue.LayerThickness));

    FillCorners(tissue, corners);
    FillCellTable(tissue, table);

    int empty = 0;
    for (const tissuemesh::SyntheticTissueCell& c : tissue.Cells)
    {
      empty += c.VoxelCount == 0 ? 1 : 0;
    }
    if (empty > 0)
    {
      vtkWarningMacro(<< empty << " cells have no voxel at this spacing (too coarse for CellSize "
                      << this->CellSize << "); their corners are left out");
    }
    if (tissue.AmbiguousCorners > 0)
    {
      vtkWarningMacro(<< tissue.AmbiguousCorners << " of "
                      << tissue.AmbiguousCorners + tissue.Corners.size() + tissue.DroppedCorners
                      << " exact corners are left out of the ground truth: closer than "
                      << tissue.MinimumCornerSeparation
                      << " voxel to another corner, to the surface or to the rim of the base");
    }
    this->UpdateProgress(1.0);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< "synthetic tissue failed: " << e.what());
    return 0;
  }
  catch (...)
  {
    vtkErrorMacro(<< "synthetic tissue failed with an unknown exception");
    return 0;
  }
  return 1;
}
