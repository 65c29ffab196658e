// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer harness of the INR core (Filters/IO/INRFormat.cxx, built without VTK).
//
// Each input is given to the header parser, then read as a whole image from memory, then
// wrapped in a gzip stream and read again. Beyond "no crash, no over-read, no leak" (the
// sanitizers), it checks that
//  - nothing is allocated beyond what the data can hold (a lying header must not make the
//    reader reserve memory for voxels that are not there),
//  - the plain and the gzip-wrapped readings agree (success and voxels),
//  - a header that parsed is formatted and parsed back to the same image description.
#include "INRFormat.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace inr = tissuemesh::inr;

namespace
{
void Check(bool condition)
{
  if (!condition)
  {
    __builtin_trap();
  }
}

std::vector<unsigned char> GzipOf(const std::uint8_t* data, std::size_t size)
{
  z_stream z;
  std::memset(&z, 0, sizeof(z));
  Check(deflateInit2(&z, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK);
  std::vector<unsigned char> out(deflateBound(&z, static_cast<uLong>(size)) + 64);
  z.next_in = const_cast<std::uint8_t*>(data);
  z.avail_in = static_cast<uInt>(size);
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  Check(deflate(&z, Z_FINISH) == Z_STREAM_END);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

// Reads data; the allocator checks that no request exceeds 'limit' bytes, nor the announced
// voxels, and that each is a whole number of values.
bool Read(const void* data, std::size_t size, std::uint64_t limit, inr::Header& header,
  std::vector<unsigned char>& values)
{
  inr::Diagnostics diag;
  const inr::Allocator allocate = [&](const inr::Header& h, std::uint64_t bytes) -> void*
  {
    Check(bytes <= limit && bytes <= h.PayloadSize() && bytes >= values.size());
    Check(bytes % static_cast<std::uint64_t>(h.BytesPerValue) == 0);
    values.resize(static_cast<std::size_t>(bytes));
    return values.data();
  };
  const bool ok = inr::ReadMemory(data, size, header, allocate, diag);
  Check(ok == diag.Error.empty());
  return ok;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const char* text = reinterpret_cast<const char*>(data);

  // The header parser alone, on exactly these bytes (no terminating zero).
  {
    inr::Header header;
    inr::Diagnostics diag;
    const std::size_t end = inr::FindHeaderEnd(text, size);
    Check(end <= size && end % inr::BlockSize == 0);
    if (inr::ParseHeader(text, size, header, diag))
    {
      Check(end > 0 && header.HeaderSize == end);
      Check(header.Dimensions[0] >= 1 && header.Dimensions[1] >= 1 && header.Dimensions[2] >= 1);
      Check(header.BytesPerValue == 1 || header.BytesPerValue == 2 || header.BytesPerValue == 4 ||
        header.BytesPerValue == 8);
      const std::string formatted = inr::FormatHeader(header);
      Check(formatted.size() % inr::BlockSize == 0);
      inr::Header back;
      inr::Diagnostics backDiag;
      Check(inr::ParseHeader(formatted.data(), formatted.size(), back, backDiag));
      Check(back.Dimensions == header.Dimensions && back.Kind == header.Kind &&
        back.BytesPerValue == header.BytesPerValue && back.BigEndian == header.BigEndian &&
        back.Spacing == header.Spacing);
    }
  }

  // The whole image, as it comes (plain, or gzip when it starts with the gzip magic).
  inr::Header plainHeader;
  std::vector<unsigned char> plainValues;
  // Plain: what the data holds. Compressed: the destination grows from 1 MiB by doubling, so at
  // most max(1 MiB, twice what deflate can expand these bytes to).
  const std::uint64_t oneMiB = std::uint64_t(1) << 20;
  const std::uint64_t limit = inr::IsGzip(data, size)
    ? std::max<std::uint64_t>(oneMiB, 2 * (std::uint64_t(size) * 1040 + 4096))
    : size;
  const bool plainOk = Read(data, size, limit, plainHeader, plainValues);

  // The same bytes inside a gzip stream: the same answer, and no allocation beyond the size of
  // what the stream really decompresses to.
  if (size > 0 && !inr::IsGzip(data, size))
  {
    const std::vector<unsigned char> zipped = GzipOf(data, size);
    inr::Header zippedHeader;
    std::vector<unsigned char> zippedValues;
    const bool zippedOk = Read(zipped.data(), zipped.size(),
      std::max<std::uint64_t>(oneMiB, 2 * size), zippedHeader, zippedValues);
    Check(zippedOk == plainOk);
    if (plainOk)
    {
      Check(zippedValues == plainValues);
      Check(zippedHeader.Dimensions == plainHeader.Dimensions);
    }
  }
  return 0;
}
