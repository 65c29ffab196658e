// SPDX-License-Identifier: BSD-3-Clause
#include "ComplexLineTracing.h"

#include <algorithm>

namespace tissuemesh
{
namespace complex
{
ComponentLines TraceComponent(
  const std::vector<int64_t>& comp, const std::vector<Window>& windows, ComponentSearch& search)
{
  ComponentLines result;
  const Adjacency& attachments = search.Attachments;
  std::vector<int64_t>& distance = search.Distance;
  std::vector<int64_t>& parent = search.Parent;
  std::vector<uint8_t>& blocked = search.Blocked;
  auto centreOf = [&](int64_t i) {
    return std::array<double, 3>{ windows[i].X + 0.5, windows[i].Y + 0.5, windows[i].Z + 0.5 };
  };
  auto newLine = [&](int64_t i) {
    RawLine line;
    line.Labels = { windows[i].Labels[0], windows[i].Labels[1], windows[i].Labels[2] };
    return line;
  };
  auto addWindow = [&](RawLine& line, int64_t i) {
    line.Centres.push_back(centreOf(i));
    line.OnImageBox = line.OnImageBox && windows[i].Box != 0;
  };
    std::vector<int64_t> terminals;
    for (const int64_t w : comp)
    {
      terminals.insert(terminals.end(), attachments.Targets.begin() + attachments.Offsets[w],
        attachments.Targets.begin() + attachments.Offsets[w + 1]);
    }
    std::sort(terminals.begin(), terminals.end());
    terminals.erase(std::unique(terminals.begin(), terminals.end()), terminals.end());
    int64_t used = 0;
    if (terminals.size() >= 2)
    {
      // Shortest chains from the first corner to every other one, split where they branch.
      std::map<int64_t, int64_t> reached;
      search.Run(terminals[0], -1, comp, reached);
      std::map<int64_t, int64_t> children; // window -> corners and windows hanging below it
      std::vector<int64_t> tips;
      for (const auto& r : reached)
      {
        ++children[r.second];
        tips.push_back(r.first);
      }
      // Each window's edge up the search tree is counted once.
      std::vector<int64_t> counted;
      for (const auto& r : reached)
      {
        for (int64_t w = r.second; w >= 0 && !blocked[w];)
        {
          blocked[w] = 1; // marks "counted" (reset with the component)
          counted.push_back(w);
          const int64_t up = parent[w];
          if (up >= 0)
          {
            ++children[up];
          }
          w = up;
        }
      }
      for (const int64_t w : counted)
      {
        blocked[w] = 0;
      }
      // A branch window becomes a node of 3 labels.
      std::map<int64_t, int64_t> branchCorner;
      for (const auto& c : children)
      {
        if (c.second >= 2)
        {
          const int64_t corner = -static_cast<int64_t>(result.Branches.size()) - 2;
          ComplexCorner cc;
          cc.Position = centreOf(c.first);
          cc.Labels.assign(windows[c.first].Labels, windows[c.first].Labels + 3);
          cc.Windows = 1;
          cc.OnImageBox = windows[c.first].Box != 0;
          result.Branches.push_back(cc);
          branchCorner[c.first] = corner;
        }
      }
      auto walk = [&](int64_t fromCorner, int64_t w) {
        RawLine line = newLine(w);
        line.First = fromCorner;
        while (true)
        {
          auto b = branchCorner.find(w);
          if (b != branchCorner.end())
          {
            line.Last = b->second;
            break;
          }
          addWindow(line, w);
          ++used;
          const int64_t up = parent[w];
          if (up < 0)
          {
            line.Last = -up - 2;
            break;
          }
          w = up;
        }
        result.Lines.push_back(line);
      };
      for (const auto& r : reached)
      {
        walk(r.first, r.second);
      }
      for (const auto& b : branchCorner)
      {
        const int64_t up = parent[b.first];
        if (up >= 0)
        {
          walk(b.second, up);
        }
        else
        {
          RawLine line = newLine(b.first);
          line.First = b.second;
          line.Last = -up - 2;
          result.Lines.push_back(line);
        }
      }
      used += static_cast<int64_t>(branchCorner.size());
    }
    else
    {
      // A loop through one corner, or a ring without any.
      const int64_t corner = terminals.empty() ? -1 : terminals[0];
      std::map<int64_t, int64_t> reached;
      const std::vector<int64_t> order = search.Run(corner, corner < 0 ? comp[0] : -1, comp, reached);
      bool made = false;
      if (!order.empty())
      {
        int64_t far = order[0];
        for (const int64_t w : order)
        {
          if (distance[w] > distance[far] || (distance[w] == distance[far] && w < far))
          {
            far = w;
          }
        }
        std::vector<int64_t> path1; // from `far` back to the start
        for (int64_t w = far; w >= 0; w = parent[w])
        {
          path1.push_back(w);
        }
        search.Reset(comp);
        for (size_t k = 1; k < path1.size(); ++k)
        {
          blocked[path1[k]] = 1;
        }
        const int64_t startWindow = corner < 0 ? path1.back() : -1;
        if (startWindow >= 0)
        {
          blocked[startWindow] = 0;
          // The second chain must leave the start by another neighbour than the first one.
          if (path1.size() >= 2)
          {
            blocked[path1[path1.size() - 2]] = 1;
          }
        }
        std::map<int64_t, int64_t> unused;
        search.Run(corner, startWindow, comp, unused);
        if (distance[far] >= 0 && path1.size() >= 2 && far != startWindow)
        {
          std::vector<int64_t> path2;
          for (int64_t w = far; w >= 0; w = parent[w])
          {
            path2.push_back(w);
          }
          // start ... far (path2 reversed, without far), far ... start (path1).
          RawLine line = newLine(far);
          line.Closed = true;
          line.First = line.Last = corner;
          std::vector<int64_t> chain(path2.rbegin(), path2.rend());
          chain.insert(chain.end(), path1.begin() + 1, path1.end());
          if (corner < 0)
          {
            chain.pop_back(); // the start window is both ends: once here, repeated as the end
          }
          for (const int64_t w : chain)
          {
            addWindow(line, w);
          }
          used += static_cast<int64_t>(chain.size());
          result.Lines.push_back(line);
          made = true;
        }
      }
      if (!made)
      {
        result.Dropped = true;
      }
    }
    result.Unused = static_cast<int64_t>(comp.size()) - used;
    search.Reset(comp);
  return result;
}
} // namespace complex
} // namespace tissuemesh
