// SPDX-License-Identifier: BSD-3-Clause
// LabelGradientFilter on bad input: a clear error (ErrorEvent), no output, no crash.
#include "LabelGradientFilter.h"

#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkShortArray.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace
{
class ErrorCatcher : public vtkCommand
{
public:
  static ErrorCatcher* New() { return new ErrorCatcher; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    ++this->Count;
    this->Message = data ? static_cast<const char*>(data) : "";
  }
  int Count = 0;
  std::string Message;
};

vtkSmartPointer<vtkImageData> Image(int nx, int ny, int nz, vtkDataArray* scalars)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(nx, ny, nz);
  if (scalars)
  {
    scalars->SetNumberOfTuples(vtkIdType(nx) * ny * nz);
    for (vtkIdType i = 0; i < scalars->GetNumberOfTuples(); ++i)
    {
      for (int c = 0; c < scalars->GetNumberOfComponents(); ++c)
      {
        scalars->SetComponent(i, c, 2 + (i % nx >= nx / 2));
      }
    }
    image->GetPointData()->SetScalars(scalars);
  }
  return image;
}

// Runs the filter, expects exactly one error whose message contains `expected`, and no arrays.
void ExpectError(vtkImageData* image, double radius, const std::string& expected)
{
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(image);
  filter->SetRadius(radius);
  vtkNew<ErrorCatcher> errors;
  filter->AddObserver(vtkCommand::ErrorEvent, errors);
  filter->Update();
  EXPECT_EQ(errors->Count, 1) << expected;
  EXPECT_NE(errors->Message.find(expected), std::string::npos)
    << "message: " << errors->Message << "\nexpected to contain: " << expected;
  EXPECT_EQ(filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradient"), nullptr);
  EXPECT_EQ(filter->GetCornersOutput()->GetNumberOfPoints(), 0);
}
} // namespace

TEST(LabelGradientInput, NonIntegerScalars)
{
  vtkNew<vtkFloatArray> f;
  ExpectError(Image(6, 6, 6, f), 1.5, "integer labels");
  vtkNew<vtkDoubleArray> d;
  ExpectError(Image(6, 6, 6, d), 1.5, "double");
}

TEST(LabelGradientInput, NoScalars)
{
  ExpectError(Image(6, 6, 6, nullptr), 1.5, "no label array");
}

TEST(LabelGradientInput, MultiComponentScalars)
{
  vtkNew<vtkShortArray> s;
  s->SetNumberOfComponents(3);
  ExpectError(Image(6, 6, 6, s), 1.5, "3 components");
}

TEST(LabelGradientInput, TwoDimensionalImage)
{
  vtkNew<vtkShortArray> s;
  ExpectError(Image(10, 10, 1, s), 1.5, "3-D image");
  vtkNew<vtkShortArray> t;
  ExpectError(Image(1, 10, 10, t), 1.5, "3-D image");
}

TEST(LabelGradientInput, EmptyExtent)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetExtent(0, -1, 0, -1, 0, -1);
  vtkNew<vtkShortArray> s;
  image->GetPointData()->SetScalars(s);
  ExpectError(image, 1.5, "empty");
  // A never-filled image is empty too.
  auto blank = vtkSmartPointer<vtkImageData>::New();
  ExpectError(blank, 1.5, "empty");
}

TEST(LabelGradientInput, BadRadius)
{
  for (double radius : { 0.0, -1.0, std::numeric_limits<double>::quiet_NaN() })
  {
    vtkNew<vtkShortArray> s;
    ExpectError(Image(8, 8, 8, s), radius, "must be > 0");
  }
  vtkNew<vtkShortArray> s;
  ExpectError(Image(60, 60, 60, s), 50.5, "at most 50");
  vtkNew<vtkShortArray> t;
  ExpectError(Image(20, 20, 5, t), 6.0, "larger than the image");
}

TEST(LabelGradientInput, ZeroSpacing)
{
  vtkNew<vtkShortArray> s;
  auto image = Image(8, 8, 8, s);
  image->SetSpacing(1, 0, 1);
  ExpectError(image, 1.5, "spacing");
}

TEST(LabelGradientInput, EveryIntegerTypeRuns)
{
  // Signed, unsigned, 8 to 64 bits, and a non-zero-based extent: no error, two corners-free
  // halves, the same field whatever the type.
  vtkNew<vtkUnsignedCharArray> u8;
  vtkNew<vtkShortArray> i16;
  vtkNew<vtkIntArray> i32;
  vtkNew<vtkTypeInt64Array> i64;
  vtkDataArray* arrays[4] = { u8, i16, i32, i64 };
  std::vector<float> first;
  for (vtkDataArray* array : arrays)
  {
    auto image = Image(9, 6, 5, array);
    image->SetExtent(3, 11, -2, 3, 10, 14);
    vtkNew<LabelGradientFilter> filter;
    filter->SetInputData(image);
    vtkNew<ErrorCatcher> errors;
    filter->AddObserver(vtkCommand::ErrorEvent, errors);
    filter->Update();
    EXPECT_EQ(errors->Count, 0) << array->GetClassName() << ": " << errors->Message;
    auto* field = vtkFloatArray::SafeDownCast(
      filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradient"));
    ASSERT_NE(field, nullptr) << array->GetClassName();
    int ext[6];
    filter->GetGradientOutput()->GetExtent(ext);
    EXPECT_EQ(ext[0], 3);
    EXPECT_EQ(ext[5], 14);
    std::vector<float> values(field->GetPointer(0), field->GetPointer(0) + field->GetNumberOfTuples());
    if (first.empty())
    {
      first = values;
    }
    EXPECT_EQ(values, first) << array->GetClassName();
  }
}

TEST(LabelGradientInput, MissingNamedArray)
{
  vtkNew<vtkShortArray> s;
  s->SetName("labels");
  auto image = Image(8, 8, 8, s);
  vtkNew<LabelGradientFilter> filter;
  filter->SetInputData(image);
  filter->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "nope");
  vtkNew<ErrorCatcher> errors;
  filter->AddObserver(vtkCommand::ErrorEvent, errors);
  filter->Update();
  EXPECT_EQ(errors->Count, 1);
  EXPECT_NE(errors->Message.find("no point array named 'nope'"), std::string::npos) << errors->Message;
  // The right name works; an empty name falls back to the point scalars.
  for (const char* name : { "labels", "" })
  {
    filter->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, name);
    errors->Count = 0;
    filter->Update();
    EXPECT_EQ(errors->Count, 0) << "'" << name << "': " << errors->Message;
    EXPECT_NE(filter->GetGradientOutput()->GetPointData()->GetArray("LabelGradient"), nullptr);
  }
}
