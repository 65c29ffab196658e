// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file INRFormat.h
 * The INRimage file format (MARS / timagetk label images) without VTK: header parsing and
 * validation, payload size, byte order, header formatting, and whole-file reading and writing,
 * plain or gzip-compressed.
 *
 * A file is a text header of 256 x k bytes,
 *
 *     #INRIMAGE-4#{
 *     XDIM=160
 *     YDIM=160
 *     ZDIM=120
 *     VDIM=1
 *     TYPE=unsigned fixed        (or "signed fixed", "float")
 *     PIXSIZE=16 bits            (8, 16, 32, 64; float: 32, 64)
 *     CPU=decm                   (decm pc alpha little: little endian; sun sgi big: big endian)
 *     VX=1.000000                (voxel size; VY, VZ likewise)
 *     #comment
 *     (newlines up to the end of the block)
 *     ##}
 *
 * followed by the raw voxels, x fastest, then y, then z. Files are often gzip-compressed.
 *
 * Everything here is bounds-checked: a header that lies about the payload, a truncated or
 * damaged file, or garbage gives an error message and never an over-read or an allocation
 * larger than what the file can hold. The code is VTK-free so that a fuzzer can call it.
 */
#ifndef INRFormat_h
#define INRFormat_h

// The fuzzer compiles this code on its own, without VTK (TISSUEMESH_INR_STANDALONE).
#ifdef TISSUEMESH_INR_STANDALONE
#define TISSUEMESH_INR_EXPORT
#else
#include "TissueMeshFiltersModule.h"
#define TISSUEMESH_INR_EXPORT TISSUEMESHFILTERS_EXPORT
#endif

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tissuemesh
{
namespace inr
{
/// How a voxel value is stored (the TYPE field).
enum class ValueKind
{
  Unsigned, ///< "unsigned fixed"
  Signed,   ///< "signed fixed"
  Float     ///< "float" (IEEE 754)
};

/// The size of one text block of the header; the header is a multiple of it.
constexpr std::size_t BlockSize = 256;
/// The longest header accepted (a longer one is garbage, not an image).
constexpr std::size_t MaximumHeaderSize = 1 << 20;
/// The largest dimension along one axis (VTK extents are int).
constexpr std::int64_t MaximumDimension = 2147483647;

/// What an INR header says about its image.
struct TISSUEMESH_INR_EXPORT Header
{
  std::array<std::int64_t, 3> Dimensions{ { 0, 0, 0 } }; ///< XDIM, YDIM, ZDIM
  std::int64_t VectorDimension = 1;                      ///< VDIM (values per voxel)
  ValueKind Kind = ValueKind::Unsigned;                  ///< TYPE
  int BytesPerValue = 0;                                 ///< PIXSIZE / 8
  bool BigEndian = false;                                ///< CPU
  std::array<double, 3> Spacing{ { 1.0, 1.0, 1.0 } };    ///< VX, VY, VZ
  std::size_t HeaderSize = 0; ///< bytes before the voxels (a multiple of BlockSize)

  /// XDIM x YDIM x ZDIM x VDIM (valid after a successful ParseHeader).
  std::uint64_t ValueCount() const;
  /// Bytes of voxel data the header announces.
  std::uint64_t PayloadSize() const;
};

/// What went wrong (Error) or what was odd but usable (Warnings).
struct Diagnostics
{
  std::string Error;
  std::vector<std::string> Warnings;
};

/// True when the machine stores numbers little-endian.
TISSUEMESH_INR_EXPORT bool IsLittleEndianMachine();

/// True when the bytes start with the gzip magic number (1f 8b).
TISSUEMESH_INR_EXPORT bool IsGzip(const void* data, std::size_t size);

/**
 * Finds the end of a header at the start of data: the end of the block holding the "##}" line.
 * Returns 0 when the data does not start with "#INRIMAGE-4#{", or when "##}" is not found
 * within size bytes (more data may be needed; see MaximumHeaderSize).
 */
TISSUEMESH_INR_EXPORT std::size_t FindHeaderEnd(const char* data, std::size_t size);

/**
 * Parses and validates the header at the start of data (size bytes, at least the whole header).
 * On success fills header (including HeaderSize) and returns true; on failure sets diag.Error.
 * Unknown keys and comments are ignored; VDIM other than 1, an unknown TYPE or PIXSIZE, missing
 * or non-positive dimensions, or a payload too large to address are errors.
 */
TISSUEMESH_INR_EXPORT bool ParseHeader(
  const char* data, std::size_t size, Header& header, Diagnostics& diag);

/**
 * Formats a header for writing: the fields of header (HeaderSize ignored), padded with newlines
 * to a multiple of BlockSize and closed by "##}\n". Voxel sizes are written as "%f" (like the
 * MARS tools) when that keeps their value exactly, with full precision otherwise.
 */
TISSUEMESH_INR_EXPORT std::string FormatHeader(const Header& header);

/// Reverses the byte order of count values of bytesPerValue bytes each, in place.
TISSUEMESH_INR_EXPORT void SwapBytes(void* data, std::size_t count, int bytesPerValue);

/**
 * Gives the destination of the voxels: a buffer of at least 'bytes' bytes that keeps the
 * content of the buffer returned by the previous call (realloc semantics), or nullptr to stop
 * (allocation failed). Called once with header.PayloadSize() for plain data (whose size is
 * checked first). For compressed data, first with min(1 MiB, payload), then with a doubled size
 * each time the buffer is full of decoded voxels, the last call with header.PayloadSize(): a
 * lying header cannot make the reader reserve memory for voxels that are not there. 'bytes' is
 * always a whole number of values.
 */
using Allocator = std::function<void*(const Header& header, std::uint64_t bytes)>;

/**
 * Reads a whole image, plain or gzip-compressed (detected by its magic number), from memory.
 * The voxels are written through allocate in the machine's byte order. The header's payload
 * size is checked against what the data can hold before anything is allocated.
 */
TISSUEMESH_INR_EXPORT bool ReadMemory(
  const void* data, std::size_t size, Header& header, const Allocator& allocate, Diagnostics& diag);

/// Same as ReadMemory, into a vector.
TISSUEMESH_INR_EXPORT bool ReadMemory(const void* data, std::size_t size, Header& header,
  std::vector<unsigned char>& values, Diagnostics& diag);

/// Reads only the header of a file, plain or gzip-compressed.
TISSUEMESH_INR_EXPORT bool ReadFileHeader(
  const std::string& path, Header& header, Diagnostics& diag);

/// Reads a whole file, plain or gzip-compressed (detected by its magic number, not its name).
TISSUEMESH_INR_EXPORT bool ReadFile(
  const std::string& path, Header& header, const Allocator& allocate, Diagnostics& diag);

/**
 * Writes an image: the header formatted from header, then the values (machine byte order,
 * header.PayloadSize() bytes), swapped to header.BigEndian. gzip-compressed when compress is
 * true (level 1 to 9).
 */
TISSUEMESH_INR_EXPORT bool WriteFile(const std::string& path, const Header& header,
  const void* values, bool compress, int compressionLevel, Diagnostics& diag);
} // namespace inr
} // namespace tissuemesh

#endif
