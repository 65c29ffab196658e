// SPDX-License-Identifier: BSD-3-Clause
// SyntheticTissue: a synthetic shoot apical meristem with exact ground truth, without VTK.
//
// The tissue is a hemispherical dome (radius R, flat base) that sits inside the image with
// exterior (label 1) all around it, base included, so that every cell is closed. Seeds are laid
// in NumberOfLayers layers: layer k < NumberOfLayers on the sphere at depth (k - 1/2) t under the
// dome surface (L1, L2, ...), the last layer (the corpus) fills the rest of the dome; t is the
// layer thickness. Seeds are spread by a deterministic repulsion and each voxel centre inside the
// dome takes the label of its nearest seed, so every cell is a Voronoi cell clipped by the convex
// dome: convex, and known exactly. Cells are labelled 2..N+1 (by layer, then from the apex down).
//
// Ground truth (all in physical coordinates, image origin 0):
// - cell corners: Voronoi vertices inside the dome (circumcentres of Delaunay tetrahedra of the
//   seeds; labels = the 4 seeds' cells);
// - surface corners: points where Voronoi edges (duals of Delaunay triangles: 3 cells) cross the
//   dome surface, sphere or base (labels = the 3 cells and the exterior 1).
// Near-degenerate configurations (two corners closer than MinimumCornerSeparation voxel, a cell
// corner less than a voxel under the surface, a Voronoi edge grazing the surface, a surface corner
// within 1.5 voxels of the rim of the base) are removed before voxelisation by small greedy seed
// moves: first rounds over the whole diagram (a move is kept when it lowers the badness of the
// seed's configurations; 20000 / N rounds, at most 200), then sweeps where each remaining bad
// seed tries a few moves scored on the Delaunay triangulation of its neighbourhood only (a fixed
// budget of local evaluations). Random seeds, even well spread ones, make such configurations
// often (e.g. where the junctions of the L1/L2 interface cross); tissues up to ~500 cells are
// (almost) fully repaired (Filters/Sources/README.md). Corners still ambiguous after the budget
// are left out of the ground truth and counted (AmbiguousCorners), as are corners whose cells do
// not all meet in the 4x4x4 voxel window around them (DroppedCorners).
//
// Distances in voxels are measured with the largest spacing (or per axis, for corner pairs).
// The exact volume of each cell (Voronoi cell within the dome) is integrated over horizontal
// slices (polygon within a disc, exact in closed form): one Gauss rule between vertex heights is
// exact for cells inside the dome, adaptive Gauss-Legendre to ~1e-10 d^3 for cells on its
// surface, so volumes are exact to rounding (they sum to the dome's volume within 1e-6).
#ifndef SyntheticTissue_h
#define SyntheticTissue_h

#include "LabelImageView.h"
#include "StageCallbacks.h"

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace tissuemesh
{

struct SyntheticTissueParameters
{
  int NumberOfCells = 100;  ///< cells 2..N+1, in [1, 60000]
  double CellSize = 14.0;   ///< mean cell diameter (sphere of the mean volume), voxels of the smallest spacing
  int NumberOfLayers = 3;   ///< L1 .. L(n-1) are sheets under the surface, layer n fills the rest
  std::array<double, 3> Spacing{ { 1.0, 1.0, 1.0 } };
  uint64_t RandomSeed = 1;
};

struct SyntheticTissueCell
{
  int64_t Label = 0;
  int Layer = 0;                      ///< 1 = L1 (under the dome surface) .. NumberOfLayers
  std::array<double, 3> Seed{ { 0, 0, 0 } };
  int64_t VoxelCount = 0;
  double VoxelVolume = 0.0;           ///< VoxelCount x voxel volume
  double ExactVolume = 0.0;           ///< volume of the exact convex cell (Voronoi cell within the dome)
  bool OnSurface = false;             ///< a voxel of the cell is 6-adjacent to the exterior
};

struct SyntheticTissueCorner
{
  std::array<double, 3> Position{ { 0, 0, 0 } };
  std::array<int64_t, 4> Labels{ { 0, 0, 0, 0 } };  ///< sorted ascending, exterior = 1
  bool OnSurface = false;
};

class SyntheticTissue
{
public:
  static constexpr int64_t MaximumVoxels = int64_t(512) * 512 * 512;
  static constexpr int MaximumCells = 60000;
  static constexpr double MaximumCellSize = 1000.0; ///< voxels
  static constexpr int MaximumLayers = 64;
  static constexpr int64_t ExteriorLabel = DefaultBackgroundLabel;
  /// Minimum distance, in voxels of the largest spacing, between two ground-truth corners.
  static constexpr double MinimumCornerSeparation = 1.0;

  /// Checks the parameters and lays out the dome and the image grid (cheap: no seeds yet).
  bool Plan(const SyntheticTissueParameters& parameters, std::string& error);
  /// Places the seeds, relaxes them, repairs near-degenerate Voronoi configurations and computes
  /// the exact corners and volumes. Needs Plan(). The callbacks get the fraction done and may
  /// abort the work (error "aborted"); their loop is not used.
  bool PlaceSeeds(std::string& error, const StageCallbacks& callbacks = StageCallbacks());
  /// Labels the voxels of slices [zBegin, zEnd) into `labels` (x fastest, whole image layout).
  /// Independent per voxel: any split over threads gives the same image.
  void LabelSlices(uint16_t* labels, int zBegin, int zEnd) const;
  /// Measures the labelled image: voxel counts, surface flags, corners present in the image.
  void Measure(const uint16_t* labels);
  /// All the steps, sequential, image in this->Image.
  bool Generate(const SyntheticTissueParameters& parameters, std::string& error);

  // Image grid (origin 0).
  std::array<int, 3> Dimensions{ { 0, 0, 0 } };
  std::array<double, 3> Spacing{ { 1, 1, 1 } };
  int64_t NumberOfVoxels() const
  {
    return int64_t(this->Dimensions[0]) * this->Dimensions[1] * this->Dimensions[2];
  }
  std::vector<uint16_t> Image; ///< filled by Generate() only

  // Dome: {|x - Center| <= Radius, z >= Center[2]} (the base plane passes through the centre).
  std::array<double, 3> Center{ { 0, 0, 0 } };
  double Radius = 0.0;
  double LayerThickness = 0.0;
  double CellDiameter = 0.0; ///< CellSize in physical units
  bool Inside(const double p[3]) const;

  std::vector<SyntheticTissueCell> Cells;       ///< index = label - 2
  std::vector<SyntheticTissueCorner> Corners;   ///< sorted by labels
  // Statistics of the construction.
  double MinimumSeedDistance = 0.0;   ///< physical
  double MinimumCornerDistance = 0.0; ///< voxels of the largest spacing, between kept corners
  int RepairRounds = 0;               ///< rounds of seed moves to remove degenerate configurations
  int RemainingDegeneracies = 0;      ///< configurations still too close after the last round
  int AmbiguousCorners = 0;           ///< exact corners left out: too close to another or to the rim
  int DroppedCorners = 0;             ///< exact corners whose cells do not all meet in the image

private:
  SyntheticTissueParameters Parameters;
  std::vector<SyntheticTissueCorner> AllCorners; // before the check against the image
  std::vector<double> SeedSpacing;               // target spacing of each seed (physical)
  // Uniform grid of seeds for nearest-seed queries.
  std::array<double, 3> GridOrigin{ { 0, 0, 0 } };
  double GridStep = 1.0;
  std::array<int, 3> GridSize{ { 0, 0, 0 } };
  std::vector<int32_t> GridStart, GridItems;
  std::vector<double> SeedXYZ; // packed seeds for the labelling loop

  struct Domain
  {
    bool Shell = true; // a sphere (layers under the surface) or a ball (the corpus)
    double Rho = 0.0;  // radius of the sphere / ball around Center
    double ZMin = 0.0; // lowest height of a seed above the base
    int Layer = 1;
    int Count = 0;
    double Spacing = 0.0;
  };
  std::vector<Domain> Domains;
  std::vector<int> SeedDomain;

  using SeedPoints = std::vector<std::array<double, 3>>;
  /// Seed groups of near-degenerate Voronoi configurations, each with its severity (0..1).
  using Degeneracies = std::vector<std::pair<std::vector<int>, double>>;
  // The steps of PlaceSeeds, in order.
  void RandomStart(std::mt19937_64& engine, SeedPoints& seeds, std::vector<int>& domainOf) const;
  bool RepelSeeds(SeedPoints& seeds, const std::vector<int>& domainOf,
    const StageCallbacks& callbacks, std::string& error) const;
  void LabelSeeds(const SeedPoints& seeds, const std::vector<int>& domainOf);
  double SmallestSeedDistance() const;
  bool FindDegeneracies(Degeneracies& bad, std::string& error);
  bool SpreadDegenerateSeeds(std::mt19937_64& engine, double keepApart, int maxRounds,
    Degeneracies& bad, const StageCallbacks& callbacks, std::string& error);
  bool RepairDegeneraciesLocally(std::mt19937_64& engine, double keepApart, bool repair,
    Degeneracies& bad, const StageCallbacks& callbacks, std::string& error);
  int Nearest(const double q[3], int hint) const;
  void BuildSeedGrid();
  void Project(const Domain& domain, double p[3]) const;
  /// Computes AllCorners from the seeds; with `bad`, lists the seed groups of degenerate
  /// configurations. Returns false when CGAL fails.
  bool ComputeCorners(
    std::vector<std::pair<std::vector<int>, double>>* bad, bool cells, std::string& error);
  /// Badness of the corners within rCheck of `centre` with seed `moved` at `p`, from the Delaunay
  /// triangulation of the seeds `near` alone; only corners whose empty ball lies within rLoc of
  /// `centre` are trusted (they are then corners of the whole diagram too).
  double LocalScore(int moved, const double p[3], const std::vector<int>& near, const double centre[3],
    double rCheck, double rLoc) const;
  void ComputeExactVolumes(const std::vector<std::vector<int>>& neighbours,
    const std::vector<std::vector<double>>& breaks, const std::vector<char>& interior);
  std::vector<std::vector<int>> Neighbours;
  std::vector<std::vector<double>> Breaks;
  std::vector<char> InteriorCell;
};

} // namespace tissuemesh

#endif
