// SPDX-License-Identifier: BSD-3-Clause
#include "JunctionLinesPolyData.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>

namespace tissuemesh
{
namespace gradient
{
void JunctionLinesToPolyData(
  const ImageCellComplex& complex, const double spacing[3], vtkImageData* grid, vtkPolyData* out)
{
  int ext[6];
  grid->GetExtent(ext);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  auto add = [&](const std::array<double, 3>& p) {
    double xyz[3];
    grid->TransformContinuousIndexToPhysicalPoint(
      p[0] / spacing[0] + ext[0], p[1] / spacing[1] + ext[2], p[2] / spacing[2] + ext[4], xyz);
    return points->InsertNextPoint(xyz);
  };
  const vtkIdType cells = static_cast<vtkIdType>(complex.Corners.size() + complex.Lines.size());
  vtkNew<vtkTypeInt64Array> labels;
  labels->SetName("JunctionLabels");
  labels->SetNumberOfComponents(3);
  labels->SetNumberOfTuples(cells);
  vtkNew<vtkIntArray> kind;
  kind->SetName("JunctionKind");
  kind->SetNumberOfTuples(cells);
  vtkNew<vtkIntArray> count;
  count->SetName("LabelCount");
  count->SetNumberOfTuples(cells);
  vtkNew<vtkUnsignedCharArray> onBox;
  onBox->SetName("OnImageBox");
  onBox->SetNumberOfTuples(cells);
  vtkNew<vtkUnsignedCharArray> closed;
  closed->SetName("Closed");
  closed->SetNumberOfTuples(cells);
  vtkNew<vtkFloatArray> deviation;
  deviation->SetName("Deviation");
  deviation->SetNumberOfTuples(cells);

  vtkNew<vtkCellArray> verts;
  vtkIdType cell = 0;
  for (const ComplexCorner& corner : complex.Corners)
  {
    const vtkIdType id = add(corner.Position);
    verts->InsertNextCell(1, &id);
    for (int k = 0; k < 3; ++k)
    {
      labels->SetTypedComponent(cell, k, corner.Labels[std::min<size_t>(k, corner.Labels.size() - 1)]);
    }
    kind->SetValue(cell, 2);
    count->SetValue(cell, static_cast<int>(corner.Labels.size()));
    onBox->SetValue(cell, corner.OnImageBox);
    closed->SetValue(cell, 0);
    deviation->SetValue(cell, 0.0f);
    ++cell;
  }
  vtkNew<vtkCellArray> lines;
  std::vector<vtkIdType> ids;
  for (const ComplexLine& line : complex.Lines)
  {
    const size_t n = line.Points.size();
    ids.resize(n);
    for (size_t k = 0; k < n; ++k)
    {
      if (k == 0 && line.First >= 0)
      {
        ids[k] = line.First;
      }
      else if (k + 1 == n && line.Last >= 0)
      {
        ids[k] = line.Last;
      }
      else if (k + 1 == n && line.Closed)
      {
        ids[k] = ids[0];
      }
      else
      {
        ids[k] = add(line.Points[k]);
      }
    }
    lines->InsertNextCell(static_cast<vtkIdType>(n), ids.data());
    for (int k = 0; k < 3; ++k)
    {
      labels->SetTypedComponent(cell, k, line.Labels[k]);
    }
    const bool crease = line.Kind == ComplexLineKind::BoxCrease;
    kind->SetValue(cell, crease ? 1 : 0);
    count->SetValue(cell, crease ? 2 : 3);
    onBox->SetValue(cell, line.OnImageBox || crease);
    closed->SetValue(cell, line.Closed);
    deviation->SetValue(cell, static_cast<float>(line.MaximumDeviation));
    ++cell;
  }
  out->SetPoints(points);
  out->SetVerts(verts);
  out->SetLines(lines);
  for (vtkDataArray* array : { static_cast<vtkDataArray*>(labels), static_cast<vtkDataArray*>(kind),
         static_cast<vtkDataArray*>(count), static_cast<vtkDataArray*>(onBox),
         static_cast<vtkDataArray*>(closed), static_cast<vtkDataArray*>(deviation) })
  {
    out->GetCellData()->AddArray(array);
  }
  vtkNew<vtkTypeInt64Array> violations;
  violations->SetName("JunctionViolations");
  violations->SetNumberOfComponents(2);
  for (const ComplexViolation& v : complex.Violations)
  {
    const vtkTypeInt64 pair[2] = { v.LineA, v.LineB };
    violations->InsertNextTypedTuple(pair);
  }
  out->GetFieldData()->AddArray(violations);
}
}
}
