// SPDX-License-Identifier: BSD-3-Clause
#include "JunctionFeatures.h"

#include <algorithm>
#include <sstream>

namespace tissuemesh
{
namespace detail
{

bool ExtractJunctionFeatures(const CompactImage& image, const ImageCellComplexParameters& base,
  const ImageCellComplexCallbacks& callbacks, JunctionFeatureSet& features, std::string& error)
{
  ImageCellComplexParameters parameters = base;
  parameters.PadWithExterior = false; // the compact image is padded already
  parameters.Spacing = image.Spacing;
  parameters.Origin = image.Origin;
  ImageCellComplex complex;
  bool ok = false;
  if (image.Wide())
  {
    LabelImageView<int32_t> view;
    view.Values = image.Data32.get();
    view.Dims = image.Dimensions;
    view.Background = 0;
    ok = ExtractImageCellComplex(view, parameters, complex, error, callbacks);
  }
  else
  {
    LabelImageView<uint16_t> view;
    view.Values = image.Data16.get();
    view.Dims = image.Dimensions;
    view.Background = 0;
    ok = ExtractImageCellComplex(view, parameters, complex, error, callbacks);
  }
  if (!ok)
  {
    return false;
  }
  std::vector<char> invalid(complex.Lines.size(), 0);
  for (const ComplexViolation& v : complex.Violations)
  {
    for (const int64_t line : { v.LineA, v.LineB })
    {
      if (line >= 0 && static_cast<size_t>(line) < invalid.size())
      {
        invalid[static_cast<size_t>(line)] = 1;
      }
    }
  }
  features = JunctionFeatureSet();
  features.Corners = static_cast<int64_t>(complex.Corners.size());
  features.Statistics = complex.Statistics;
  features.Warnings = complex.Warnings;
  for (size_t l = 0; l < complex.Lines.size(); ++l)
  {
    const ComplexLine& line = complex.Lines[l];
    if (invalid[l])
    {
      ++features.InvalidLines;
      continue;
    }
    if (line.Points.size() < 2)
    {
      continue;
    }
    features.Lines.push_back(line.Points);
    features.Labels.push_back({ static_cast<int32_t>(line.Labels[0]),
      static_cast<int32_t>(line.Labels[1]), static_cast<int32_t>(line.Labels[2]) });
  }
  if (features.InvalidLines > 0)
  {
    std::ostringstream s;
    s << features.InvalidLines << " junction line(s) come closer than "
      << parameters.ValidityDistance
      << " voxel to another line away from their ends and are not protected";
    features.Warnings.push_back(s.str());
  }
  return true;
}

} // namespace detail
} // namespace tissuemesh
