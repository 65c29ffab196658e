// SPDX-License-Identifier: BSD-3-Clause
// INRImageReader and INRImageWriter: every value type and byte order round trip, the pipeline
// information before reading, the real meristem files against their .mha copies, and one clear
// error with an empty output for every kind of broken file.
#include "INRFormat.h"
#include "INRImageReader.h"
#include "INRImageWriter.h"
#include "TissueMeshTesting.h"

#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
// Counts the error and warning events of an algorithm (and keeps them off the terminal).
class EventCounter : public vtkCommand
{
public:
  static EventCounter* New() { return new EventCounter; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    const std::string text = data ? static_cast<const char*>(data) : "";
    if (event == vtkCommand::ErrorEvent)
    {
      this->Errors.push_back(text);
    }
    else
    {
      this->Warnings.push_back(text);
    }
  }
  void Watch(vtkObject* object)
  {
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
  }
  std::vector<std::string> Errors;
  std::vector<std::string> Warnings;
};

// A folder of its own for the files a test writes, removed at the end.
class TempFolder
{
public:
  TempFolder()
  {
    this->Path = fs::path(::testing::TempDir()) /
      ("tissuemesh-inr-" + std::to_string(::getpid()) + "-" +
        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(this->Path);
  }
  ~TempFolder()
  {
    std::error_code ec;
    fs::remove_all(this->Path, ec);
  }
  std::string File(const std::string& name) const { return (this->Path / name).string(); }

private:
  fs::path Path;
};

std::vector<unsigned char> ReadBytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>(
    (std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::vector<unsigned char>& bytes)
{
  std::ofstream out(path, std::ios::binary);
  out.write(
    reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Values that exercise every byte: extremes, zero, and a pseudo-random fill.
template<typename T>
void Fill(vtkDataArray* array, vtkIdType n)
{
  std::mt19937_64 random(12345);
  auto* p = static_cast<T*>(array->GetVoidPointer(0));
  for (vtkIdType i = 0; i < n; ++i)
  {
    T v;
    if (i == 0)
    {
      v = std::numeric_limits<T>::lowest();
    }
    else if (i == 1)
    {
      v = std::numeric_limits<T>::max();
    }
    else if (i == 2)
    {
      v = T(0);
    }
    else
    {
      const std::uint64_t bits = random();
      std::memcpy(&v, &bits, sizeof(T)); // any bit pattern, NaNs included for floats
    }
    p[i] = v;
  }
}

vtkSmartPointer<vtkImageData> MakeImage(int type, const int dims[3], const double spacing[3])
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(dims[0], dims[1], dims[2]);
  image->SetSpacing(spacing[0], spacing[1], spacing[2]);
  vtkSmartPointer<vtkDataArray> array;
  array.TakeReference(vtkDataArray::CreateDataArray(type));
  array->SetName("Labels");
  array->SetNumberOfTuples(image->GetNumberOfPoints());
  switch (type)
  {
    vtkTemplateMacro(Fill<VTK_TT>(array, image->GetNumberOfPoints()));
  }
  image->GetPointData()->SetScalars(array);
  return image;
}

// What a reader of this file gives, with its error and warning events.
struct ReadResult
{
  vtkSmartPointer<vtkImageData> Image;
  std::vector<std::string> Errors;
  std::vector<std::string> Warnings;
  unsigned long ErrorCode = 0;
};

ReadResult ReadINR(const std::string& path)
{
  vtkNew<INRImageReader> reader;
  vtkNew<EventCounter> events;
  events->Watch(reader);
  reader->SetFileName(path.c_str());
  reader->Update();
  ReadResult result;
  result.Image = reader->GetOutput();
  result.Errors = events->Errors;
  result.Warnings = events->Warnings;
  result.ErrorCode = reader->GetErrorCode();
  return result;
}

bool SameBits(vtkDataArray* a, vtkDataArray* b)
{
  if (!a || !b || a->GetDataType() != b->GetDataType() ||
    a->GetNumberOfValues() != b->GetNumberOfValues())
  {
    return false;
  }
  const std::size_t bytes = static_cast<std::size_t>(a->GetNumberOfValues()) *
    static_cast<std::size_t>(a->GetDataTypeSize());
  return std::memcmp(a->GetVoidPointer(0), b->GetVoidPointer(0), bytes) == 0;
}

std::size_t DistinctValues(vtkDataArray* a)
{
  std::set<double> values;
  for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i)
  {
    values.insert(a->GetComponent(i, 0));
  }
  return values.size();
}

// The type the reader gives for a written type (INR knows sizes, not C++ spellings).
int CanonicalType(int type)
{
  const int size = vtkDataArray::GetDataTypeSize(type);
  const bool isFloat = type == VTK_FLOAT || type == VTK_DOUBLE;
  const bool isSigned = type == VTK_SIGNED_CHAR || type == VTK_SHORT || type == VTK_INT ||
    type == VTK_LONG || type == VTK_LONG_LONG || type == VTK_ID_TYPE ||
    (type == VTK_CHAR && std::numeric_limits<char>::is_signed);
  if (isFloat)
  {
    return type;
  }
  switch (size)
  {
    case 1:
      return isSigned ? VTK_SIGNED_CHAR : VTK_UNSIGNED_CHAR;
    case 2:
      return isSigned ? VTK_SHORT : VTK_UNSIGNED_SHORT;
    case 4:
      return isSigned ? VTK_INT : VTK_UNSIGNED_INT;
    default:
      return isSigned ? VTK_LONG_LONG : VTK_UNSIGNED_LONG_LONG;
  }
}
} // namespace

TEST(INRImageIO, EveryTypeAndByteOrderRoundTrips)
{
  TempFolder folder;
  const int types[] = { VTK_CHAR, VTK_SIGNED_CHAR, VTK_UNSIGNED_CHAR, VTK_SHORT, VTK_UNSIGNED_SHORT,
    VTK_INT, VTK_UNSIGNED_INT, VTK_LONG, VTK_UNSIGNED_LONG, VTK_LONG_LONG, VTK_UNSIGNED_LONG_LONG,
    VTK_ID_TYPE, VTK_FLOAT, VTK_DOUBLE };
  const int dims[3] = { 5, 4, 3 };
  const double spacing[3] = { 0.2, 0.35, 1.0 / 3.0 };
  for (int type : types)
  {
    vtkSmartPointer<vtkImageData> image = MakeImage(type, dims, spacing);
    for (int order : { INRImageWriter::LittleEndian, INRImageWriter::BigEndian })
    {
      for (const char* extension : { ".inr", ".inr.gz" })
      {
        const std::string what = std::string(vtkImageScalarTypeNameMacro(type)) +
          (order == INRImageWriter::BigEndian ? " big-endian " : " little-endian ") + extension;
        const std::string path = folder.File(std::string("image") + extension);
        vtkNew<INRImageWriter> writer;
        vtkNew<EventCounter> writeEvents;
        writeEvents->Watch(writer);
        writer->SetInputData(image);
        writer->SetFileName(path.c_str());
        writer->SetByteOrder(order);
        ASSERT_EQ(writer->Write(), 1) << what;
        EXPECT_TRUE(writeEvents->Errors.empty()) << what;

        const std::vector<unsigned char> file = ReadBytes(path);
        ASSERT_GE(file.size(), 20u) << what;
        EXPECT_EQ(
          tissuemesh::inr::IsGzip(file.data(), file.size()), std::string(extension) == ".inr.gz")
          << what;

        ReadResult result = ReadINR(path);
        ASSERT_TRUE(result.Errors.empty()) << what << ": " << result.Errors.front();
        EXPECT_EQ(result.ErrorCode, 0u) << what;
        EXPECT_TRUE(result.Warnings.empty()) << what;
        vtkImageData* back = result.Image;
        int backDims[3];
        back->GetDimensions(backDims);
        EXPECT_EQ(backDims[0], dims[0]);
        EXPECT_EQ(backDims[1], dims[1]);
        EXPECT_EQ(backDims[2], dims[2]);
        double backSpacing[3];
        back->GetSpacing(backSpacing);
        for (int axis = 0; axis < 3; ++axis)
        {
          EXPECT_EQ(backSpacing[axis], spacing[axis]) << what; // exactly
        }
        vtkDataArray* scalars = back->GetPointData()->GetScalars();
        ASSERT_NE(scalars, nullptr) << what;
        EXPECT_STREQ(scalars->GetName(), "ImageScalars");
        EXPECT_EQ(scalars->GetDataType(), CanonicalType(type)) << what;
        EXPECT_EQ(scalars->GetDataTypeSize(), vtkDataArray::GetDataTypeSize(type));
        const std::size_t bytes = static_cast<std::size_t>(image->GetNumberOfPoints()) *
          static_cast<std::size_t>(scalars->GetDataTypeSize());
        EXPECT_EQ(std::memcmp(scalars->GetVoidPointer(0),
                    image->GetPointData()->GetScalars()->GetVoidPointer(0), bytes),
          0)
          << what;

        // The plain file really holds the chosen byte order: the first value (the type's
        // lowest) starts with its most significant byte only in big-endian files.
        if (std::string(extension) == ".inr" && scalars->GetDataTypeSize() > 1)
        {
          const std::string header(file.begin(), file.begin() + 256);
          EXPECT_NE(header.find(order == INRImageWriter::BigEndian ? "CPU=sun" : "CPU=decm"),
            std::string::npos);
          const auto* native = static_cast<const unsigned char*>(
            image->GetPointData()->GetScalars()->GetVoidPointer(0));
          const int n = scalars->GetDataTypeSize();
          for (int k = 0; k < n; ++k)
          {
            const bool swap =
              (order == INRImageWriter::BigEndian) == tissuemesh::inr::IsLittleEndianMachine();
            EXPECT_EQ(file[256 + k], native[swap ? n - 1 - k : k]) << what << " byte " << k;
          }
        }
      }
    }
  }
}

TEST(INRImageIO, InformationBeforeReading)
{
  TempFolder folder;
  const int dims[3] = { 7, 6, 5 };
  const double spacing[3] = { 0.25, 0.5, 2.0 };
  vtkSmartPointer<vtkImageData> image = MakeImage(VTK_SHORT, dims, spacing);
  const std::string path = folder.File("info.inr.gz");
  vtkNew<INRImageWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(path.c_str());
  ASSERT_EQ(writer->Write(), 1);

  vtkNew<INRImageReader> reader;
  EXPECT_EQ(reader->CanReadFile(path.c_str()), 1);
  EXPECT_EQ(reader->CanReadFile((path + ".missing").c_str()), 0);
  reader->SetFileName(path.c_str());
  reader->UpdateInformation();
  vtkInformation* info = reader->GetOutputInformation(0);
  int extent[6];
  info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent);
  EXPECT_EQ(extent[1], 6);
  EXPECT_EQ(extent[3], 5);
  EXPECT_EQ(extent[5], 4);
  double s[3];
  info->Get(vtkDataObject::SPACING(), s);
  EXPECT_EQ(s[0], 0.25);
  EXPECT_EQ(s[2], 2.0);
  vtkInformation* scalarInfo = vtkDataObject::GetActiveFieldInformation(
    info, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
  ASSERT_NE(scalarInfo, nullptr);
  EXPECT_EQ(scalarInfo->Get(vtkDataObject::FIELD_ARRAY_TYPE()), VTK_SHORT);
  EXPECT_STREQ(scalarInfo->Get(vtkDataObject::FIELD_NAME()), "ImageScalars");
  EXPECT_EQ(scalarInfo->Get(vtkDataObject::FIELD_NUMBER_OF_COMPONENTS()), 1);
  // Nothing read yet.
  EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 0);
}

TEST(INRImageIO, RealCropMatchesMetaImage)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(inrPath, "sam-crop-114cells.inr.gz");
  vtkSmartPointer<vtkImageData> mha = tissuemesh::testing::ReadSharedImage("sam-crop-114cells.mha");
  ASSERT_NE(mha, nullptr);

  const auto start = std::chrono::steady_clock::now();
  ReadResult result = ReadINR(inrPath);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "[ timing ] reading sam-crop-114cells.inr.gz took " << seconds << " s\n";
  ASSERT_TRUE(result.Errors.empty()) << result.Errors.front();
  int dims[3];
  result.Image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 160);
  EXPECT_EQ(dims[1], 160);
  EXPECT_EQ(dims[2], 120);
  vtkDataArray* scalars = result.Image->GetPointData()->GetScalars();
  ASSERT_NE(scalars, nullptr);
  EXPECT_EQ(scalars->GetDataType(), VTK_UNSIGNED_SHORT);
  EXPECT_EQ(DistinctValues(scalars), 115u);
  EXPECT_TRUE(SameBits(scalars, mha->GetPointData()->GetScalars()));
  double spacing[3];
  result.Image->GetSpacing(spacing);
  EXPECT_EQ(spacing[0], 1.0);
  EXPECT_EQ(spacing[1], 1.0);
  EXPECT_EQ(spacing[2], 1.0);

  // Through the writer and back, compressed and plain; the plain file is the original header
  // and voxels byte for byte.
  TempFolder folder;
  for (const char* name : { "crop.inr.gz", "crop.inr" })
  {
    const std::string path = folder.File(name);
    vtkNew<INRImageWriter> writer;
    writer->SetInputData(result.Image);
    writer->SetFileName(path.c_str());
    ASSERT_EQ(writer->Write(), 1) << name;
    ReadResult back = ReadINR(path);
    ASSERT_TRUE(back.Errors.empty()) << name;
    EXPECT_TRUE(SameBits(back.Image->GetPointData()->GetScalars(), scalars)) << name;
  }
  const std::vector<unsigned char> plain = ReadBytes(folder.File("crop.inr"));
  ASSERT_EQ(plain.size(), 256u + 160u * 160u * 120u * 2u);
  const std::string header(plain.begin(), plain.begin() + 256);
  EXPECT_EQ(header.rfind("#INRIMAGE-4#{\nXDIM=160\nYDIM=160\nZDIM=120\nVDIM=1\n"
                         "TYPE=unsigned fixed\nPIXSIZE=16 bits\nCPU=decm\n"
                         "VX=1.000000\nVY=1.000000\nVZ=1.000000\n\n",
              0),
    0u);
  EXPECT_EQ(std::memcmp(plain.data() + 256, mha->GetPointData()->GetScalars()->GetVoidPointer(0),
              plain.size() - 256),
    0);
}

TEST(INRImageIO, RealWholeMeristemMatchesMetaImage)
{
  TISSUEMESH_REQUIRE_SHARED_DATA(inrPath, "sam-977cells.inr.gz");
  vtkSmartPointer<vtkImageData> mha = tissuemesh::testing::ReadSharedImage("sam-977cells.mha");
  ASSERT_NE(mha, nullptr);
  const auto start = std::chrono::steady_clock::now();
  ReadResult result = ReadINR(inrPath);
  std::cout << "[ timing ] reading sam-977cells.inr.gz took "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
            << " s\n";
  ASSERT_TRUE(result.Errors.empty()) << result.Errors.front();
  int dims[3];
  result.Image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 428);
  EXPECT_EQ(dims[1], 428);
  EXPECT_EQ(dims[2], 344);
  vtkDataArray* scalars = result.Image->GetPointData()->GetScalars();
  ASSERT_NE(scalars, nullptr);
  EXPECT_EQ(scalars->GetDataType(), VTK_UNSIGNED_SHORT);
  // Distinct labels by a table (GetComponent on 63 M values would be slow).
  std::vector<char> seen(65536, 0);
  const auto* p = static_cast<const std::uint16_t*>(scalars->GetVoidPointer(0));
  std::size_t distinct = 0;
  for (vtkIdType i = 0; i < scalars->GetNumberOfValues(); ++i)
  {
    distinct += seen[p[i]] ? 0 : 1;
    seen[p[i]] = 1;
  }
  EXPECT_EQ(distinct, 978u);
  EXPECT_TRUE(SameBits(scalars, mha->GetPointData()->GetScalars()));

  TempFolder folder;
  const std::string path = folder.File("whole.inr.gz");
  vtkNew<INRImageWriter> writer;
  writer->SetInputData(result.Image);
  writer->SetFileName(path.c_str());
  writer->SetCompressionLevel(1); // speed; the level does not change the voxels
  ASSERT_EQ(writer->Write(), 1);
  ReadResult back = ReadINR(path);
  ASSERT_TRUE(back.Errors.empty());
  EXPECT_TRUE(SameBits(back.Image->GetPointData()->GetScalars(), scalars));
}

TEST(INRImageIO, BrokenFilesGiveOneErrorAndNoOutput)
{
  TempFolder folder;
  auto header = [](const std::string& lines)
  {
    std::string text = "#INRIMAGE-4#{\n" + lines;
    text.append(252 - text.size(), '\n');
    return text + "##}\n";
  };
  auto dimsLines = [](const std::string& x, const std::string& y, const std::string& z,
                     const std::string& rest = "VDIM=1\nTYPE=unsigned fixed\nPIXSIZE=16 bits\n")
  { return "XDIM=" + x + "\nYDIM=" + y + "\nZDIM=" + z + "\n" + rest; };
  const std::string good = header(dimsLines("4", "4", "4"));
  std::vector<unsigned char> payload(128, 3);

  // A good compressed file to cut.
  const int dims[3] = { 20, 20, 20 };
  const double spacing[3] = { 1, 1, 1 };
  const std::string zipped = folder.File("good.inr.gz");
  {
    vtkNew<INRImageWriter> writer;
    writer->SetInputData(MakeImage(VTK_UNSIGNED_SHORT, dims, spacing));
    writer->SetFileName(zipped.c_str());
    ASSERT_EQ(writer->Write(), 1);
  }
  const std::vector<unsigned char> zippedBytes = ReadBytes(zipped);

  struct Case
  {
    std::string name;
    std::vector<unsigned char> bytes;
  };
  auto with = [](const std::string& text, const std::vector<unsigned char>& data)
  {
    std::vector<unsigned char> out(text.begin(), text.end());
    out.insert(out.end(), data.begin(), data.end());
    return out;
  };
  std::vector<Case> cases = {
    { "truncated-payload.inr", with(good, std::vector<unsigned char>(100, 3)) },
    { "truncated-stream.inr.gz",
      std::vector<unsigned char>(
        zippedBytes.begin(), zippedBytes.begin() + zippedBytes.size() / 2) },
    { "zdim-too-large.inr", with(header(dimsLines("4", "4", "40")), payload) },
    { "garbage.inr", std::vector<unsigned char>(5000, 0xab) },
    { "empty.inr", {} },
    { "zero-dims.inr", with(header(dimsLines("4", "0", "4")), payload) },
    { "negative-dims.inr", with(header(dimsLines("4", "4", "-4")), payload) },
    { "absurd-dims.inr", with(header(dimsLines("1048576", "1048576", "1")), payload) },
    { "vdim3.inr",
      with(header(dimsLines("4", "4", "4", "VDIM=3\nTYPE=unsigned fixed\nPIXSIZE=16 bits\n")),
        payload) },
    { "unknown-type.inr",
      with(header(dimsLines("4", "4", "4", "VDIM=1\nTYPE=complex\nPIXSIZE=16 bits\n")), payload) },
    { "header-cut.inr", std::vector<unsigned char>(good.begin(), good.begin() + 60) },
  };
  for (const Case& c : cases)
  {
    const std::string path = folder.File(c.name);
    WriteBytes(path, c.bytes);
    ReadResult result = ReadINR(path);
    EXPECT_EQ(result.Errors.size(), 1u) << c.name;
    EXPECT_NE(result.ErrorCode, 0u) << c.name;
    if (!result.Errors.empty())
    {
      std::cout << c.name << ": " << result.Errors.front();
    }
    EXPECT_EQ(result.Image->GetNumberOfPoints(), 0) << c.name;
    EXPECT_EQ(result.Image->GetPointData()->GetNumberOfArrays(), 0) << c.name;
  }

  ReadResult missing = ReadINR(folder.File("does-not-exist.inr"));
  EXPECT_EQ(missing.Errors.size(), 1u);
  EXPECT_NE(missing.Errors.front().find("does-not-exist.inr"), std::string::npos);
  EXPECT_EQ(missing.Image->GetNumberOfPoints(), 0);

  // A reader that read a good file and is then pointed at a broken one keeps nothing stale.
  vtkNew<INRImageReader> reader;
  vtkNew<EventCounter> events;
  events->Watch(reader);
  reader->SetFileName(zipped.c_str());
  reader->Update();
  ASSERT_EQ(reader->GetOutput()->GetNumberOfPoints(), 8000);
  for (const char* name : { "garbage.inr", "truncated-payload.inr" })
  {
    reader->SetFileName(folder.File(name).c_str());
    reader->Update();
    EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 0) << name;
  }
  EXPECT_EQ(events->Errors.size(), 2u);
}

TEST(INRImageIO, WriterRefusesWhatINRCannotHold)
{
  TempFolder folder;
  const int dims[3] = { 3, 3, 3 };
  const double spacing[3] = { 1, 1, 1 };
  vtkSmartPointer<vtkImageData> image = MakeImage(VTK_UNSIGNED_SHORT, dims, spacing);
  vtkNew<vtkImageData> vectors;
  vectors->SetDimensions(3, 3, 3);
  vectors->AllocateScalars(VTK_FLOAT, 3);

  struct Case
  {
    const char* what;
    vtkImageData* input;
    std::string path;
  };
  const Case cases[] = { { "three components", vectors, folder.File("v.inr") },
    { "no file name", image, "" },
    { "folder does not exist", image, folder.File("no/such/folder/x.inr") } };
  for (const Case& c : cases)
  {
    vtkNew<INRImageWriter> writer;
    vtkNew<EventCounter> events;
    events->Watch(writer);
    writer->SetInputData(c.input);
    writer->SetFileName(c.path.empty() ? nullptr : c.path.c_str());
    writer->Write();
    EXPECT_EQ(events->Errors.size(), 1u) << c.what;
  }
  EXPECT_FALSE(fs::exists(folder.File("v.inr")));

  // A non-zero origin is written (as 0) with a warning.
  vtkSmartPointer<vtkImageData> moved = MakeImage(VTK_UNSIGNED_CHAR, dims, spacing);
  moved->SetOrigin(1, 2, 3);
  vtkNew<INRImageWriter> writer;
  vtkNew<EventCounter> events;
  events->Watch(writer);
  writer->SetInputData(moved);
  const std::string path = folder.File("moved.inr");
  writer->SetFileName(path.c_str());
  EXPECT_EQ(writer->Write(), 1);
  EXPECT_TRUE(events->Errors.empty());
  EXPECT_EQ(events->Warnings.size(), 1u);
  EXPECT_TRUE(fs::exists(path));
}

TEST(INRImageIO, GzipIsRecognisedByContentAndLongHeadersRead)
{
  TempFolder folder;
  const int dims[3] = { 6, 5, 4 };
  const double spacing[3] = { 0.5, 0.5, 2.0 };
  vtkSmartPointer<vtkImageData> image = MakeImage(VTK_UNSIGNED_SHORT, dims, spacing);
  vtkDataArray* original = image->GetPointData()->GetScalars();
  const std::string zipped = folder.File("a.inr.gz");
  const std::string plain = folder.File("a.inr");
  for (const std::string& path : { zipped, plain })
  {
    vtkNew<INRImageWriter> writer;
    writer->SetInputData(image);
    writer->SetFileName(path.c_str());
    ASSERT_EQ(writer->Write(), 1);
  }
  // Names that say the opposite of the content.
  const std::string zippedNamedPlain = folder.File("zipped-named-plain.inr");
  const std::string plainNamedZipped = folder.File("plain-named-zipped.inr.gz");
  fs::copy_file(zipped, zippedNamedPlain);
  fs::copy_file(plain, plainNamedZipped);
  for (const std::string& path : { zippedNamedPlain, plainNamedZipped })
  {
    ReadResult result = ReadINR(path);
    ASSERT_TRUE(result.Errors.empty()) << path;
    EXPECT_TRUE(SameBits(result.Image->GetPointData()->GetScalars(), original)) << path;
  }

  // A header of two blocks (512 bytes, long comments) in front of the same voxels.
  const std::vector<unsigned char> bytes = ReadBytes(plain);
  std::string header(bytes.begin(), bytes.begin() + 256);
  const std::size_t close = header.find("\n##}");
  header = header.substr(0, header.find("\n\n") + 1); // the fields, without the padding
  for (int i = 0; i < 6; ++i)
  {
    header +=
      "# a comment line long enough to need a second header block: " + std::to_string(i) + "\n";
  }
  ASSERT_NE(close, std::string::npos);
  ASSERT_GT(header.size() + 4, 256u);
  ASSERT_LT(header.size() + 4, 512u);
  header.append(512 - 4 - header.size(), '\n');
  header += "##}\n";
  std::vector<unsigned char> longer(header.begin(), header.end());
  longer.insert(longer.end(), bytes.begin() + 256, bytes.end());
  const std::string longPath = folder.File("long-header.inr");
  WriteBytes(longPath, longer);
  ReadResult result = ReadINR(longPath);
  ASSERT_TRUE(result.Errors.empty()) << result.Errors.front();
  EXPECT_TRUE(SameBits(result.Image->GetPointData()->GetScalars(), original));
  double s[3];
  result.Image->GetSpacing(s);
  EXPECT_EQ(s[2], 2.0);
}
