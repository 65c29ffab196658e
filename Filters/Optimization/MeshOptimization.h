// SPDX-License-Identifier: BSD-3-Clause
// The energy minimisation of the paper (section 4.3) on a tissue mesh, without VTK.
//
// Energy (all lengths in the optimiser's unit, which EnergyMeshOptimizer sets to the mean edge
// length of the input mesh by default; see its LengthUnit):
//
//   E = wG E_gradient + wP E_planarity + wL E_line + wQ E_quality + wS E_size
//
//   E_gradient  = sum over vertices of -|grad S|(P(v))                     (GradientEnergy.h)
//   E_planarity = sum over vertices, over the planes they lie on (each wall between two
//                 cells; each patch of a cell's outer surface, split at creases), of the
//                 Huber distance to the plane                              (PlanarityEnergy.h)
//   E_line      = 1/4 sum over junction edges of their squared length     (LineEnergy.h)
//   E_quality   = 1/3 sum over triangles of E_qual(t)                     (TriangleQualityEnergy.h)
//   E_size      = 1/3 sum over triangles of (A(t) - mean A)^2             (TriangleSizeEnergy.h)
//
// The factor 1/3 on the triangle terms is the paper's equation 7 ("one third per vertex"): with
// it, the paper's per-vertex gradients are the exact gradients of the energies above, so the step
// descends exactly the reported E (the interface planes being frozen during one evaluation, as
// the paper says). The weights therefore keep the paper's meaning and defaults.
//
// Step (equation 5): P <- P - min(1, s / |dE/dP|) dE/dP, s = MaximumStep, for every vertex at
// once (a Jacobi update: all gradients at the current positions, then all moves), so the result
// does not depend on the order of the vertices nor on the number of threads. With AdaptiveStep
// (on by default; beyond the paper) s is each vertex's own bound, at most MaximumStep: halved
// when the vertex's gradient points against its previous one (it stepped over its minimum),
// grown by 1.2 when it points the same way (the sign rule of Rprop). In the optimiser's unit the
// gradients of almost all vertices exceed MaximumStep, so the paper's step moves every vertex by
// the full bound at every iteration, back and forth across its minimum
// (Filters/Optimization/README.md). Matched corners
// (CornerMatching.h) instead travel linearly from their start to their image corner over the
// iterations and feel no force.
//
// Volume constraint (VolumeConstraint, 1 by default; beyond the paper): when the cells' image
// volumes are given (SetCellVolumeTargets), each step is followed by the smallest correction
// that brings the constrained cells' volumes, to first order, that fraction of the way to their
// image volumes (VolumeConstraint.h). Held axes (box faces, matched corners) stay held. Its
// Jacobian is computed at the first step and then every VolumeJacobianInterval steps.
//
// Fold-over safeguard (PreventFoldOvers, on by default; beyond the paper, which only relies on the
// small step): after the moves of one iteration (the energy step and the volume correction
// together), a triangle whose normal has turned by 90 degrees or more from the input mesh's normal,
// or whose area projected on that normal fell below 1 % of its input area, is bad, and so is an
// exterior triangle at a surface corner (three cells and the exterior) that turned over on the
// corner's tangent plane, the plane of the mean outward normal of the corner's exterior triangles
// (the surface arrangement criterion's fold), when it started the right way up; the moves of its
// vertices (for a fold, of every vertex of the corner's fan) are cancelled for this iteration
// (repeated until no triangle is bad). Every vertex is
// cancelled at most once, so this always ends; no triangle of the output is inverted or
// degenerate.
//
// Image border (KeepImageBorder, on by default; beyond the paper, whose data had the whole
// meristem inside the image): cells cut by the image border are closed by the mesher with
// triangles on the image box, whose "exterior" is not the tissue surface. A vertex touching the
// exterior and lying within BorderTolerance (0.6) voxel of a face of the gradient image's box
// (or outside it: the mesher puts box vertices up to half a voxel out) is a border vertex of
// that face; the component of its move normal to that face is zeroed (on an edge or a corner of
// the box, along both or all three axes), so no force pulls it off the box. Triangles whose three
// vertices are border vertices of a common face are left out of the mean plane of their exterior
// interface: the plane of a cell's outer surface is fitted to its real tissue surface only, and a
// border vertex does not feel that plane (it is on the box's closure, and the plane would drag it
// along the face).
// Likewise, edges whose two ends are border vertices of a common face are not junction lines
// (they trace walls cut by the image border, bordered by the box's artificial exterior): the
// line term ignores them, and a border vertex feels no line force (it ends lines that the
// border cuts, whose Laplacian there is one-sided).
// And no vertex touching the exterior moves beyond the box of the image's voxels (half a voxel
// outside the first and last grid points): one reaching it stops on it. Without a gradient
// image the box is the input mesh's bounding box.
// Matched corners still travel to their image corner.
#ifndef MeshOptimization_h
#define MeshOptimization_h

#include "ChunkGroupSums.h"
#include "CornerMatching.h"
#include "GradientEnergy.h"
#include "ParallelRange.h"
#include "PlanarityEnergy.h"
#include "StageCallbacks.h"
#include "TissueMeshFiltersModule.h"
#include "TissueTopology.h"
#include "VolumeConstraint.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tissuemesh
{
struct OptimizerSettings
{
  double GradientWeight = 0.17;
  double PlanarityWeight = 0.47;
  double LineWeight = 1.3;
  double QualityWeight = 2.0;
  double SizeWeight = 0.005;
  /// Largest move of a vertex per iteration (sigma_v), in the optimiser's length unit.
  double MaximumStep = 1.0;
  int Iterations = 20;
  /// Each vertex has its own step bound, at most MaximumStep: halved when its gradient turns
  /// back (it stepped over its minimum), grown by 1.2 otherwise (beyond the paper; see Step).
  bool AdaptiveStep = true;
  /// Fraction of the cells' volume error (against SetCellVolumeTargets) removed after each step,
  /// in [0, 1]; 0 leaves the volumes free, as the paper does.
  double VolumeConstraint = 1.0;
  bool PreventFoldOvers = true;
  /// Vertices of the exterior surface lying on a face of the gradient image's box (the mesher's
  /// closure of the cells the image border cuts) only slide within that face, and the triangles
  /// on the box do not count in the mean plane of the exterior surface (see the header comment).
  bool KeepImageBorder = true;
};

/// The unweighted value of each term (see the header comment) and the weighted total; and, not
/// an energy, the mean relative volume error of the constrained cells (0 without targets).
struct EnergyValues
{
  double Gradient = 0, Planarity = 0, Line = 0, Quality = 0, Size = 0, Total = 0;
  double VolumeError = 0;
};

/// Counts of bad triangles against the input mesh: inverted = the normal turned by more than
/// 90 degrees; degenerate = area below 1e-6 of the input's mean triangle area (or not finite).
struct TriangleDefects
{
  int64_t Inverted = 0;
  int64_t Degenerate = 0;
};

/// Mean length of the edges of `topology` at `points` (x, y, z per vertex); 0 without edges.
/// The optimiser's default length unit (EnergyMeshOptimizer::LengthUnit).
TISSUEMESHFILTERS_EXPORT double MeanEdgeLength(
  const TissueTopology& topology, const double* points, size_t count);
inline double MeanEdgeLength(const TissueTopology& topology, const std::vector<double>& points)
{
  return MeanEdgeLength(topology, points.data(), points.size());
}

class TISSUEMESHFILTERS_EXPORT MeshOptimizer
{
public:
  /// Prepares the optimisation of `points` (x, y, z per vertex of `topology`, in the optimiser's
  /// unit; copied). `field` (may be null: no image term) must outlive the optimiser, as must the
  /// topology. `cellVolumeTargets` as for SetCellVolumeTargets (empty: none); prepared here at
  /// the same time as the rest when SetParallelTasks was given threads. Returns false with a
  /// message on inconsistent sizes or non-finite coordinates.
  bool Setup(const TissueTopology& topology, const double* points, size_t count,
    const LabelGradientField* field, const OptimizerSettings& settings,
    const std::vector<double>& cellVolumeTargets, std::string& error);
  bool Setup(const TissueTopology& topology, const double* points, size_t count,
    const LabelGradientField* field, const OptimizerSettings& settings, std::string& error)
  {
    return this->Setup(topology, points, count, field, settings, {}, error);
  }
  bool Setup(const TissueTopology& topology, const std::vector<double>& points,
    const LabelGradientField* field, const OptimizerSettings& settings, std::string& error)
  {
    return this->Setup(topology, points.data(), points.size(), field, settings, {}, error);
  }

  /// Vertices that travel to a fixed target (matched corners), in the optimiser's unit.
  void SetCornerTargets(const std::vector<CornerMatch>& matches);
  /// Vertices of protected junction lines: each moves only along its line, in the direction
  /// between its two junction neighbours at the current positions (the volume correction holds
  /// them). A vertex without exactly two junction neighbours, or with a corner target, is left
  /// as it was. Call after Setup and SetCornerTargets.
  void SetSlidingVertices(const std::vector<int32_t>& vertices);
  /// Image volume of each cell, indexed like TissueTopology::Labels, in the optimiser's unit
  /// cubed, for the volume constraint (the exterior's entry, entries that are not positive and
  /// finite, and cells whose surface is not closed are left free). Call after Setup. Returns the
  /// number of constrained cells.
  int64_t SetCellVolumeTargets(const std::vector<double>& volumes);
  int64_t NumberOfConstrainedCells() const { return this->Volumes.NumberOfConstrainedCells(); }
  /// Steps whose volume correction could not be computed (its system singular); 0 normally.
  int64_t NumberOfFailedVolumeCorrections() const { return this->FailedVolumeCorrections; }
  /// Loops run through this function (default: sequential).
  void SetParallelFor(ParallelFor parallelFor) { this->For = std::move(parallelFor); }
  /// Independent parts of Setup run through this function (default: in order).
  void SetParallelTasks(ParallelTasks parallelTasks) { this->Tasks = std::move(parallelTasks); }

  /// Energy at the current positions and, if `gradient` is not null, the exact gradient of the
  /// weighted total (3 doubles per vertex; planes fitted at the current positions and frozen).
  EnergyValues Evaluate(std::vector<double>* gradient = nullptr);

  /// One iteration (0-based index among settings.Iterations); returns the number of vertices
  /// whose move the safeguard cancelled.
  int64_t Step(int iteration);

  /// Runs all iterations. `history` receives Iterations + 1 energies (entry i: after i
  /// iterations), `rejected` the safeguard count of each iteration. After each iteration the
  /// callbacks get its progress and may abort (then the history is shorter); their loop is not
  /// used (SetParallelFor gives it). Returns false when aborted.
  bool Run(std::vector<EnergyValues>& history, std::vector<int64_t>& rejected,
    const StageCallbacks& callbacks = StageCallbacks());

  /// Bad triangles of the current positions against the input mesh.
  TriangleDefects CountDefects() const;

  const std::vector<double>& GetPoints() const { return this->Points; }
  /// Replaces the current positions (same size; for tests and restarts). The input mesh stays
  /// the reference of the safeguard; the volume constraint's Jacobian is computed afresh.
  void SetPoints(const std::vector<double>& points)
  {
    if (points.size() == this->Points.size())
    {
      this->Points.assign(points.begin(), points.end());
      this->TrianglesAtPoints = false;
      this->AreasAtPoints = false;
      this->VolumeSteps = 0;
    }
  }
  const OptimizerSettings& GetSettings() const { return this->Settings; }
  /// Per vertex, the axes (bit a for axis a) of the box faces it is held on (KeepImageBorder).
  const std::vector<uint8_t>& GetBorderAxes() const { return this->BorderAxes; }
  static constexpr double BorderTolerance = 0.6;
  static constexpr uint8_t ClampToBox = 8; // BorderAxes flag: a vertex of the exterior surface
  int64_t NumberOfMatchedCorners() const { return this->NumberOfMatched; }

  /// Derived adjacency (exposed for tests): the planes of each vertex, junction neighbours of
  /// each vertex. A plane is that of a wall between two cells, or of one patch of a cell's outer
  /// surface (split at creases; see BuildPlaneGroups).
  const CSR& GetVertexInterfaces() const { return this->VertexInterfaces; }
  const CSR& GetJunctionNeighbors() const { return this->JunctionNeighbors; }
  /// Planes of the last evaluation, and the interface (TissueTopology::Interfaces) of each.
  const std::vector<InterfacePlane>& GetPlanes() const { return this->Planes; }
  const std::vector<int32_t>& GetPlaneInterface() const { return this->PlaneInterface; }
  /// A patch of a cell's outer surface takes the neighbouring triangles whose normal lies within
  /// this angle (degrees) of its mean normal; each patch has its own plane.
  static constexpr double CreaseAngle = 40.0;
  /// The volume constraint's Jacobian is computed at the first step and then at every this many
  /// steps (CellVolumeConstraint::Project).
  static constexpr int VolumeJacobianInterval = 10;

private:
  void BuildPlaneAdjacency();
  void BuildVertexAdjacency();
  void BuildPlaneGroups();
  void BuildCornerRows();
  /// The surface corners the fold-over guard watches (SurfaceCornerTriangles).
  void BuildSurfaceCorners();
  /// Whether triangle t is turned over on the tangent plane of one of its surface corners.
  bool FoldsACorner(int32_t t, const double* points) const;
  void BuildPlaneSums();
  // Returns the mean triangle area; stores the unit normals (and, before the chunks' sums are
  // built, the volumes) only when `store` is set.
  double TriangleTerms(const double* points, bool store);
  // The step an evaluation takes in its vertex pass (Step): the iterations left, this one
  // included, and whether it sums the volume correction's J (Q - P) block by block.
  struct StepPlan
  {
    int Remaining = 1;
    bool SumMoves = false;
  };
  // Evaluate, storing the triangles' unit normals only with `storeNormals` (the volume
  // constraint reads them where it refreshes its Jacobian); with a `plan`, also the step into
  // NewPoints.
  EnergyValues EvaluateTerms(
    std::vector<double>* gradient, bool storeNormals, const StepPlan* plan);
  void VertexTerms(int64_t begin, int64_t end, const double* points);
  void StepVertices(int64_t begin, int64_t end, int remaining, const double* cur, double* next);
  void SumStoredTriangles(const double* points);
  double FitPlanesAndSumVolumes(); // returns the mean relative volume error
  void TriangleAreas(const double* points, bool testFoldOvers);
  void SampleField(const double* points);
  bool IsBad(int32_t t, const double* points) const;
  void ClampIntoBox(const double* cur, double* next);
  void ClampIntoBox(int64_t begin, int64_t end, const double* cur, double* next); // [begin, end)
  void ClampVertex(int64_t v, const double* cur, double* next) const;
  void ListClampedVertices();
  int64_t CancelFoldOvers(const double* cur, double* next);

  const TissueTopology* Topology = nullptr;
  const LabelGradientField* Field = nullptr;
  OptimizerSettings Settings;
  ParallelFor For = SequentialFor;
  ParallelTasks Tasks = SequentialTasks;

  std::vector<double> Points, NewPoints;
  CSR VertexInterfaces, JunctionNeighbors;
  std::vector<int32_t> TrianglePlane;  // plane of each triangle
  std::vector<int32_t> PlaneInterface; // interface of each plane
  std::vector<uint8_t> BorderAxes;         // per vertex, see GetBorderAxes
  double BoxLow[3] = { 0, 0, 0 }, BoxHigh[3] = { 0, 0, 0 }; // voxel box, optimiser's unit
  std::vector<int32_t> CornerIndex;        // per vertex: index into CornerTargets, or -1
  std::vector<std::array<int32_t, 2>> SlideEnds; // per vertex: its line neighbours, or -1
  std::vector<int32_t> ClampedVertices;    // see ListClampedVertices
  std::vector<double> CornerTargets;
  int64_t NumberOfMatched = 0;

  // Per-triangle work arrays (allocated once).
  std::vector<double> TriNormal, TriArea;
  std::vector<double> ChunkSums;  // per chunk of triangles: quality and size energy sums
  std::vector<double> ChunkAreas; // per chunk of triangles: the sum of TriArea
  bool AreasAtPoints = false;     // TriArea and ChunkAreas are those of Points (the guard's)
  double QualitySum = 0, SizeSum = 0; // of the last TriangleTerms
  // The triangles' regularity gradients summed per vertex (rows 0 .. nv - 1), and per chunk of
  // triangles for the vertices whose triangles lie in several (see BuildCornerRows).
  std::vector<double> TriangleForce;
  std::vector<int32_t> CornerRow;   // per triangle corner: its row of TriangleForce
  std::vector<int32_t> SplitVertex; // vertices with a row per chunk, ascending
  std::vector<int32_t> SplitRows;   // their rows: SplitRows[i] .. SplitRows[i + 1]
  // Signed volume of the tetrahedron (VolumeOrigin, triangle), stored by the set-up's triangle
  // pass for the first evaluation (SumStoredTriangles).
  std::vector<double> TriVolume;
  // Per plane and chunk of triangles (ChunkGroupSums.h), the sums over the plane's triangles of
  // the unit normals and barycentres of those fitted to it, and of their volumes as seen from the
  // first cell of its interface; the cells' volumes are then those of their planes. Built in
  // Setup, taken in each triangle pass after it.
  ChunkGroupSums<8> PlaneSums; // normal, volume, barycentre, 0
  bool ChunkSumsBuilt = false;
  std::vector<uint8_t> PlaneSide; // per triangle: PlaneSideFitted | PlaneSideFlipped
  static constexpr uint8_t PlaneSideFitted = 1;  // fitted to its plane (BuildPlaneAdjacency)
  static constexpr uint8_t PlaneSideFlipped = 2; // its first cell is its interface's second
  std::vector<int32_t> PlaneFitCount; // per plane, its fitted triangles
  std::vector<double> PlaneVolume;    // per plane, the sum of its triangles' signed volumes
  CSR CellPlanes; // per cell: p + 1 for a plane whose interface's first cell it is, else -(p + 1)
  double VolumeOrigin[3] = { 0, 0, 0 };
  std::vector<double> CellVolume; // per compact cell, at the current positions
  CellVolumeConstraint Volumes;
  std::vector<uint8_t> HeldAxes; // per vertex: axes the volume correction must not move
  int64_t VolumeSteps = 0;       // volume corrections since the set-up
  int64_t FailedVolumeCorrections = 0;
  std::vector<double> InitialNormal, InitialArea; // unit normal and area of the input
  // Surface corners (three cells and the exterior at a vertex): each one's exterior triangles,
  // signed +(t+1) where t's normal points to the exterior and -(t+1) where it points inward;
  // and per triangle up to three of them (-1: none), those on whose tangent plane the triangle
  // starts the right way up.
  CSR SurfaceCornerTriangles;
  std::vector<std::array<int32_t, 3>> TriangleSurfaceCorners;
  bool TrianglesAtPoints = false; // the per-triangle arrays are those of Points (set-up)
  double InitialMeanArea = 0;
  std::vector<uint8_t> TriBad;
  std::vector<uint8_t> ChunkBad; // per chunk of triangles: has a bad one (2: its area sum to redo)
  // Per-vertex work arrays.
  std::vector<double> Grad, VertexEnergyG, VertexEnergyP, VertexEnergyL;
  std::vector<uint8_t> Rejected;
  FieldWindows Windows; // per vertex, the field around the cell it sampled last
  std::vector<double> StepLength;       // per vertex, its own step bound (AdaptiveStep)
  std::vector<double> PreviousGradient; // per vertex, the gradient of the last step
  // Work lists of the fold-over guard (capacity reused): vertices to cancel, and the triangles
  // whose corners it moved back.
  std::vector<int32_t> Wave, Candidates, Touched;
  std::vector<InterfacePlane> Planes;
  EnergyValues LastEnergy;
};
} // namespace tissuemesh

#endif
