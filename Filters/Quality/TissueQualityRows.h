// SPDX-License-Identifier: BSD-3-Clause
// What the groups of rows of TissueQuality share: the context of one scoring and the helpers that
// fill a row. Private to TissueQuality.cxx and TissueQualityImageRows.cxx.
#ifndef TissueQualityRows_h
#define TissueQualityRows_h

#include "QualityCriteria.h"
#include "TissueQuality.h"
#include "TissueTopology.h"

#include <array>
#include <chrono>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace tissuemesh
{
namespace quality
{
namespace rows
{
const double NaN = std::numeric_limits<double>::quiet_NaN();
constexpr double Pi = 3.14159265358979323846;

inline double Now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline void Set(Criterion& row, const Score& s, const std::string& whyNot)
{
  row.Value = s.Value;
  row.Count = s.Count;
  row.Computed = s.Count > 0;
  if (!row.Computed && row.Note.empty())
  {
    row.Note = whyNot;
  }
}

inline void NotComputed(Criterion& row, const std::string& why)
{
  row.Value = NaN;
  row.Count = 0;
  row.Computed = false;
  row.Note = why;
}

inline void AddNote(Criterion& row, const std::string& note)
{
  row.Note += (row.Note.empty() ? "" : "; ") + note;
}

/// Labels as a short list for messages: "3, 17, 42 and 5 more".
std::string LabelList(const std::vector<int64_t>& labels);

// What every group of rows shares.
struct Context
{
  const QualityInput& In;
  const StageCallbacks& Callbacks;
  QualityReport& Out;
  TissueTopology Topology;
  bool HaveLabels = false;
  std::string LabelProblem;
  std::vector<int32_t> Cells; // compact indices of the real cells (exterior and 0 excluded)
  std::array<double, 6> MeshBounds{ { 1, -1, 1, -1, 1, -1 } };
  double Clock = Now();

  void Charge(int row)
  {
    const double now = Now();
    (row < 0 ? this->Out.PreparationSeconds : this->Out.Seconds[row]) += now - this->Clock;
    this->Clock = now;
  }
  void Progress(const char* text, double fraction) const
  {
    if (this->Callbacks.Progress)
    {
      this->Callbacks.Progress(fraction, text);
    }
  }
  bool Aborted()
  {
    this->Out.Aborted = this->Out.Aborted || (this->Callbacks.Abort && this->Callbacks.Abort());
    return this->Out.Aborted;
  }
  bool Overlaps(const double b[6]) const
  {
    for (int i = 0; i < 3; ++i)
    {
      if (b[2 * i] > this->MeshBounds[2 * i + 1] || b[2 * i + 1] < this->MeshBounds[2 * i])
      {
        return false;
      }
    }
    return true;
  }
  bool ImageUsable() const { return this->In.HaveImage && this->In.ImageProblem.empty(); }
};

/// The rows that need the label image (Region consistency, Coverage, Dice, the box notes and the
/// image references); TissueQualityImageRows.cxx.
void ImageRows(Context& x);

} // namespace rows
} // namespace quality
} // namespace tissuemesh

#endif
