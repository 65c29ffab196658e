// SPDX-License-Identifier: BSD-3-Clause
// The VTK-free INR core: header parsing and validation, formatting, byte swapping, and reading
// whole images from memory (plain and gzip), including broken and lying inputs.
#include "INRFormat.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace inr = tissuemesh::inr;

namespace
{
// A header of the given lines (without the magic and the terminator), padded to blocks.
std::string MakeHeader(const std::string& lines, std::size_t blocks = 1)
{
  std::string text = "#INRIMAGE-4#{\n" + lines;
  const std::string close = "##}\n";
  const std::size_t total = blocks * inr::BlockSize;
  if (text.size() + close.size() <= total)
  {
    text.append(total - text.size() - close.size(), '\n');
  }
  return text + close;
}

std::string Lines(int nx, int ny, int nz, const std::string& type, int bits,
  const std::string& cpu = "decm", const std::string& extra = "")
{
  return "XDIM=" + std::to_string(nx) + "\nYDIM=" + std::to_string(ny) +
    "\nZDIM=" + std::to_string(nz) + "\nVDIM=1\nTYPE=" + type +
    "\nPIXSIZE=" + std::to_string(bits) + " bits\nCPU=" + cpu + "\n" + extra;
}

std::vector<unsigned char> Bytes(const std::string& s)
{
  return std::vector<unsigned char>(s.begin(), s.end());
}

// CRC-32 (gzip's), bit by bit: small, obviously right, fast enough for test data.
std::uint32_t Crc32(const std::vector<unsigned char>& data)
{
  std::uint32_t crc = 0xffffffffu;
  for (unsigned char byte : data)
  {
    crc ^= byte;
    for (int k = 0; k < 8; ++k)
    {
      crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
  }
  return ~crc;
}

// A valid gzip stream of data made of stored (uncompressed) deflate blocks, built by hand so
// that the tests do not depend on the compressor under test.
std::vector<unsigned char> Gzip(const std::vector<unsigned char>& data)
{
  std::vector<unsigned char> out = { 0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3 };
  std::size_t pos = 0;
  do
  {
    const std::size_t n = std::min<std::size_t>(data.size() - pos, 65535);
    const bool last = pos + n == data.size();
    out.push_back(last ? 1 : 0);
    out.push_back(static_cast<unsigned char>(n & 0xff));
    out.push_back(static_cast<unsigned char>(n >> 8));
    out.push_back(static_cast<unsigned char>(~n & 0xff));
    out.push_back(static_cast<unsigned char>((~n >> 8) & 0xff));
    out.insert(out.end(), data.begin() + pos, data.begin() + pos + n);
    pos += n;
  } while (pos < data.size());
  const std::uint32_t crc = Crc32(data);
  const auto size = static_cast<std::uint32_t>(data.size());
  for (int k = 0; k < 4; ++k)
  {
    out.push_back(static_cast<unsigned char>(crc >> (8 * k)));
  }
  for (int k = 0; k < 4; ++k)
  {
    out.push_back(static_cast<unsigned char>(size >> (8 * k)));
  }
  return out;
}

// Reads bytes; returns whether it succeeded, with the error text in 'error'.
bool Read(const std::vector<unsigned char>& file, inr::Header& header,
  std::vector<unsigned char>& values, std::string& error, bool* allocated = nullptr)
{
  inr::Diagnostics diag;
  if (allocated)
  {
    *allocated = false;
  }
  const inr::Allocator allocate = [&](const inr::Header& h, std::uint64_t bytes) -> void*
  {
    if (allocated)
    {
      *allocated = true;
    }
    // Never more than the announced voxels, and a multiple of the value size.
    EXPECT_LE(bytes, h.PayloadSize());
    EXPECT_EQ(bytes % static_cast<std::uint64_t>(h.BytesPerValue), 0u);
    values.resize(static_cast<std::size_t>(bytes));
    return values.data();
  };
  const bool ok = inr::ReadMemory(file.data(), file.size(), header, allocate, diag);
  error = diag.Error;
  EXPECT_EQ(ok, diag.Error.empty());
  return ok;
}
} // namespace

TEST(INRFormat, ParsesTheRealHeaderLayout)
{
  const std::string text = MakeHeader(
    "XDIM=160\nYDIM=160\nZDIM=120\nVDIM=1\nTYPE=unsigned fixed\nPIXSIZE=16 bits\nCPU=decm\n"
    "VX=1.000000\nVY=0.5\nVZ=0.25\n");
  inr::Header h;
  inr::Diagnostics diag;
  ASSERT_TRUE(inr::ParseHeader(text.data(), text.size(), h, diag)) << diag.Error;
  EXPECT_EQ(h.Dimensions[0], 160);
  EXPECT_EQ(h.Dimensions[1], 160);
  EXPECT_EQ(h.Dimensions[2], 120);
  EXPECT_EQ(h.Kind, inr::ValueKind::Unsigned);
  EXPECT_EQ(h.BytesPerValue, 2);
  EXPECT_FALSE(h.BigEndian);
  EXPECT_EQ(h.Spacing[0], 1.0);
  EXPECT_EQ(h.Spacing[1], 0.5);
  EXPECT_EQ(h.Spacing[2], 0.25);
  EXPECT_EQ(h.HeaderSize, 256u);
  EXPECT_EQ(h.PayloadSize(), 160u * 160u * 120u * 2u);
  EXPECT_TRUE(diag.Warnings.empty());
}

TEST(INRFormat, EveryTypeAndByteOrder)
{
  struct Case
  {
    const char* type;
    int bits;
    inr::ValueKind kind;
  };
  const Case cases[] = { { "unsigned fixed", 8, inr::ValueKind::Unsigned },
    { "unsigned fixed", 16, inr::ValueKind::Unsigned },
    { "unsigned fixed", 32, inr::ValueKind::Unsigned },
    { "unsigned fixed", 64, inr::ValueKind::Unsigned },
    { "signed fixed", 8, inr::ValueKind::Signed }, { "signed fixed", 16, inr::ValueKind::Signed },
    { "signed fixed", 32, inr::ValueKind::Signed }, { "signed fixed", 64, inr::ValueKind::Signed },
    { "float", 32, inr::ValueKind::Float }, { "float", 64, inr::ValueKind::Float } };
  const std::pair<const char*, bool> cpus[] = { { "decm", false }, { "pc", false },
    { "alpha", false }, { "little", false }, { "sun", true }, { "sgi", true }, { "big", true } };
  for (const Case& c : cases)
  {
    for (const auto& cpu : cpus)
    {
      const std::string text = MakeHeader(Lines(3, 2, 1, c.type, c.bits, cpu.first));
      inr::Header h;
      inr::Diagnostics diag;
      ASSERT_TRUE(inr::ParseHeader(text.data(), text.size(), h, diag))
        << c.type << " " << c.bits << " " << cpu.first << ": " << diag.Error;
      EXPECT_EQ(h.Kind, c.kind);
      EXPECT_EQ(h.BytesPerValue, c.bits / 8);
      EXPECT_EQ(h.BigEndian, cpu.second) << cpu.first;
    }
  }
}

TEST(INRFormat, HeaderOfSeveralBlocksCommentsAndUnknownKeys)
{
  // Comments long enough to push the header to 512 bytes.
  std::string comments;
  for (int i = 0; i < 8; ++i)
  {
    comments += "#comment " + std::string(30, 'a' + i) + "\n";
  }
  const std::string text = MakeHeader(
    comments + Lines(4, 3, 2, "signed fixed", 16, "sun", "TX=5\n#GEOMETRY=CARTESIAN\n"), 2);
  ASSERT_EQ(text.size(), 512u);
  std::vector<unsigned char> file = Bytes(text);
  // 24 big-endian int16 values 0, -1, 2, -3, ...
  for (int i = 0; i < 24; ++i)
  {
    const auto v = static_cast<std::uint16_t>(static_cast<std::int16_t>(i % 2 ? -i : i));
    file.push_back(static_cast<unsigned char>(v >> 8));
    file.push_back(static_cast<unsigned char>(v & 0xff));
  }
  inr::Header h;
  std::vector<unsigned char> values;
  std::string error;
  ASSERT_TRUE(Read(file, h, values, error)) << error;
  EXPECT_EQ(h.HeaderSize, 512u);
  ASSERT_EQ(values.size(), 48u);
  for (int i = 0; i < 24; ++i)
  {
    std::int16_t v;
    std::memcpy(&v, values.data() + 2 * i, 2);
    EXPECT_EQ(v, i % 2 ? -i : i) << i;
  }
  // The same through gzip.
  std::vector<unsigned char> again;
  ASSERT_TRUE(Read(Gzip(file), h, again, error)) << error;
  EXPECT_EQ(again, values);
}

TEST(INRFormat, FormatHeaderRoundTrips)
{
  inr::Header h;
  h.Dimensions = { { 428, 428, 344 } };
  h.Kind = inr::ValueKind::Unsigned;
  h.BytesPerValue = 2;
  h.Spacing = { { 1.0, 1.0, 1.0 } };
  const std::string text = inr::FormatHeader(h);
  EXPECT_EQ(text,
    MakeHeader("XDIM=428\nYDIM=428\nZDIM=344\nVDIM=1\nTYPE=unsigned fixed\nPIXSIZE=16 bits\n"
               "CPU=decm\nVX=1.000000\nVY=1.000000\nVZ=1.000000\n"));

  h.Kind = inr::ValueKind::Float;
  h.BytesPerValue = 8;
  h.BigEndian = true;
  h.Spacing = { { 0.2, 1.0 / 3.0, 1e-9 } }; // 1/3 and 1e-9 are not exact in "%f"
  const std::string text2 = inr::FormatHeader(h);
  EXPECT_EQ(text2.size() % inr::BlockSize, 0u);
  EXPECT_NE(text2.find("VX=0.200000\n"), std::string::npos) << text2;
  inr::Header back;
  inr::Diagnostics diag;
  ASSERT_TRUE(inr::ParseHeader(text2.data(), text2.size(), back, diag)) << diag.Error;
  EXPECT_EQ(back.Dimensions, h.Dimensions);
  EXPECT_EQ(back.Kind, h.Kind);
  EXPECT_EQ(back.BytesPerValue, 8);
  EXPECT_TRUE(back.BigEndian);
  EXPECT_EQ(back.Spacing, h.Spacing); // exactly
}

TEST(INRFormat, SwapBytes)
{
  std::uint32_t v[2] = { 0x01020304u, 0xa0b0c0d0u };
  inr::SwapBytes(v, 2, 4);
  EXPECT_EQ(v[0], 0x04030201u);
  EXPECT_EQ(v[1], 0xd0c0b0a0u);
  std::uint64_t w = 0x0102030405060708ull;
  inr::SwapBytes(&w, 1, 8);
  EXPECT_EQ(w, 0x0807060504030201ull);
  unsigned char b[3] = { 1, 2, 3 };
  inr::SwapBytes(b, 3, 1);
  EXPECT_EQ(b[0], 1);
  EXPECT_EQ(b[2], 3);
}

TEST(INRFormat, BadHeadersAreErrors)
{
  struct Case
  {
    std::string lines;
    const char* expected; // a piece of the error message
  };
  const std::string tail = "VDIM=1\nTYPE=unsigned fixed\nPIXSIZE=8 bits\n";
  const Case cases[] = {
    { "XDIM=2\nYDIM=2\nZDIM=2\nVDIM=3\nTYPE=unsigned fixed\nPIXSIZE=8 bits\n", "VDIM=3" },
    { Lines(2, 2, 2, "packed", 8), "TYPE" },
    { Lines(2, 2, 2, "complex", 8), "TYPE" },
    { Lines(2, 2, 2, "unsigned fixed", 12), "PIXSIZE=12" },
    { Lines(2, 2, 2, "float", 16), "PIXSIZE=16" },
    { Lines(2, 2, 2, "float", 8), "PIXSIZE=8" },
    { Lines(0, 2, 2, "unsigned fixed", 8), "XDIM" },
    { Lines(2, -5, 2, "unsigned fixed", 8), "YDIM" },
    { Lines(2, 2, 0, "unsigned fixed", 8), "ZDIM" },
    { "XDIM=abc\nYDIM=2\nZDIM=2\n" + tail, "XDIM" },
    { "XDIM=2.5\nYDIM=2\nZDIM=2\n" + tail, "XDIM" },
    { "XDIM=99999999999\nYDIM=2\nZDIM=2\n" + tail, "XDIM" },
    { "XDIM=2147483647\nYDIM=2147483647\nZDIM=2147483647\n" + tail, "too large" },
    { "YDIM=2\nZDIM=2\n" + tail, "XDIM" },
    { "XDIM=2\nYDIM=2\nZDIM=2\nVDIM=1\nPIXSIZE=8 bits\n", "TYPE" },
    { "XDIM=2\nYDIM=2\nZDIM=2\nVDIM=1\nTYPE=signed fixed\n", "PIXSIZE" },
    { "XDIM=2\nXDIM=3\nYDIM=2\nZDIM=2\n" + tail, "twice" },
    { Lines(2, 2, 2, "unsigned fixed", 8, "vax"), "CPU" },
    { "XDIM=2\nYDIM=2\nZDIM=2\nthis is not a key\n" + tail, "KEY=VALUE" },
    { "XDIM=2\nYDIM=2\nZDIM=2\nVDIM=1\nTYPE=unsigned fixed\nPIXSIZE=eight\n", "PIXSIZE" },
  };
  for (const Case& c : cases)
  {
    const std::string text = MakeHeader(c.lines);
    inr::Header h;
    inr::Diagnostics diag;
    EXPECT_FALSE(inr::ParseHeader(text.data(), text.size(), h, diag)) << c.lines;
    EXPECT_NE(diag.Error.find(c.expected), std::string::npos)
      << "error '" << diag.Error << "' lacks '" << c.expected << "' for\n"
      << c.lines;
  }
}

TEST(INRFormat, OddButUsableHeadersGiveWarnings)
{
  const std::string text =
    MakeHeader(Lines(2, 2, 2, "float", 32, "decm", "VX=-1\nVY=nan\nSCALE=2**3\n"));
  inr::Header h;
  inr::Diagnostics diag;
  ASSERT_TRUE(inr::ParseHeader(text.data(), text.size(), h, diag)) << diag.Error;
  EXPECT_EQ(h.Spacing[0], 1.0);
  EXPECT_EQ(h.Spacing[1], 1.0);
  EXPECT_EQ(diag.Warnings.size(), 3u);
  // No ZDIM: a 2-D image; float without PIXSIZE: 32 bits.
  const std::string flat = MakeHeader("XDIM=5\nYDIM=4\nTYPE=float\n");
  ASSERT_TRUE(inr::ParseHeader(flat.data(), flat.size(), h, diag)) << diag.Error;
  EXPECT_EQ(h.Dimensions[2], 1);
  EXPECT_EQ(h.BytesPerValue, 4);
}

TEST(INRFormat, BrokenFilesAreErrors)
{
  const std::string header = MakeHeader(Lines(4, 4, 4, "unsigned fixed", 16));
  std::vector<unsigned char> good = Bytes(header);
  for (int i = 0; i < 64; ++i)
  {
    good.push_back(static_cast<unsigned char>(i));
    good.push_back(static_cast<unsigned char>(i * 7));
  }
  inr::Header h;
  std::vector<unsigned char> values;
  std::string error;
  ASSERT_TRUE(Read(good, h, values, error)) << error;
  ASSERT_TRUE(Read(Gzip(good), h, values, error)) << error;

  struct Case
  {
    const char* what;
    std::vector<unsigned char> file;
    const char* expected;
  };
  std::vector<Case> cases;
  cases.push_back({ "empty", {}, "empty" });
  cases.push_back({ "garbage", Bytes(std::string(1000, 'x')), "not an INR" });
  cases.push_back({ "tiny", Bytes("#INR"), "not an INR" });
  cases.push_back(
    { "no terminator", Bytes("#INRIMAGE-4#{\nXDIM=2\n" + std::string(2000, '\n')), "##}" });
  cases.push_back({ "cut in the header",
    std::vector<unsigned char>(good.begin(), good.begin() + 100), "header" });
  cases.push_back(
    { "truncated payload", std::vector<unsigned char>(good.begin(), good.end() - 1), "truncated" });
  cases.push_back({ "header only", Bytes(header), "truncated" });
  std::vector<unsigned char> lying = Bytes(MakeHeader(Lines(4, 4, 5, "unsigned fixed", 16)));
  lying.insert(lying.end(), good.begin() + 256, good.end());
  cases.push_back({ "ZDIM larger than the payload", lying, "truncated" });
  std::vector<unsigned char> absurd =
    Bytes(MakeHeader(Lines(1048576, 1048576, 1, "unsigned fixed", 8)));
  absurd.resize(absurd.size() + 4096, 0);
  cases.push_back({ "2^40 voxels", absurd, "truncated" });
  cases.push_back({ "gzip: empty", Gzip({}), "empty" });
  cases.push_back({ "gzip: garbage", Gzip(Bytes(std::string(1000, 'x'))), "not an INR" });
  cases.push_back({ "gzip: ZDIM larger", Gzip(lying), "truncated" });
  cases.push_back({ "gzip: 2^40 voxels", Gzip(absurd), "compressed data can hold" });
  const std::vector<unsigned char> zipped = Gzip(good);
  cases.push_back({ "gzip: truncated stream",
    std::vector<unsigned char>(zipped.begin(), zipped.begin() + zipped.size() / 2), "truncated" });
  cases.push_back({ "gzip: trailer cut",
    std::vector<unsigned char>(zipped.begin(), zipped.end() - 3), "truncated" });
  std::vector<unsigned char> badCrc = zipped;
  badCrc[badCrc.size() - 6] ^= 0x55;
  cases.push_back({ "gzip: bad checksum", badCrc, "damaged" });
  std::vector<unsigned char> badData = zipped;
  badData[10] = 0x07; // an invalid deflate block type
  cases.push_back({ "gzip: bad deflate block", badData, "damaged" });
  cases.push_back({ "gzip: magic only", { 0x1f, 0x8b }, "truncated" });

  for (const Case& c : cases)
  {
    bool allocated = false;
    EXPECT_FALSE(Read(c.file, h, values, error, &allocated)) << c.what;
    EXPECT_NE(error.find(c.expected), std::string::npos)
      << c.what << ": error '" << error << "' lacks '" << c.expected << "'";
    if (std::string(c.what).find("2^40") != std::string::npos)
    {
      EXPECT_FALSE(allocated) << c.what << ": allocated before checking the size";
    }
  }
}

TEST(INRFormat, TrailingDataAndConcatenatedMembers)
{
  std::vector<unsigned char> file = Bytes(MakeHeader(Lines(2, 1, 1, "unsigned fixed", 8)));
  file.push_back(7);
  file.push_back(9);
  std::vector<unsigned char> longer = file;
  longer.push_back(42);
  inr::Header h;
  inr::Diagnostics diag;
  std::vector<unsigned char> values;
  ASSERT_TRUE(inr::ReadMemory(longer.data(), longer.size(), h, values, diag)) << diag.Error;
  EXPECT_EQ(values, (std::vector<unsigned char>{ 7, 9 }));
  EXPECT_EQ(diag.Warnings.size(), 1u);

  // The same inside a gzip stream, and with bytes after the end of the gzip stream.
  diag = inr::Diagnostics();
  const std::vector<unsigned char> zippedLonger = Gzip(longer);
  ASSERT_TRUE(inr::ReadMemory(zippedLonger.data(), zippedLonger.size(), h, values, diag))
    << diag.Error;
  EXPECT_EQ(values, (std::vector<unsigned char>{ 7, 9 }));
  EXPECT_EQ(diag.Warnings.size(), 1u);
  diag = inr::Diagnostics();
  std::vector<unsigned char> zippedThenJunk = Gzip(file);
  zippedThenJunk.push_back('x');
  ASSERT_TRUE(inr::ReadMemory(zippedThenJunk.data(), zippedThenJunk.size(), h, values, diag))
    << diag.Error;
  EXPECT_EQ(values, (std::vector<unsigned char>{ 7, 9 }));
  EXPECT_EQ(diag.Warnings.size(), 1u);

  // Two gzip members (as "cat a.gz b.gz" makes) form one stream.
  std::vector<unsigned char> first(file.begin(), file.begin() + 100);
  std::vector<unsigned char> second(file.begin() + 100, file.end());
  std::vector<unsigned char> members = Gzip(first);
  const std::vector<unsigned char> tail = Gzip(second);
  members.insert(members.end(), tail.begin(), tail.end());
  diag = inr::Diagnostics();
  values.clear();
  ASSERT_TRUE(inr::ReadMemory(members.data(), members.size(), h, values, diag)) << diag.Error;
  EXPECT_EQ(values, (std::vector<unsigned char>{ 7, 9 }));
  EXPECT_TRUE(diag.Warnings.empty());
}
