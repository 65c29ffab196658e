// SPDX-License-Identifier: BSD-3-Clause
// CacheArrayRanges: the ranges it stores are those VTK computes itself, so GetRange and
// GetFiniteRange give the same numbers with and without it.
#include "ArrayRanges.h"

#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkUnsignedShortArray.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace
{
// The ranges VTK computes for `values`: an array of its own over the same memory, without cache.
template <typename ArrayT>
void ExpectSameRangesAsVTK(ArrayT* cached)
{
  vtkNew<ArrayT> plain;
  plain->SetNumberOfComponents(cached->GetNumberOfComponents());
  plain->SetArray(cached->GetPointer(0), cached->GetNumberOfValues(), 1);
  const int n = cached->GetNumberOfComponents();
  for (int c = (n > 1 ? -1 : 0); c < n; ++c)
  {
    double a[2], b[2], fa[2], fb[2];
    cached->GetRange(a, c);
    plain->GetRange(b, c);
    cached->GetFiniteRange(fa, c);
    plain->GetFiniteRange(fb, c);
    EXPECT_EQ(a[0], b[0]) << "component " << c;
    EXPECT_EQ(a[1], b[1]) << "component " << c;
    EXPECT_EQ(fa[0], fb[0]) << "component " << c;
    EXPECT_EQ(fa[1], fb[1]) << "component " << c;
  }
}

// `tuples` tuples of `components` normally distributed values, the same for the same seed.
template <typename ArrayT>
void FillNormal(ArrayT* array, int components, vtkIdType tuples, double mean, double deviation,
  unsigned seed)
{
  using Value = typename ArrayT::ValueType;
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(tuples);
  std::mt19937 random(seed);
  std::normal_distribution<Value> normal(static_cast<Value>(mean), static_cast<Value>(deviation));
  for (vtkIdType i = 0; i < array->GetNumberOfValues(); ++i)
  {
    array->SetValue(i, normal(random));
  }
}
}

TEST(ArrayRanges, LabelsAreCachedAsVTKComputesThem)
{
  vtkNew<vtkUnsignedShortArray> labels;
  labels->SetNumberOfTuples(300000);
  std::mt19937 random(7);
  for (vtkIdType i = 0; i < labels->GetNumberOfTuples(); ++i)
  {
    labels->SetValue(i, static_cast<unsigned short>(3 + random() % 60000));
  }
  tissuemesh::CacheArrayRanges(labels);
  ASSERT_TRUE(labels->GetInformation()->Has(vtkAbstractArray::PER_COMPONENT()));
  ASSERT_TRUE(labels->GetInformation()->Has(vtkAbstractArray::PER_FINITE_COMPONENT()));
  ExpectSameRangesAsVTK(labels.GetPointer());
}

TEST(ArrayRanges, VectorsAndTheirNormAreCachedAsVTKComputesThem)
{
  vtkNew<vtkFloatArray> vectors;
  FillNormal(vectors.GetPointer(), 3, 200001, 0.1, 2.0, 3);
  tissuemesh::CacheArrayRanges(vectors);
  ASSERT_TRUE(vectors->GetInformation()->Has(vtkDataArray::L2_NORM_RANGE()));
  ASSERT_TRUE(vectors->GetInformation()->Has(vtkDataArray::L2_NORM_FINITE_RANGE()));
  ExpectSameRangesAsVTK(vectors.GetPointer());
  double range[2];
  vectors->GetRange(range, -1);
  EXPECT_GT(range[1], range[0]);
}

TEST(ArrayRanges, PairsAndFourTuplesAreCachedAsVTKComputesThem)
{
  // Two components (a loop of its own) and four (the general loop), in double.
  for (int components : { 2, 4 })
  {
    vtkNew<vtkDoubleArray> values;
    FillNormal(values.GetPointer(), components, 150001, 1.0, 3.0, 5);
    tissuemesh::CacheArrayRanges(values);
    ASSERT_TRUE(values->GetInformation()->Has(vtkDataArray::L2_NORM_RANGE()));
    ExpectSameRangesAsVTK(values.GetPointer());
  }
}

TEST(ArrayRanges, AFieldIsCachedAsVTKComputesIt)
{
  // One float component of both signs, as LabelGradient; large enough for several chunks.
  vtkNew<vtkFloatArray> field;
  FillNormal(field.GetPointer(), 1, 700001, -0.3, 5.0, 11);
  field->SetValue(123457, -0.0f);
  tissuemesh::CacheArrayRanges(field);
  ASSERT_TRUE(field->GetInformation()->Has(vtkAbstractArray::PER_COMPONENT()));
  ExpectSameRangesAsVTK(field.GetPointer());
}

TEST(ArrayRanges, ANaNOpeningAChunkIsNoRange)
{
  // The first value of the array (and so of its first chunk) is where the extremes start.
  vtkNew<vtkFloatArray> values;
  values->SetNumberOfTuples(200000);
  for (vtkIdType i = 0; i < values->GetNumberOfTuples(); ++i)
  {
    values->SetValue(i, static_cast<float>(i % 1000));
  }
  values->SetValue(0, std::numeric_limits<float>::quiet_NaN());
  tissuemesh::CacheArrayRanges(values);
  EXPECT_FALSE(values->GetInformation()->Has(vtkAbstractArray::PER_COMPONENT()));
  ExpectSameRangesAsVTK(values.GetPointer());
}

TEST(ArrayRanges, AChangeDiscardsTheCache)
{
  vtkNew<vtkDoubleArray> values;
  values->SetNumberOfTuples(10);
  for (vtkIdType i = 0; i < 10; ++i)
  {
    values->SetValue(i, static_cast<double>(i));
  }
  tissuemesh::CacheArrayRanges(values);
  values->SetValue(3, 100.0);
  values->Modified();
  double range[2];
  values->GetRange(range, 0);
  EXPECT_EQ(range[1], 100.0);
}

TEST(ArrayRanges, NonFiniteOrEmptyArraysAreLeftToVTK)
{
  vtkNew<vtkFloatArray> values;
  values->SetNumberOfTuples(1000);
  for (vtkIdType i = 0; i < 1000; ++i)
  {
    values->SetValue(i, static_cast<float>(i));
  }
  values->SetValue(500, std::numeric_limits<float>::quiet_NaN());
  values->SetValue(501, std::numeric_limits<float>::infinity());
  tissuemesh::CacheArrayRanges(values);
  EXPECT_FALSE(values->GetInformation()->Has(vtkAbstractArray::PER_COMPONENT()));
  ExpectSameRangesAsVTK(values.GetPointer());

  vtkNew<vtkFloatArray> empty;
  tissuemesh::CacheArrayRanges(empty);
  EXPECT_FALSE(empty->GetInformation()->Has(vtkAbstractArray::PER_COMPONENT()));
}
