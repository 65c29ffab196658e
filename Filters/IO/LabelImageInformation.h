// SPDX-License-Identifier: BSD-3-Clause
// What the label image readers announce in RequestInformation: the whole extent of an image of
// `dimensions` voxels at the origin, its spacing, and its one scalar array.
#ifndef LabelImageInformation_h
#define LabelImageInformation_h

#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkInformation.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <array>
#include <cstdint>

namespace tissuemesh
{
inline void SetLabelImageInformation(vtkInformation* outInfo,
  const std::array<int64_t, 3>& dimensions, const double spacing[3], const char* arrayName,
  int vtkType)
{
  const int extent[6] = { 0, static_cast<int>(dimensions[0] - 1), 0,
    static_cast<int>(dimensions[1] - 1), 0, static_cast<int>(dimensions[2] - 1) };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  const double origin[3] = { 0.0, 0.0, 0.0 };
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  vtkDataObject::SetActiveAttributeInfo(outInfo, vtkDataObject::FIELD_ASSOCIATION_POINTS,
    vtkDataSetAttributes::SCALARS, arrayName, vtkType, 1, -1);
}
} // namespace tissuemesh

#endif
