// SPDX-License-Identifier: BSD-3-Clause
#include "VolumeConstraint.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>

namespace tissuemesh
{
struct CellVolumeConstraint::Solver
{
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> Factor;
  Eigen::VectorXd Diagonal; // diagonal of J J^T when it was factorised
  bool Factored = false;
  Eigen::VectorXd JacobianDiagonal; // diagonal of J J^T for the J in CellGradient
  bool HaveJacobian = false;        // CellGradient holds a J (Project refreshed it once)
  // The lower triangle of J M^-1 J^T, column by column; the pattern is that of cells sharing a
  // vertex, known from the topology.
  Eigen::SparseMatrix<double> Matrix;
};

CellVolumeConstraint::CellVolumeConstraint() = default;
CellVolumeConstraint::~CellVolumeConstraint() = default;

int64_t CellVolumeConstraint::SetTargets(const TissueTopology& topology,
  const std::vector<double>& targets, const ParallelFor& parallelFor)
{
  this->Topology = &topology;
  const int32_t ncells = static_cast<int32_t>(topology.Labels.size());
  this->Cells.clear();
  this->Targets.clear();
  this->Constraint.assign(ncells, -1);
  this->System.reset();
  this->CellGradient.clear();
  if (targets.empty())
  {
    return 0;
  }
  // The volume of an open surface depends on the origin: such a cell stays free.
  const std::vector<uint8_t>& closed = topology.ClosedCells();
  for (int32_t c = 0; c < ncells && c < static_cast<int32_t>(targets.size()); ++c)
  {
    if (c != topology.Exterior && targets[c] > 0.0 && std::isfinite(targets[c]) && closed[c])
    {
      this->Constraint[c] = static_cast<int32_t>(this->Cells.size());
      this->Cells.push_back(c);
      this->Targets.push_back(targets[c]);
    }
  }
  if (this->Cells.empty())
  {
    return 0;
  }
  const CSR& vc = topology.VertexCells;
  const CSR& vt = topology.VertexTriangles;
  const int32_t n = static_cast<int32_t>(this->Cells.size());
  this->EntryRow.resize(vc.Items.size());
  for (size_t e = 0; e < vc.Items.size(); ++e)
  {
    const int32_t r = this->Constraint[vc.Items[e]];
    this->EntryRow[e] = r >= 0 ? r : n;
  }
  // The slots: each of the vertex's cells marks its place (255 when free) in a per-cell array,
  // which its triangles' cells then read, without a search.
  this->TriangleCellSlots.resize(vt.Items.size());
  parallelFor(topology.NumberOfPoints, [&](int64_t begin, int64_t end) {
    std::vector<uint8_t> slotOf(ncells, 255);
    for (int64_t vi = begin; vi < end; ++vi)
    {
      const int32_t v = static_cast<int32_t>(vi);
      const int32_t nc = std::min(255, vc.Size(v)); // more than 254 cells: the rest stay free
      for (int32_t i = 0; i < nc; ++i)
      {
        const int32_t cell = vc.Begin(v)[i];
        const bool free = this->EntryRow[vc.Offsets[v] + i] == n;
        slotOf[cell] = free ? uint8_t(255) : static_cast<uint8_t>(i);
      }
      for (int32_t e = vt.Offsets[v]; e < vt.Offsets[v + 1]; ++e)
      {
        const auto& cells = topology.TriangleCells[vt.Items[e]];
        this->TriangleCellSlots[e] = { slotOf[cells[0]], slotOf[cells[1]] };
      }
      for (int32_t i = 0; i < nc; ++i)
      {
        slotOf[vc.Begin(v)[i]] = 255;
      }
    }
  });
  this->CellGradient.assign(3 * vc.Items.size(), 0.0);
  this->InverseArea.assign(topology.NumberOfPoints, 0.0);
  this->System.reset(new Solver);

  // Pattern of the lower triangle of J M^-1 J^T, column by column: column b holds b and the
  // constrained cells a > b that share a vertex with b, ascending. Two cells share a vertex
  // where they share a triangle (an interface), or where a third cell meets them: so the pairs
  // of the interfaces and those of the vertices of 3 or more cells, instead of every vertex of
  // every cell. A vertex's cells are ascending, and so are their rows: each pair is (b, a > b).
  IndexPairs candidates;
  candidates.reserve(2 * topology.Interfaces.size());
  for (const auto& cells : topology.Interfaces)
  {
    const int32_t b = this->Constraint[cells[0]], a = this->Constraint[cells[1]];
    if (a >= 0 && b >= 0)
    {
      candidates.emplace_back(b, a);
    }
  }
  for (int32_t v = 0; v < topology.NumberOfPoints; ++v)
  {
    if (vc.Size(v) < 3)
    {
      continue;
    }
    for (int32_t j = vc.Offsets[v]; j < vc.Offsets[v + 1]; ++j)
    {
      const int32_t b = this->EntryRow[j];
      for (int32_t i = j + 1; b < n && i < vc.Offsets[v + 1]; ++i)
      {
        if (this->EntryRow[i] < n)
        {
          candidates.emplace_back(b, this->EntryRow[i]);
        }
      }
    }
  }
  CSR byColumn, below;
  FillCSR(byColumn, n, candidates);
  FillDistinctRows(below, n, n, candidates.size(), [&](int32_t b, const auto& add) {
    for (const int32_t* a = byColumn.Begin(b); a != byColumn.End(b); ++a)
    {
      add(*a);
    }
  });
  Eigen::SparseMatrix<double>& m = this->System->Matrix;
  m.resize(n, n);
  std::vector<int> outer(1, 0), inner;
  inner.reserve(static_cast<size_t>(n) + below.Items.size());
  for (int32_t b = 0; b < n; ++b)
  {
    inner.push_back(b);
    inner.insert(inner.end(), below.Begin(b), below.End(b));
    outer.push_back(static_cast<int>(inner.size()));
  }
  m.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), m.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), m.innerIndexPtr());
  std::fill(m.valuePtr(), m.valuePtr() + inner.size(), 0.0);
  // The fill-reducing ordering and the factor's pattern depend on the pattern alone: found here,
  // in the set-up, so that the first step only computes the factor's values.
  this->System->Factor.analyzePattern(m);
  return static_cast<int64_t>(this->Cells.size());
}

// d V(c) / d P(v) for the cells of vertex v into g (3 per entry of VertexCells), zero along the
// held axes; returns 1 / (its vertex area, a third of the area of its triangles), 0 without any.
double CellVolumeConstraint::VertexJacobian(int32_t v, const double* triNormal,
  const double* triArea, uint8_t heldAxes, double* g) const
{
  const TissueTopology& topo = *this->Topology;
  const int32_t nc = topo.VertexCells.Size(v);
  double area = 0.0;
  std::fill(g, g + 3 * nc, 0.0);
  for (int32_t e = topo.VertexTriangles.Offsets[v]; e < topo.VertexTriangles.Offsets[v + 1]; ++e)
  {
    const int32_t t = topo.VertexTriangles.Items[e];
    const double s = triArea[t] / 3.0;
    area += s;
    const double* tn = triNormal + 3 * static_cast<int64_t>(t);
    const std::array<uint8_t, 2> slot = this->TriangleCellSlots[e];
    if (slot[0] != 255) // the normal points out of the triangle's cell 0
    {
      g[3 * slot[0]] += s * tn[0];
      g[3 * slot[0] + 1] += s * tn[1];
      g[3 * slot[0] + 2] += s * tn[2];
    }
    if (slot[1] != 255)
    {
      g[3 * slot[1]] -= s * tn[0];
      g[3 * slot[1] + 1] -= s * tn[1];
      g[3 * slot[1] + 2] -= s * tn[2];
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    if (heldAxes & (1u << a))
    {
      for (int32_t i = 0; i < nc; ++i)
      {
        g[3 * i + a] = 0.0;
      }
    }
  }
  return area > 0.0 ? 1.0 / area : 0.0;
}

CellVolumeConstraint::VertexBlocks CellVolumeConstraint::Blocks() const
{
  // At most 64 blocks, and about 2^20 partial values of each sum.
  const int64_t nv = this->Topology->NumberOfPoints;
  const int64_t n = static_cast<int64_t>(this->Cells.size());
  VertexBlocks blocks;
  blocks.Count = std::max<int64_t>(
    1, std::min<int64_t>({ 64, (nv + 1023) / 1024, (int64_t(1) << 20) / std::max<int64_t>(1, n) }));
  blocks.PerBlock = (nv + blocks.Count - 1) / blocks.Count;
  blocks.Rows = n + 1; // the constrained cells' rows, and the free cells' (EntryRow)
  return blocks;
}

void CellVolumeConstraint::SumBlocks(const double* current, const double* next,
  const double* triNormal, const double* triArea, const uint8_t* heldAxes,
  const ParallelFor& parallelFor)
{
  const VertexBlocks blocks = this->Blocks();
  this->PartialSums.resize(2 * static_cast<size_t>(blocks.Count * blocks.Rows));
  parallelFor(blocks.Count, [&](int64_t firstBlock, int64_t lastBlock) {
    for (int64_t b = firstBlock; b < lastBlock; ++b)
    {
      this->SumBlock(b, current, next, triNormal, triArea, heldAxes);
    }
  });
}

void CellVolumeConstraint::SumBlock(int64_t b, const double* current, const double* next,
  const double* triNormal, const double* triArea, const uint8_t* heldAxes)
{
  const TissueTopology& topo = *this->Topology;
  const CSR& vc = topo.VertexCells;
  const VertexBlocks blocks = this->Blocks();
  const int64_t nv = topo.NumberOfPoints;
  const int64_t rows = blocks.Rows;
  const bool refresh = triNormal != nullptr, move = next != nullptr;
  double* partialRhs = this->PartialSums.data() + 2 * b * rows;
  double* partialDiagonal = partialRhs + rows;
  if (move)
  {
    std::fill(partialRhs, partialRhs + rows, 0.0);
  }
  if (refresh)
  {
    std::fill(partialDiagonal, partialDiagonal + rows, 0.0);
  }
  for (int64_t vi = b * blocks.PerBlock; vi < std::min(nv, (b + 1) * blocks.PerBlock); ++vi)
  {
    const int32_t v = static_cast<int32_t>(vi);
    const int32_t nc = vc.Size(v);
    double* g = this->CellGradient.data() + 3 * static_cast<int64_t>(vc.Offsets[v]);
    if (refresh)
    {
      this->InverseArea[v] = this->VertexJacobian(v, triNormal, triArea, heldAxes[v], g);
    }
    double d[3] = { 0, 0, 0 };
    if (move)
    {
      const double* q = next + 3 * vi;
      const double* o = current + 3 * vi;
      d[0] = q[0] - o[0];
      d[1] = q[1] - o[1];
      d[2] = q[2] - o[2];
    }
    const int32_t* row = this->EntryRow.data() + vc.Offsets[v];
    for (int32_t i = 0; i < nc; ++i)
    {
      const double* gi = g + 3 * i;
      if (move)
      {
        partialRhs[row[i]] -= gi[0] * d[0] + gi[1] * d[1] + gi[2] * d[2];
      }
      if (refresh)
      {
        partialDiagonal[row[i]] +=
          (gi[0] * gi[0] + gi[1] * gi[1] + gi[2] * gi[2]) * this->InverseArea[v];
      }
    }
  }
}

int64_t CellVolumeConstraint::VertexBlockSize() const
{
  return this->Blocks().PerBlock;
}

int64_t CellVolumeConstraint::NumberOfVertexBlocks() const
{
  return this->Blocks().Count;
}

bool CellVolumeConstraint::HasJacobian() const
{
  return this->System && this->System->HaveJacobian && this->System->Factored;
}

void CellVolumeConstraint::SumMoves(
  int64_t block, const double* current, const double* next)
{
  // PartialSums has its size since the J held was computed (SumBlocks); blocks may be summed
  // in parallel.
  this->SumBlock(block, current, next, nullptr, nullptr, nullptr);
}

void CellVolumeConstraint::SumDiagonal()
{
  const VertexBlocks blocks = this->Blocks();
  const int32_t n = static_cast<int32_t>(this->Cells.size());
  Eigen::VectorXd& diagonal = this->System->JacobianDiagonal;
  diagonal.setZero(n);
  for (int64_t b = 0; b < blocks.Count; ++b)
  {
    const double* partialDiagonal = this->PartialSums.data() + (2 * b + 1) * blocks.Rows;
    for (int32_t r = 0; r < n; ++r)
    {
      diagonal[r] += partialDiagonal[r];
    }
  }
}

bool CellVolumeConstraint::Factorize()
{
  const TissueTopology& topo = *this->Topology;
  const CSR& vc = topo.VertexCells;
  const int32_t n = static_cast<int32_t>(this->Cells.size());
  Solver& s = *this->System;
  // J M^-1 J^T (lower triangle), each entry (a, b) summed over the vertices of a and b in
  // vertex order: one pass over the vertices, which reads J in its own order. In a vertex's
  // row of cells, a >= b follows b and ascends, as column b's pattern does.
  Eigen::SparseMatrix<double>& m = s.Matrix;
  const int* outer = m.outerIndexPtr();
  const int* inner = m.innerIndexPtr();
  double* values = m.valuePtr();
  std::fill(values, values + m.nonZeros(), 0.0);
  for (int32_t v = 0; v < topo.NumberOfPoints; ++v)
  {
    for (int32_t j = vc.Offsets[v]; j < vc.Offsets[v + 1]; ++j)
    {
      const int32_t b = this->EntryRow[j];
      if (b == n)
      {
        continue; // a free cell
      }
      const double* gj = this->CellGradient.data() + 3 * static_cast<int64_t>(j);
      int p = outer[b];
      for (int32_t i = j; i < vc.Offsets[v + 1]; ++i)
      {
        const int32_t a = this->EntryRow[i];
        if (a == n)
        {
          continue;
        }
        while (inner[p] != a)
        {
          ++p;
        }
        const double* gi = this->CellGradient.data() + 3 * static_cast<int64_t>(i);
        values[p] += (gi[0] * gj[0] + gi[1] * gj[1] + gi[2] * gj[2]) * this->InverseArea[v];
      }
    }
  }
  // A cell all of whose vertices are held has an empty row: a unit diagonal (its mu moves
  // nothing). A tiny relative ridge keeps the factorisation safe on near-dependent rows.
  for (int32_t c = 0; c < n; ++c)
  {
    double& d = m.valuePtr()[m.outerIndexPtr()[c]]; // the diagonal leads each lower column
    d = d > 0.0 ? d * (1.0 + 1e-10) : 1.0;
  }
  s.Factor.factorize(m); // reads the lower triangle; the pattern was analysed in SetTargets
  if (s.Factor.info() != Eigen::Success)
  {
    return false;
  }
  s.Factored = true;
  return true;
}

bool CellVolumeConstraint::PrepareJacobian(const double* triNormal, const double* triArea,
  const uint8_t* heldAxes, const ParallelFor& parallelFor)
{
  if (!this->System || this->Topology == nullptr)
  {
    return true;
  }
  this->SumBlocks(nullptr, nullptr, triNormal, triArea, heldAxes, parallelFor);
  this->SumDiagonal();
  if (!this->System->Factored && !this->Factorize())
  {
    return false;
  }
  this->System->HaveJacobian = true;
  return true;
}

bool CellVolumeConstraint::Project(const double* current, double* next, const double* triNormal,
  const double* triArea, const std::vector<double>& volumes, const uint8_t* heldAxes,
  double fraction, double maximumStep, bool refreshJacobian, const ParallelFor& parallelFor,
  bool movesSummed)
{
  if (!this->System || this->Topology == nullptr)
  {
    return true;
  }
  const TissueTopology& topo = *this->Topology;
  const CSR& vc = topo.VertexCells;
  const int32_t n = static_cast<int32_t>(this->Cells.size());
  Solver& s = *this->System;
  // J (Q - P) and, on a refresh, J and the diagonal of J M^-1 J^T, in one pass.
  const bool refresh = refreshJacobian || !s.HaveJacobian;
  if (refresh || !movesSummed)
  {
    this->SumBlocks(current, next, refresh ? triNormal : nullptr, triArea, heldAxes, parallelFor);
  }
  if (refresh)
  {
    this->SumDiagonal();
  }
  if (!s.Factored && !this->Factorize())
  {
    return false;
  }
  s.HaveJacobian = true;
  // Right side: -f (V - V_image) - J (Q - P), from the blocks' partial sums.
  const VertexBlocks blocks = this->Blocks();
  const int64_t rows = blocks.Rows;
  Eigen::VectorXd rhs(n);
  for (int32_t r = 0; r < n; ++r)
  {
    rhs[r] = -fraction * (volumes[this->Cells[r]] - this->Targets[r]);
  }
  for (int64_t b = 0; b < blocks.Count; ++b)
  {
    const double* partialRhs = this->PartialSums.data() + 2 * b * rows;
    for (int32_t r = 0; r < n; ++r)
    {
      rhs[r] += partialRhs[r];
    }
  }
  const Eigen::VectorXd& diagonal = s.JacobianDiagonal;
  if (s.Diagonal.size() != n)
  {
    s.Diagonal = diagonal; // the diagonal the factor was made with
  }
  // (J J^T)^-1 ~ S F^-1 S, F the first step's matrix, S = sqrt(diag F / diag J J^T): a cell that
  // grew (its J larger) gets a proportionally smaller mu instead of overshooting.
  Eigen::VectorXd scale(n);
  for (int32_t r = 0; r < n; ++r)
  {
    scale[r] = diagonal[r] > 0.0 && s.Diagonal[r] > 0.0 ? std::sqrt(s.Diagonal[r] / diagonal[r]) : 1.0;
  }
  // mu, and 0 for the free cells' row: their J is zero, and adding 0 leaves the sums' bits.
  Eigen::VectorXd mu(rows);
  mu.head(n) = scale.cwiseProduct(s.Factor.solve(scale.cwiseProduct(rhs)));
  mu[n] = 0.0;
  if (s.Factor.info() != Eigen::Success || !mu.allFinite())
  {
    return false;
  }

  // D = J^T mu.
  parallelFor(topo.NumberOfPoints, [&](int64_t begin, int64_t end) {
    for (int64_t vi = begin; vi < end; ++vi)
    {
      const int32_t v = static_cast<int32_t>(vi);
      double d[3] = { 0, 0, 0 };
      for (int32_t i = vc.Offsets[v]; i < vc.Offsets[v + 1]; ++i)
      {
        const double m = mu[this->EntryRow[i]];
        const double* g = this->CellGradient.data() + 3 * static_cast<int64_t>(i);
        d[0] += m * g[0];
        d[1] += m * g[1];
        d[2] += m * g[2];
      }
      for (int a = 0; a < 3; ++a)
      {
        // A J kept from an earlier step may lack a hold that this step adds.
        d[a] = (heldAxes[v] & (1u << a)) ? 0.0 : d[a] * this->InverseArea[v];
      }
      const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double shrink = length > maximumStep ? maximumStep / length : 1.0;
      double* q = next + 3 * vi;
      q[0] += shrink * d[0];
      q[1] += shrink * d[1];
      q[2] += shrink * d[2];
    }
  });
  return true;
}

double CellVolumeConstraint::MeanRelativeError(const std::vector<double>& volumes) const
{
  if (this->Cells.empty())
  {
    return 0.0;
  }
  double sum = 0.0;
  for (size_t r = 0; r < this->Cells.size(); ++r)
  {
    sum += std::fabs(volumes[this->Cells[r]] - this->Targets[r]) / this->Targets[r];
  }
  return sum / static_cast<double>(this->Cells.size());
}
} // namespace tissuemesh
