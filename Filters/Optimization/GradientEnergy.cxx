// SPDX-License-Identifier: BSD-3-Clause
#include "GradientEnergy.h"

namespace tissuemesh
{
bool LabelGradientField::Set(const float* values, const int dims[3], const double origin[3],
  const double spacing[3], double unit)
{
  this->Values = nullptr;
  if (values == nullptr || !(unit > 0.0))
  {
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (dims[a] < 1 || !(spacing[a] > 0.0))
    {
      return false;
    }
    this->Dims[a] = dims[a];
    this->Scale[a] = unit / spacing[a];
    this->Offset[a] = -origin[a] / spacing[a];
  }
  this->Strides[0] = 1;
  this->Strides[1] = dims[0];
  this->Strides[2] = static_cast<int64_t>(dims[0]) * dims[1];
  this->Values = values;
  return true;
}

bool LabelGradientField::Contains(const Vec3& q, double margin) const
{
  const double p[3] = { q.X, q.Y, q.Z };
  for (int a = 0; a < 3; ++a)
  {
    const double u = this->Scale[a] * p[a] + this->Offset[a];
    if (!(u >= -margin && u <= this->Dims[a] - 1 + margin))
    {
      return false;
    }
  }
  return true;
}
} // namespace tissuemesh
