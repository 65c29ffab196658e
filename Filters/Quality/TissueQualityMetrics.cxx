// SPDX-License-Identifier: BSD-3-Clause
#include "TissueQualityMetrics.h"
#include "PieceRequest.h"
#include "LabelVoxelCounts.h"
#include "ScalarTypes.h"

#include "QualityCriteria.h"
#include "TissueMeshSMP.h"
#include "TissueTopology.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTypeInt64Array.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(TissueQualityMetrics);

namespace
{
using tissuemesh::TissueTopology;
namespace q = tissuemesh::quality;

const double NaN = std::numeric_limits<double>::quiet_NaN();

// Surface corners closer than this (voxels of each axis) to the outermost voxel faces of the
// image are where the image border cuts the tissue.
constexpr double BorderMarginVoxels = 2.0;

double Now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

enum Row
{
  RowRegion = 0,
  RowPoint,
  RowConvexity,
  RowAngle,
  RowTriangle,
  RowHomogeneity,
  RowLightness,
  RowDice,
  RowPointSameLabels,
  RowTriangleEccentricity,
  RowHomogeneityRatio,
  RowCoverage,
  NumberOfRows
};

const char* const RowNames[NumberOfRows] = { "Region consistency", "Interest point preservation",
  "Cell convexity", "Surface arrangement", "Triangle quality", "Size homogeneity",
  "Mesh lightness", "Region consistency (Dice)", "Interest point preservation (same labels)",
  "Triangle quality (1 - 2 x eccentricity)", "Size homogeneity (1 - std/mean/sqrt2)",
  "Cell coverage" };

struct Criterion
{
  double Value = NaN;
  int64_t Count = 0;
  bool Computed = false;
  std::string Note;

  void Set(const q::Score& s, const std::string& whyNot)
  {
    this->Value = s.Value;
    this->Count = s.Count;
    this->Computed = s.Count > 0;
    if (!this->Computed && this->Note.empty())
    {
      this->Note = whyNot;
    }
  }
  void NotComputed(const std::string& why)
  {
    this->Value = NaN;
    this->Count = 0;
    this->Computed = false;
    this->Note = why;
  }
  void AddNote(const std::string& note)
  {
    this->Note += (this->Note.empty() ? "" : "; ") + note;
  }
};

// Labels as a short list for messages: "3, 17, 42 and 5 more".
std::string LabelList(const std::vector<int64_t>& labels)
{
  std::ostringstream os;
  const size_t shown = std::min<size_t>(labels.size(), 8);
  for (size_t i = 0; i < shown; ++i)
  {
    os << (i ? ", " : "") << labels[i];
  }
  if (labels.size() > shown)
  {
    os << " and " << labels.size() - shown << " more";
  }
  return os.str();
}

// Integer label image access, by scalar type.
template <typename T>
int64_t CountMatches(const T* data, int64_t first, int64_t length, int64_t label)
{
  int64_t n = 0;
  for (int64_t i = first; i < first + length; ++i)
  {
    n += static_cast<int64_t>(data[i]) == label ? 1 : 0;
  }
  return n;
}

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
  return row >= 0 && row < NumberOfRows ? RowNames[row] : nullptr;
}

int TissueQualityMetrics::NumberOfCriteria()
{
  return NumberOfRows;
}

double TissueQualityMetrics::GetCriterionSeconds(int row) const
{
  return row >= 0 && row < NumberOfRows ? this->Seconds[row] : 0.0;
}

TissueQualityMetrics::TissueQualityMetrics()
{
  this->SetNumberOfInputPorts(3);
  this->SetNumberOfOutputPorts(2);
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

int TissueQualityMetrics::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // The whole label image is needed (cell volumes), on piece 0 only (PieceRequest.h).
  tissuemesh::RequestWholeImageOnFirstPiece(
    inputVector[1]->GetInformationObject(0), tissuemesh::IsSecondaryPiece(outputVector));
  return 1;
}

int TissueQualityMetrics::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* mesh = vtkPolyData::GetData(inputVector[0], 0);
  vtkImageData* image = vtkImageData::GetData(inputVector[1], 0);
  vtkPointSet* cornerSet = vtkPointSet::GetData(inputVector[2], 0);
  vtkTable* criteriaTable = vtkTable::GetData(outputVector, 0);
  vtkTable* cellTable = vtkTable::GetData(outputVector, 1);
  if (!mesh || !criteriaTable || !cellTable)
  {
    vtkErrorMacro(<< "Input must be a vtkPolyData tissue mesh.");
    return 0;
  }
  if (tissuemesh::IsSecondaryPiece(outputVector))
  {
    criteriaTable->Initialize();
    cellTable->Initialize();
    return 1; // piece 0 scores the whole mesh (PieceRequest.h)
  }

  static_assert(NumberOfRows <= 16, "Seconds holds 16 rows");
  std::fill(std::begin(this->Seconds), std::end(this->Seconds), 0.0);
  this->PreparationSeconds = 0.0;
  double clock = Now();
  // Charges the time since the last call to a row (or to the preparation, row < 0).
  auto charge = [&](int row) {
    const double now = Now();
    (row < 0 ? this->PreparationSeconds : this->Seconds[row]) += now - clock;
    clock = now;
  };
  try
  {
    std::vector<Criterion> rows(NumberOfRows);
    const std::string noImage = "no label image connected (Image input)";
    const std::string noCorners = "no image corners connected (Corners input)";

    this->SetProgressText("Reading the mesh");
    this->UpdateProgress(0.0);

    // ---- Points and triangles ---------------------------------------------------------------
    const vtkIdType np = mesh->GetNumberOfPoints();
    std::vector<double> points(3 * static_cast<size_t>(np));
    for (vtkIdType i = 0; i < np; ++i)
    {
      mesh->GetPoint(i, &points[3 * i]);
    }
    std::vector<std::array<int64_t, 3>> triangles;
    std::vector<vtkIdType> triangleCellIds; // cell id in the mesh of each triangle
    vtkIdType skipped = 0;
    {
      vtkCellArray* polys = mesh->GetPolys();
      const vtkIdType cellOffset = mesh->GetNumberOfVerts() + mesh->GetNumberOfLines();
      triangles.reserve(polys->GetNumberOfCells());
      triangleCellIds.reserve(polys->GetNumberOfCells());
      vtkIdType npts;
      const vtkIdType* pts;
      vtkIdType id = 0;
      for (polys->InitTraversal(); polys->GetNextCell(npts, pts); ++id)
      {
        if (npts != 3)
        {
          ++skipped;
          continue;
        }
        triangles.push_back({ { pts[0], pts[1], pts[2] } });
        triangleCellIds.push_back(cellOffset + id);
      }
      skipped += mesh->GetNumberOfVerts() + mesh->GetNumberOfLines() + mesh->GetNumberOfStrips();
    }
    if (skipped > 0)
    {
      vtkWarningMacro(<< skipped << " cells of the mesh are not triangles and were ignored "
                      << "(a tissue mesh holds triangles only).");
    }

    // ---- Labels and topology ----------------------------------------------------------------
    std::vector<std::array<int64_t, 2>> labels(triangles.size());
    bool haveLabels = false;
    std::string labelProblem;
    {
      vtkDataArray* cl = mesh->GetCellData()->GetArray("CellLabels");
      std::vector<int64_t> flat;
      if (!cl)
      {
        labelProblem = "the mesh has no CellLabels cell array";
      }
      else if (cl->GetNumberOfComponents() != 2)
      {
        labelProblem = "CellLabels has " + std::to_string(cl->GetNumberOfComponents()) +
          " components instead of 2";
      }
      else if (cl->GetNumberOfTuples() != mesh->GetNumberOfCells())
      {
        labelProblem = "CellLabels has " + std::to_string(cl->GetNumberOfTuples()) +
          " values for " + std::to_string(mesh->GetNumberOfCells()) + " cells";
      }
      else
      {
        haveLabels = true;
        std::vector<int64_t> two;
        ReadInt64Tuples(cl, 0, mesh->GetNumberOfCells(), 2, flat);
        for (size_t t = 0; t < triangles.size(); ++t)
        {
          labels[t] = { { flat[2 * triangleCellIds[t]], flat[2 * triangleCellIds[t] + 1] } };
        }
      }
    }
    TissueTopology topology;
    std::string error;
    if (haveLabels && !topology.Build(np, triangles, labels, this->BackgroundLabel, error))
    {
      haveLabels = false;
      labelProblem = "the mesh is not a valid tissue mesh: " + error;
    }
    if (!haveLabels)
    {
      // Only the triangle criteria can be measured: build the topology with placeholder labels.
      for (auto& l : labels)
      {
        l = { { 0, 1 } };
      }
      if (!topology.Build(np, triangles, labels, -1, error))
      {
        vtkErrorMacro(<< "Cannot read the mesh: " << error);
        return 0;
      }
      vtkErrorMacro(<< "Only the triangle criteria are computed: " << labelProblem
                    << " (expected int64 x2, the labels on either side of each triangle).");
    }
    if (this->CheckAbort())
    {
      return 1;
    }
    this->SetProgressText("Triangle criteria");
    this->UpdateProgress(0.1);
    charge(-1);

    // ---- Triangle criteria (need no labels) -------------------------------------------------
    {
      const std::string why = "the mesh has no triangles";
      rows[RowTriangle].Set(q::TriangleQuality(topology, points.data()), why);
      charge(RowTriangle);
      rows[RowTriangleEccentricity].Set(
        q::TriangleEccentricityQuality(topology, points.data()), why);
      charge(RowTriangleEccentricity);
      const std::vector<double> areas = q::TriangleAreas(topology, points.data());
      rows[RowHomogeneity].Set(q::SizeHomogeneity(areas), why);
      charge(RowHomogeneity);
      rows[RowHomogeneityRatio].Set(q::SizeHomogeneityRatio(areas), why);
      charge(RowHomogeneityRatio);
    }

    // ---- Per-cell measures ------------------------------------------------------------------
    const int32_t nc = haveLabels ? static_cast<int32_t>(topology.Labels.size()) : 0;
    std::vector<int32_t> cells; // compact indices of the real cells (exterior and 0 excluded)
    for (int32_t c = 0; c < nc; ++c)
    {
      if (c != topology.Exterior && topology.Labels[c] != 0)
      {
        cells.push_back(c);
      }
    }
    const size_t ncell = cells.size();
    std::vector<double> meshVolume(ncell, NaN), imageVolume(ncell, NaN), hullVolume(ncell, NaN),
      convexity(ncell, NaN), surfaceArea(ncell, 0.0), exteriorArea(ncell, 0.0), dice(ncell, NaN);
    std::vector<int64_t> triangleCount(ncell, 0), neighborCount(ncell, 0);
    std::vector<char> closed(ncell, 0), onSurface(ncell, 0), inImage(ncell, 0);
    if (haveLabels)
    {
      this->SetProgressText("Cell volumes and convex hulls");
      const std::vector<double> volumes = tissuemesh::CellVolumes(topology, points.data());
      const std::vector<double> areas = tissuemesh::CellSurfaceAreas(topology, points.data());
      std::vector<double> triangleAreas = q::TriangleAreas(topology, points.data());
      std::vector<std::string> hullErrors(ncell);
      tissuemesh::UseThreadedSMPBackend();
      vtkSMPTools::For(0, static_cast<vtkIdType>(ncell), [&](vtkIdType begin, vtkIdType end) {
        std::vector<int32_t> around;
        for (vtkIdType i = begin; i < end; ++i)
        {
          const int32_t c = cells[i];
          closed[i] = q::IsCellSurfaceClosed(topology, c) ? 1 : 0;
          meshVolume[i] = closed[i] ? volumes[c] : NaN;
          surfaceArea[i] = areas[c];
          triangleCount[i] = topology.CellTriangles.Size(c);
          around.clear();
          for (const int32_t* it = topology.CellTriangles.Begin(c);
               it != topology.CellTriangles.End(c); ++it)
          {
            const int32_t t = std::abs(*it) - 1;
            const auto& tc = topology.TriangleCells[t];
            const int32_t other = tc[0] == c ? tc[1] : tc[0];
            if (other == topology.Exterior || topology.Labels[other] == 0)
            {
              onSurface[i] = 1;
              exteriorArea[i] += triangleAreas[t];
            }
            else
            {
              around.push_back(other);
            }
          }
          std::sort(around.begin(), around.end());
          neighborCount[i] = std::unique(around.begin(), around.end()) - around.begin();
          hullVolume[i] = q::ConvexHullVolume(
            q::CellVertexCoordinates(topology, points.data(), c), &hullErrors[i]);
          if (closed[i] && hullVolume[i] > 0.0)
          {
            convexity[i] = meshVolume[i] / hullVolume[i];
          }
        }
      });
      int64_t failedHulls = 0;
      for (const auto& e : hullErrors)
      {
        failedHulls += e.empty() ? 0 : 1;
      }
      if (failedHulls > 0)
      {
        vtkWarningMacro(<< "The convex hull failed for " << failedHulls << " cells; they are left "
                        << "out of the convexity criterion.");
      }

      std::vector<int64_t> open;
      for (size_t i = 0; i < ncell; ++i)
      {
        if (!closed[i])
        {
          open.push_back(topology.Labels[cells[i]]);
        }
      }
      if (!open.empty())
      {
        vtkWarningMacro(<< open.size() << " of " << ncell << " cells are not closed, consistently "
                        << "oriented surfaces (some edge is not used as often in both directions) (labels " << LabelList(open) << "); they are left out "
                        << "of the volume criteria (Closed = 0 in the cell table).");
        const std::string note = std::to_string(open.size()) + " open cells left out";
        rows[RowRegion].AddNote(note);
        rows[RowConvexity].AddNote(note);
        rows[RowDice].AddNote(note);
      }

      rows[RowConvexity].Set(q::CellConvexity(meshVolume, hullVolume, closed),
        ncell == 0 ? "the mesh has no cells" : "no closed cell with a solid hull");
      charge(RowConvexity);
      rows[RowLightness].Set(q::MeshLightness(triangleCount), "the mesh has no cells");
      charge(RowLightness);
      {
        // Where the image border cuts the tissue, the "exterior" is the end of the image, not
        // the tissue surface: surface corners there are left out (when the image is known).
        std::vector<q::SurfaceCorner> corners = q::SurfaceCornerAngles(topology, points.data());
        size_t cut = 0;
        if (image && image->GetNumberOfPoints() > 0)
        {
          double b[6], sp[3];
          image->GetBounds(b);
          image->GetSpacing(sp);
          auto atBorder = [&](const q::SurfaceCorner& c) {
            const double* p = &points[3 * static_cast<size_t>(c.Vertex)];
            for (int i = 0; i < 3; ++i)
            {
              const double margin = (0.5 + BorderMarginVoxels) * std::abs(sp[i]);
              if (p[i] < b[2 * i] + margin || p[i] > b[2 * i + 1] - margin)
              {
                return true;
              }
            }
            return false;
          };
          const size_t before = corners.size();
          corners.erase(std::remove_if(corners.begin(), corners.end(), atBorder), corners.end());
          cut = before - corners.size();
        }
        rows[RowAngle].Set(q::SurfaceArrangement(corners),
          "the mesh has no surface corner (3 cells and the exterior) away from the image border");
        if (cut > 0)
        {
          rows[RowAngle].AddNote(std::to_string(cut) + " corners at the image border left out");
        }
      }
      charge(RowAngle);
    }
    else
    {
      for (int r : { RowRegion, RowPoint, RowConvexity, RowAngle, RowLightness, RowDice,
             RowPointSameLabels, RowCoverage })
      {
        rows[r].NotComputed(labelProblem);
      }
    }
    if (this->CheckAbort())
    {
      return 1;
    }
    this->UpdateProgress(0.5);

    // ---- Mesh bounds (for the overlap checks) -----------------------------------------------
    double meshBounds[6] = { 1, -1, 1, -1, 1, -1 };
    mesh->GetBounds(meshBounds);
    auto overlaps = [&](const double b[6]) {
      for (int i = 0; i < 3; ++i)
      {
        if (b[2 * i] > meshBounds[2 * i + 1] || b[2 * i + 1] < meshBounds[2 * i])
        {
          return false;
        }
      }
      return true;
    };

    // ---- Image criteria ---------------------------------------------------------------------
    charge(-1);
    double voxelSize = 1.0;
    if (!image)
    {
      for (int r : { RowRegion, RowDice, RowCoverage })
      {
        if (haveLabels)
        {
          rows[r].NotComputed(noImage);
        }
      }
    }
    else
    {
      this->SetProgressText("Image volumes");
      double spacing[3];
      image->GetSpacing(spacing);
      voxelSize = std::min({ spacing[0], spacing[1], spacing[2] });
      // The array named by SetInputArrayToProcess(0, ...), looked up in the image whatever port
      // the caller wrote (ParaView's array selection does not always say port 1); otherwise the
      // active point scalars.
      vtkDataArray* scalars = image->GetPointData()->GetScalars();
      if (vtkInformation* arrayInfo = this->GetInputArrayInformation(0))
      {
        // An empty name is no choice at all (ParaView's default before the user picks one).
        if (arrayInfo->Has(vtkDataObject::FIELD_NAME()) && arrayInfo->Get(vtkDataObject::FIELD_NAME()) &&
          *arrayInfo->Get(vtkDataObject::FIELD_NAME()) != '\0')
        {
          scalars = image->GetPointData()->GetArray(arrayInfo->Get(vtkDataObject::FIELD_NAME()));
          if (!scalars)
          {
            vtkWarningMacro(<< "The label image has no point array '"
                            << arrayInfo->Get(vtkDataObject::FIELD_NAME())
                            << "'; its active scalars are used.");
            scalars = image->GetPointData()->GetScalars();
          }
        }
      }
      std::string imageProblem;
      if (!scalars)
      {
        imageProblem = "the label image has no point scalars";
      }
      else if (!tissuemesh::IsIntegerScalarType(scalars->GetDataType()) || scalars->GetNumberOfComponents() != 1)
      {
        imageProblem = std::string("the label image's array '") +
          (scalars->GetName() ? scalars->GetName() : "") + "' is not one integer component (" +
          scalars->GetDataTypeAsString() + " x" +
          std::to_string(scalars->GetNumberOfComponents()) + ")";
      }
      else if (scalars->GetNumberOfTuples() != image->GetNumberOfPoints())
      {
        imageProblem = "the label image's scalars do not match its points";
      }
      else if (!(voxelSize > 0.0))
      {
        imageProblem = "the label image's spacing is not positive";
      }
      double imageBounds[6];
      image->GetBounds(imageBounds);
      for (int i = 0; i < 3 && imageProblem.empty(); ++i)
      {
        imageBounds[2 * i] -= 0.5 * spacing[i];
        imageBounds[2 * i + 1] += 0.5 * spacing[i];
      }
      if (imageProblem.empty() && haveLabels && !overlaps(imageBounds))
      {
        std::ostringstream os;
        os << "the mesh (bounds " << meshBounds[0] << ".." << meshBounds[1] << ", "
           << meshBounds[2] << ".." << meshBounds[3] << ", " << meshBounds[4] << ".."
           << meshBounds[5] << ") and the image (bounds " << imageBounds[0] << ".."
           << imageBounds[1] << ", " << imageBounds[2] << ".." << imageBounds[3] << ", "
           << imageBounds[4] << ".." << imageBounds[5] << ") do not overlap";
        imageProblem = os.str();
      }
      if (image->GetDirectionMatrix() && !image->GetDirectionMatrix()->IsIdentity())
      {
        vtkWarningMacro(<< "The label image has a direction matrix; it is ignored.");
      }
      if (!imageProblem.empty())
      {
        vtkErrorMacro(<< "The image criteria are not computed: " << imageProblem << ".");
        for (int r : { RowRegion, RowDice, RowCoverage })
        {
          if (haveLabels)
          {
            rows[r].NotComputed(imageProblem);
          }
        }
      }
      else if (haveLabels)
      {
        const int64_t nvox = image->GetNumberOfPoints();
        void* raw = scalars->GetVoidPointer(0);
        std::unordered_map<int64_t, int64_t> counts;
        switch (scalars->GetDataType())
        {
          vtkTemplateMacro(tissuemesh::CountLabels(static_cast<const VTK_TT*>(raw), nvox, counts));
        }
        const double voxelVolume = spacing[0] * spacing[1] * spacing[2];
        std::vector<int64_t> absent;
        for (size_t i = 0; i < ncell; ++i)
        {
          const int64_t label = topology.Labels[cells[i]];
          auto it = counts.find(label);
          if (it != counts.end() && it->second > 0)
          {
            inImage[i] = 1;
            imageVolume[i] = it->second * voxelVolume;
          }
          else
          {
            absent.push_back(label);
          }
        }
        if (!absent.empty())
        {
          vtkWarningMacro(<< absent.size() << " labels of the mesh are absent from the image ("
                          << LabelList(absent) << "); they are left out of the image criteria "
                          << "(InImage = 0 in the cell table).");
          const std::string note = std::to_string(absent.size()) + " mesh labels absent from the image";
          rows[RowRegion].AddNote(note);
          rows[RowDice].AddNote(note);
        }
        std::vector<char> useRegion(ncell);
        for (size_t i = 0; i < ncell; ++i)
        {
          useRegion[i] = closed[i] && inImage[i];
        }
        rows[RowRegion].Set(q::RegionConsistency(meshVolume, imageVolume, useRegion),
          "no closed mesh cell is found in the image");
        charge(RowRegion);

        // Coverage: the image's cells that the mesh has.
        int64_t imageCells = 0, meshed = 0;
        for (const auto& kv : counts)
        {
          if (kv.first == this->BackgroundLabel || kv.first == 0)
          {
            continue;
          }
          ++imageCells;
          meshed += topology.CellIndex(kv.first) >= 0 ? 1 : 0;
        }
        if (imageCells > 0)
        {
          rows[RowCoverage].Set(
            q::Score{ static_cast<double>(meshed) / imageCells, imageCells }, "");
          if (meshed < imageCells)
          {
            rows[RowCoverage].AddNote(
              std::to_string(imageCells - meshed) + " image cells are not in the mesh");
          }
        }
        else
        {
          rows[RowCoverage].NotComputed("the image has no cell");
        }
        charge(RowCoverage);

        if (this->ComputeDice)
        {
          this->SetProgressText("Voxelising the cells (Dice overlap)");
          this->UpdateProgress(0.6);
          q::VoxelGrid grid;
          int extent[6];
          image->GetExtent(extent);
          double origin[3];
          image->GetOrigin(origin);
          for (int i = 0; i < 3; ++i)
          {
            grid.Dimensions[i] = extent[2 * i + 1] - extent[2 * i] + 1;
            grid.Spacing[i] = spacing[i];
            grid.Origin[i] = origin[i] + extent[2 * i] * spacing[i];
          }
          const int type = scalars->GetDataType();
          vtkSMPTools::For(0, static_cast<vtkIdType>(ncell), [&](vtkIdType begin, vtkIdType end) {
            for (vtkIdType i = begin; i < end; ++i)
            {
              if (!useRegion[i])
              {
                continue;
              }
              const int64_t label = topology.Labels[cells[i]];
              int64_t inter = 0;
              const int64_t inside = q::RasterizeCell(topology, points.data(), cells[i], grid,
                [&](int64_t first, int64_t length) {
                  switch (type)
                  {
                    vtkTemplateMacro(
                      inter += CountMatches(static_cast<const VTK_TT*>(raw), first, length, label));
                  }
                });
              const double imageCount = imageVolume[i] / voxelVolume;
              dice[i] = 2.0 * inter / (inside + imageCount);
            }
          });
          rows[RowDice].Set(q::MeanOver(dice, useRegion), "no closed mesh cell is found in the image");
          charge(RowDice);
        }
        else
        {
          rows[RowDice].NotComputed("ComputeDice is off");
        }
      }
    }
    if (this->CheckAbort())
    {
      return 1;
    }
    this->UpdateProgress(0.8);

    // ---- Corner criteria --------------------------------------------------------------------
    charge(-1);
    if (haveLabels)
    {
      if (!cornerSet || cornerSet->GetNumberOfPoints() == 0)
      {
        const std::string why = cornerSet ? "the Corners input has no points" : noCorners;
        rows[RowPoint].NotComputed(why);
        rows[RowPointSameLabels].NotComputed(why);
      }
      else
      {
        this->SetProgressText("Corner distances");
        const vtkIdType ncorner = cornerSet->GetNumberOfPoints();
        std::vector<double> imageCorners(3 * static_cast<size_t>(ncorner));
        for (vtkIdType i = 0; i < ncorner; ++i)
        {
          cornerSet->GetPoint(i, &imageCorners[3 * i]);
        }
        double cornerBounds[6];
        cornerSet->GetBounds(cornerBounds);
        if (!overlaps(cornerBounds))
        {
          vtkWarningMacro(<< "The image corners and the mesh do not overlap: the interest point "
                          << "criterion will be low; are they from the same image?");
          rows[RowPoint].AddNote("corners and mesh do not overlap");
        }
        const q::MeshCorners meshCorners = q::FindMeshCorners(topology, points.data());
        rows[RowPoint].Set(
          q::InterestPointPreservation(imageCorners, meshCorners.Coordinates, voxelSize),
          "the mesh has no corner (vertex of 4 or more cells)");
        charge(RowPoint);
        std::vector<int64_t> flat;
        if (ReadInt64Tuples(
              cornerSet->GetPointData()->GetArray("CornerLabels"), 0, ncorner, 4, flat))
        {
          std::vector<std::array<int64_t, 4>> tuples(ncorner);
          for (vtkIdType i = 0; i < ncorner; ++i)
          {
            tuples[i] = { { flat[4 * i], flat[4 * i + 1], flat[4 * i + 2], flat[4 * i + 3] } };
          }
          int64_t matched = 0;
          rows[RowPointSameLabels].Set(q::InterestPointPreservationSameLabels(imageCorners, tuples,
                                         meshCorners, this->BackgroundLabel, voxelSize, &matched),
            "no image corner has a mesh corner with the same 4 labels");
          rows[RowPointSameLabels].AddNote(std::to_string(matched) + " of " +
            std::to_string(ncorner) + " image corners matched by labels");
          charge(RowPointSameLabels);
        }
        else
        {
          rows[RowPointSameLabels].NotComputed("the corners have no CornerLabels (int x4) array");
        }
      }
    }

    // ---- Output tables ----------------------------------------------------------------------
    charge(-1);
    vtkNew<vtkStringArray> name;
    name->SetName("Criterion");
    vtkNew<vtkDoubleArray> value;
    value->SetName("Value");
    vtkNew<vtkDoubleArray> target;
    target->SetName("Target");
    vtkNew<vtkIntArray> computed;
    computed->SetName("Computed");
    vtkNew<vtkTypeInt64Array> count;
    count->SetName("Count");
    vtkNew<vtkStringArray> note;
    note->SetName("Note");
    for (int r = 0; r < NumberOfRows; ++r)
    {
      name->InsertNextValue(RowNames[r]);
      value->InsertNextValue(rows[r].Computed ? rows[r].Value : NaN);
      target->InsertNextValue(this->TargetValue);
      computed->InsertNextValue(rows[r].Computed ? 1 : 0);
      count->InsertNextValue(rows[r].Count);
      note->InsertNextValue(rows[r].Note);
    }
    criteriaTable->AddColumn(name);
    criteriaTable->AddColumn(value);
    criteriaTable->AddColumn(target);
    criteriaTable->AddColumn(computed);
    criteriaTable->AddColumn(count);
    criteriaTable->AddColumn(note);

    auto addDouble = [&](const char* n, const std::vector<double>& v) {
      vtkNew<vtkDoubleArray> a;
      a->SetName(n);
      a->SetNumberOfValues(static_cast<vtkIdType>(v.size()));
      std::copy(v.begin(), v.end(), a->GetPointer(0));
      cellTable->AddColumn(a);
    };
    auto addInt = [&](const char* n, auto&& get) {
      vtkNew<vtkIntArray> a;
      a->SetName(n);
      a->SetNumberOfValues(static_cast<vtkIdType>(ncell));
      for (size_t i = 0; i < ncell; ++i)
      {
        a->SetValue(static_cast<vtkIdType>(i), static_cast<int>(get(i)));
      }
      cellTable->AddColumn(a);
    };
    vtkNew<vtkTypeInt64Array> labelColumn;
    labelColumn->SetName("Label");
    labelColumn->SetNumberOfValues(static_cast<vtkIdType>(ncell));
    for (size_t i = 0; i < ncell; ++i)
    {
      labelColumn->SetValue(static_cast<vtkIdType>(i), topology.Labels[cells[i]]);
    }
    cellTable->AddColumn(labelColumn);
    addDouble("MeshVolume", meshVolume);
    addDouble("ImageVolume", imageVolume);
    addDouble("HullVolume", hullVolume);
    addDouble("Convexity", convexity);
    addInt("Triangles", [&](size_t i) { return triangleCount[i]; });
    addInt("Neighbors", [&](size_t i) { return neighborCount[i]; });
    addDouble("SurfaceArea", surfaceArea);
    addDouble("ExteriorArea", exteriorArea);
    addInt("OnSurface", [&](size_t i) { return onSurface[i]; });
    addInt("Closed", [&](size_t i) { return closed[i]; });
    addInt("InImage", [&](size_t i) { return inImage[i]; });
    addDouble("Dice", dice);

    charge(-1);
    this->UpdateProgress(1.0);
    return 1;
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< "Quality criteria failed: " << e.what());
  }
  catch (...)
  {
    vtkErrorMacro(<< "Quality criteria failed with an unknown error.");
  }
  return 0;
}
