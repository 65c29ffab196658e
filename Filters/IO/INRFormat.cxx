// SPDX-License-Identifier: BSD-3-Clause
#include "INRFormat.h"

// The fuzzer is built outside VTK and links the system zlib; the module uses VTK's choice.
#ifdef TISSUEMESH_INR_STANDALONE
#include <zlib.h>
#else
#include "vtk_zlib.h"
#endif

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <string_view>
#include <system_error>

namespace tissuemesh
{
namespace inr
{
namespace
{
constexpr std::string_view Magic = "#INRIMAGE-4#{";
constexpr std::string_view Terminator = "\n##}";
// Above this, a payload cannot be addressed safely (vtkIdType, size_t arithmetic).
constexpr std::uint64_t MaximumPayload = std::uint64_t(1) << 62;
// deflate never expands data more than about 1032 times; with slack for inflate's own state.
constexpr std::uint64_t MaximumInflateRatio = 1040;
// The first size of the destination of decompressed voxels (it then doubles as they arrive).
constexpr std::uint64_t MinimumGrowth = std::uint64_t(1) << 20;
// At most this much data after the voxels is decoded (to check the gzip trailer) before it is
// skipped with a warning.
constexpr std::size_t MaximumTrailingCheck = std::size_t(1) << 20;

std::size_t RoundUpToBlock(std::size_t n)
{
  return (n + BlockSize - 1) / BlockSize * BlockSize;
}

std::string_view Trim(std::string_view s)
{
  const char* space = " \t\r\n\v\f";
  const std::size_t first = s.find_first_not_of(space);
  if (first == std::string_view::npos)
  {
    return {};
  }
  const std::size_t last = s.find_last_not_of(space);
  return s.substr(first, last - first + 1);
}

bool EqualsNoCase(std::string_view a, std::string_view b)
{
  if (a.size() != b.size())
  {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    const char x = (a[i] >= 'A' && a[i] <= 'Z') ? char(a[i] - 'A' + 'a') : a[i];
    const char y = (b[i] >= 'A' && b[i] <= 'Z') ? char(b[i] - 'A' + 'a') : b[i];
    if (x != y)
    {
      return false;
    }
  }
  return true;
}

// Quotes a header value for a message, without control characters and not too long.
std::string Quote(std::string_view s)
{
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < 40; ++i)
  {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 32 && c < 127) ? char(c) : '?';
  }
  if (s.size() > 40)
  {
    out += "...";
  }
  return out + "'";
}

bool ParseInteger(std::string_view s, std::int64_t& value)
{
  if (!s.empty() && s.front() == '+')
  {
    s.remove_prefix(1);
  }
  const auto result = std::from_chars(s.data(), s.data() + s.size(), value);
  return result.ec == std::errc() && result.ptr == s.data() + s.size() && !s.empty();
}

bool ParseDouble(std::string_view s, double& value)
{
  if (!s.empty() && s.front() == '+')
  {
    s.remove_prefix(1);
  }
  const auto result = std::from_chars(s.data(), s.data() + s.size(), value);
  return result.ec == std::errc() && result.ptr == s.data() + s.size() && !s.empty();
}

std::string ToString(double value, bool fixed)
{
  char buffer[64];
  const auto result = fixed
    ? std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, 6)
    : std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ec == std::errc() ? result.ptr : buffer);
}

// Position of the "##}" line in data (searching from 'from'), or npos.
std::size_t FindTerminator(std::string_view data, std::size_t from)
{
  const std::size_t p = data.find(Terminator, from);
  return p == std::string_view::npos ? p : p + 1;
}

std::string Plural(std::uint64_t n, const char* what)
{
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

/// A source of bytes: plain memory, a plain file, or a gzip stream in memory.
class Stream
{
public:
  virtual ~Stream() = default;
  /// Reads up to n bytes (fewer only at the end of the data or on error).
  virtual std::size_t Read(void* destination, std::size_t n) = 0;
  /// An upper bound of the bytes still to come.
  virtual std::uint64_t Bound() const = 0;
  /// Whether Bound() is the exact count (plain data) or only a limit (compressed data).
  virtual bool IsExact() const = 0;
  /// Non-empty after a read error.
  const std::string& Error() const { return this->ErrorText; }
  /// A note about the data after the end of the stream, if any.
  const std::string& Note() const { return this->NoteText; }

protected:
  std::string ErrorText;
  std::string NoteText;
};

class MemoryStream : public Stream
{
public:
  MemoryStream(const unsigned char* data, std::size_t size)
    : Data(data)
    , Size(size)
  {
  }
  std::size_t Read(void* destination, std::size_t n) override
  {
    const std::size_t count = std::min(n, this->Size - this->Position);
    if (count > 0)
    {
      std::memcpy(destination, this->Data + this->Position, count);
    }
    this->Position += count;
    return count;
  }
  std::uint64_t Bound() const override { return this->Size - this->Position; }
  bool IsExact() const override { return true; }

private:
  const unsigned char* Data;
  std::size_t Size;
  std::size_t Position = 0;
};

class FileStream : public Stream
{
public:
  FileStream(std::FILE* file, std::uint64_t remaining)
    : File(file)
    , Remaining(remaining)
  {
  }
  std::size_t Read(void* destination, std::size_t n) override
  {
    std::size_t total = 0;
    auto* out = static_cast<unsigned char*>(destination);
    while (total < n)
    {
      const std::size_t count = std::fread(out + total, 1, n - total, this->File);
      total += count;
      if (count == 0)
      {
        if (std::ferror(this->File))
        {
          this->ErrorText = std::string("read error: ") + std::strerror(errno);
        }
        break;
      }
    }
    this->Remaining -= std::min<std::uint64_t>(total, this->Remaining);
    return total;
  }
  std::uint64_t Bound() const override { return this->Remaining; }
  bool IsExact() const override { return true; }

private:
  std::FILE* File;
  std::uint64_t Remaining;
};

/// Inflates a gzip file held in memory; concatenated gzip members are read as one stream.
class GzipStream : public Stream
{
public:
  GzipStream(const unsigned char* data, std::size_t size)
    : Data(data)
    , Size(size)
  {
    std::memset(&this->Z, 0, sizeof(this->Z));
    // 15 + 16: a gzip wrapper (not zlib, not raw deflate) with the largest window.
    if (inflateInit2(&this->Z, 15 + 16) != Z_OK)
    {
      this->ErrorText = "cannot initialise zlib";
      this->Ended = true;
      return;
    }
    this->Initialised = true;
    this->Feed();
  }
  ~GzipStream() override
  {
    if (this->Initialised)
    {
      inflateEnd(&this->Z);
    }
  }
  GzipStream(const GzipStream&) = delete;
  GzipStream& operator=(const GzipStream&) = delete;

  std::size_t Read(void* destination, std::size_t n) override
  {
    auto* out = static_cast<unsigned char*>(destination);
    std::size_t total = 0;
    while (total < n && !this->Ended)
    {
      const std::size_t want = std::min<std::size_t>(n - total, UINT_MAX);
      this->Z.next_out = out + total;
      this->Z.avail_out = static_cast<uInt>(want);
      const int status = inflate(&this->Z, Z_NO_FLUSH);
      total += want - this->Z.avail_out;
      if (status == Z_STREAM_END)
      {
        this->Feed();
        if (this->Z.avail_in >= 2 && this->Z.next_in[0] == 0x1f && this->Z.next_in[1] == 0x8b)
        {
          inflateReset(&this->Z); // another gzip member follows
        }
        else
        {
          this->Ended = true;
          if (this->Z.avail_in > 0)
          {
            this->NoteText = "data after the end of the gzip stream ignored";
          }
        }
      }
      else if (status == Z_OK || status == Z_BUF_ERROR)
      {
        if (this->Z.avail_in == 0)
        {
          this->Feed();
          if (this->Z.avail_in == 0)
          {
            this->ErrorText = "the gzip stream is truncated (it ends before its end marker)";
            this->Ended = true;
          }
        }
      }
      else
      {
        this->ErrorText = std::string("the gzip stream is damaged (") +
          (this->Z.msg ? this->Z.msg : "zlib error " + std::to_string(status)) + ")";
        this->Ended = true;
      }
    }
    return total;
  }
  std::uint64_t Bound() const override
  {
    if (this->Ended)
    {
      return 0;
    }
    const std::uint64_t compressed = (this->Size - this->Position) + this->Z.avail_in;
    return compressed * MaximumInflateRatio + 4096;
  }
  bool IsExact() const override { return false; }

private:
  // Hands zlib the next piece of input once it has used the previous one (avail_in is 32-bit).
  void Feed()
  {
    if (this->Z.avail_in == 0 && this->Position < this->Size)
    {
      const std::size_t count = std::min<std::size_t>(this->Size - this->Position, UINT_MAX);
      this->Z.next_in = const_cast<unsigned char*>(this->Data + this->Position);
      this->Z.avail_in = static_cast<uInt>(count);
      this->Position += count;
    }
  }

  const unsigned char* Data;
  std::size_t Size;
  std::size_t Position = 0;
  z_stream Z;
  bool Initialised = false;
  bool Ended = false;
};

std::string Describe(const Header& h)
{
  const char* kind =
    h.Kind == ValueKind::Float ? "float" : (h.Kind == ValueKind::Signed ? "signed" : "unsigned");
  return std::to_string(h.Dimensions[0]) + " x " + std::to_string(h.Dimensions[1]) + " x " +
    std::to_string(h.Dimensions[2]) + " voxels of " + std::to_string(8 * h.BytesPerValue) +
    "-bit " + kind;
}

// Reads the header block by block, parses it, then (unless headerOnly) the voxels.
bool ReadStream(Stream& stream, Header& header, const Allocator* allocate, Diagnostics& diag)
{
  std::string text;
  std::size_t headerEnd = 0;
  std::size_t searchFrom = 0;
  while (headerEnd == 0)
  {
    const std::size_t before = text.size();
    text.resize(before + BlockSize);
    const std::size_t got = stream.Read(&text[before], BlockSize);
    text.resize(before + got);
    if (!stream.Error().empty())
    {
      diag.Error = stream.Error();
      return false;
    }
    if (text.empty())
    {
      diag.Error = "the file is empty";
      return false;
    }
    if (text.compare(0, std::min(text.size(), Magic.size()), Magic, 0,
          std::min(text.size(), Magic.size())) != 0 ||
      (got < BlockSize && text.size() < Magic.size()))
    {
      diag.Error = "not an INR image: it does not start with \"#INRIMAGE-4#{\"";
      return false;
    }
    const std::size_t p = FindTerminator(text, searchFrom);
    if (p != std::string_view::npos)
    {
      headerEnd = RoundUpToBlock(p + 3);
      if (headerEnd > text.size() && got == BlockSize)
      {
        headerEnd = 0; // the block holding "##}" is not complete yet
      }
      else if (headerEnd > text.size())
      {
        diag.Error = "the file ends inside its header (" + Plural(text.size(), "byte") +
          ", the header needs " + std::to_string(headerEnd) + ")";
        return false;
      }
    }
    searchFrom = text.size() >= Terminator.size() ? text.size() - Terminator.size() + 1 : 0;
    if (headerEnd == 0 && got < BlockSize)
    {
      diag.Error = "the file ends inside its header: no \"##}\" line closes it";
      return false;
    }
    if (headerEnd == 0 && text.size() >= MaximumHeaderSize)
    {
      diag.Error = "no \"##}\" line closes the header within its first " +
        std::to_string(MaximumHeaderSize) + " bytes";
      return false;
    }
  }
  if (!ParseHeader(text.data(), headerEnd, header, diag))
  {
    return false;
  }
  if (!allocate)
  {
    return true;
  }

  const std::uint64_t payload = header.PayloadSize();
  // Bytes read past the header with its last block (none when whole blocks were read).
  const std::uint64_t alreadyRead = std::min<std::uint64_t>(text.size() - headerEnd, payload);
  const std::uint64_t available = stream.Bound() + alreadyRead;
  if (payload > available)
  {
    diag.Error = stream.IsExact()
      ? "the file is truncated: its header announces " + Describe(header) + " (" +
        Plural(payload, "byte") + ") but only " + Plural(available, "byte") + " follow it"
      : "the header announces " + Describe(header) + " (" + Plural(payload, "byte") +
        "), more than the compressed data can hold: the header lies or the file is truncated";
    return false;
  }

  unsigned char* out = nullptr;
  std::uint64_t capacity = 0;
  const auto grow = [&](std::uint64_t bytes) -> bool
  {
    out = static_cast<unsigned char*>((*allocate)(header, bytes));
    capacity = bytes;
    if (!out)
    {
      diag.Error = "cannot allocate " + Plural(bytes, "byte") + " for the voxels";
    }
    return out != nullptr;
  };
  if (stream.IsExact())
  {
    // Plain data: the size check above is exact, so the destination is allocated at once.
    if (!grow(payload))
    {
      return false;
    }
    std::memcpy(out, text.data() + headerEnd, static_cast<std::size_t>(alreadyRead));
    const std::size_t want = static_cast<std::size_t>(payload - alreadyRead);
    const std::size_t got = stream.Read(out + alreadyRead, want);
    if (got != want)
    {
      diag.Error =
        !stream.Error().empty() ? stream.Error() : "the file is truncated: its voxels end early";
      return false;
    }
    if (stream.Bound() > 0)
    {
      diag.Warnings.push_back(
        Plural(stream.Bound(), "byte") + " after the voxels announced by the header ignored");
    }
  }
  else
  {
    // Compressed: what the stream really holds is known only by decoding it, so the
    // destination grows (doubling, from 1 MiB) as the decoded voxels arrive.
    std::uint64_t total = 0;
    if (!grow(std::min<std::uint64_t>(payload, MinimumGrowth)))
    {
      return false;
    }
    std::memcpy(out, text.data() + headerEnd, static_cast<std::size_t>(alreadyRead));
    total = alreadyRead;
    while (total < payload)
    {
      if (total == capacity && !grow(std::min<std::uint64_t>(payload, 2 * capacity)))
      {
        return false;
      }
      const std::size_t want = static_cast<std::size_t>(capacity - total);
      const std::size_t got = stream.Read(out + total, want);
      total += got;
      if (got != want)
      {
        diag.Error = !stream.Error().empty()
          ? stream.Error() + ": " + Plural(total, "byte") + " of voxels out of the " +
            std::to_string(payload) + " its header announces (" + Describe(header) + ")"
          : "the file is truncated: its header announces " + Describe(header) + " (" +
            Plural(payload, "byte") + ") but the data holds only " + Plural(total, "byte");
        return false;
      }
    }
    // Decode what follows, so that the gzip checksum and length are verified.
    std::vector<unsigned char> rest(64 * 1024);
    std::size_t trailing = 0;
    while (trailing < MaximumTrailingCheck)
    {
      const std::size_t got = stream.Read(rest.data(), rest.size());
      trailing += got;
      if (got < rest.size())
      {
        break;
      }
    }
    if (!stream.Error().empty())
    {
      diag.Error = stream.Error();
      return false;
    }
    if (trailing > 0)
    {
      diag.Warnings.push_back("data after the voxels announced by the header ignored");
    }
    if (!stream.Note().empty())
    {
      diag.Warnings.push_back(stream.Note());
    }
  }
  if (header.BytesPerValue > 1 && header.BigEndian == IsLittleEndianMachine())
  {
    SwapBytes(out, static_cast<std::size_t>(header.ValueCount()), header.BytesPerValue);
  }
  return true;
}

struct FileCloser
{
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePointer = std::unique_ptr<std::FILE, FileCloser>;

// Opens path and reads it either as plain data or, when it starts with the gzip magic number,
// as a gzip stream (the compressed bytes are loaded first; they are small).
bool ReadFileImpl(
  const std::string& path, Header& header, const Allocator* allocate, Diagnostics& diag)
{
  FilePointer file(std::fopen(path.c_str(), "rb"));
  if (!file)
  {
    diag.Error = "cannot open '" + path + "': " + std::strerror(errno);
    return false;
  }
  std::uint64_t size = 0;
  if (fseeko(file.get(), 0, SEEK_END) != 0 || ftello(file.get()) < 0)
  {
    diag.Error = "cannot find the size of '" + path + "' (not a regular file?)";
    return false;
  }
  size = static_cast<std::uint64_t>(ftello(file.get()));
  std::rewind(file.get());
  unsigned char magic[2] = { 0, 0 };
  const std::size_t got = std::fread(magic, 1, 2, file.get());
  std::rewind(file.get());
  if (size == 0)
  {
    diag.Error = "the file is empty";
    return false;
  }
  if (IsGzip(magic, got))
  {
    if (size > std::numeric_limits<std::size_t>::max() / 2)
    {
      diag.Error = "the compressed file is too large";
      return false;
    }
    // For the header alone, the start of the stream is enough (deflate hardly expands text).
    const std::uint64_t needed =
      allocate ? size : std::min<std::uint64_t>(size, MaximumHeaderSize + (1 << 16));
    std::vector<unsigned char> compressed(static_cast<std::size_t>(needed));
    if (std::fread(compressed.data(), 1, compressed.size(), file.get()) != compressed.size())
    {
      diag.Error = "cannot read '" + path + "'";
      return false;
    }
    file.reset();
    GzipStream stream(compressed.data(), compressed.size());
    return ReadStream(stream, header, allocate, diag);
  }
  FileStream stream(file.get(), size);
  return ReadStream(stream, header, allocate, diag);
}

const char* TypeName(ValueKind kind)
{
  switch (kind)
  {
    case ValueKind::Unsigned:
      return "unsigned fixed";
    case ValueKind::Signed:
      return "signed fixed";
    case ValueKind::Float:
      return "float";
  }
  return "unsigned fixed";
}
} // namespace

std::uint64_t Header::ValueCount() const
{
  return static_cast<std::uint64_t>(this->Dimensions[0]) *
    static_cast<std::uint64_t>(this->Dimensions[1]) *
    static_cast<std::uint64_t>(this->Dimensions[2]) *
    static_cast<std::uint64_t>(this->VectorDimension);
}

std::uint64_t Header::PayloadSize() const
{
  return this->ValueCount() * static_cast<std::uint64_t>(this->BytesPerValue);
}

bool IsLittleEndianMachine()
{
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

bool IsGzip(const void* data, std::size_t size)
{
  const auto* bytes = static_cast<const unsigned char*>(data);
  return size >= 2 && bytes[0] == 0x1f && bytes[1] == 0x8b;
}

std::size_t FindHeaderEnd(const char* data, std::size_t size)
{
  const std::string_view text(data, size);
  if (text.compare(0, Magic.size(), Magic) != 0)
  {
    return 0;
  }
  const std::size_t p = FindTerminator(text.substr(0, std::min(size, MaximumHeaderSize)), 0);
  if (p == std::string_view::npos)
  {
    return 0;
  }
  const std::size_t end = RoundUpToBlock(p + 3);
  return end <= size && end <= MaximumHeaderSize ? end : 0;
}

bool ParseHeader(const char* data, std::size_t size, Header& header, Diagnostics& diag)
{
  header = Header();
  const std::size_t end = FindHeaderEnd(data, size);
  if (end == 0)
  {
    diag.Error = std::string_view(data, size).compare(0, Magic.size(), Magic) != 0
      ? "not an INR image: it does not start with \"#INRIMAGE-4#{\""
      : "the INR header is not closed by a \"##}\" line within " + Plural(size, "byte");
    return false;
  }
  const std::string_view text(data, end);
  const std::size_t close = FindTerminator(text, 0);

  bool seen[11] = {};
  const char* keys[11] = { "XDIM", "YDIM", "ZDIM", "VDIM", "TYPE", "PIXSIZE", "SCALE", "CPU", "VX",
    "VY", "VZ" };
  std::int64_t pixelBits = 0;
  bool haveType = false;

  std::size_t lineStart = text.find('\n') + 1; // after the magic line
  while (lineStart < close)
  {
    std::size_t lineEnd = text.find('\n', lineStart);
    if (lineEnd == std::string_view::npos || lineEnd > close)
    {
      lineEnd = close;
    }
    const std::string_view line = Trim(text.substr(lineStart, lineEnd - lineStart));
    lineStart = lineEnd + 1;
    if (line.empty() || line.front() == '#' || line.find_first_not_of('\0') == line.npos)
    {
      continue; // blank, padding or comment
    }
    const std::size_t equal = line.find('=');
    if (equal == std::string_view::npos)
    {
      diag.Error = "the INR header has a line that is not KEY=VALUE: " + Quote(line);
      return false;
    }
    const std::string_view key = Trim(line.substr(0, equal));
    const std::string_view value = Trim(line.substr(equal + 1));
    int index = -1;
    for (int k = 0; k < 11; ++k)
    {
      if (key == keys[k])
      {
        index = k;
      }
    }
    if (index < 0)
    {
      continue; // other keys (origin, rotation, ...) carry nothing this reader uses
    }
    if (seen[index])
    {
      diag.Error = std::string("the INR header gives ") + keys[index] + " twice";
      return false;
    }
    seen[index] = true;
    if (index <= 3) // XDIM YDIM ZDIM VDIM
    {
      std::int64_t n = 0;
      if (!ParseInteger(value, n) || n < 1 || n > MaximumDimension)
      {
        diag.Error = std::string("the INR header's ") + keys[index] + " is " + Quote(value) +
          ", not a whole number between 1 and " + std::to_string(MaximumDimension);
        return false;
      }
      if (index == 3)
      {
        header.VectorDimension = n;
      }
      else
      {
        header.Dimensions[index] = n;
      }
    }
    else if (index == 4) // TYPE
    {
      if (EqualsNoCase(value, "unsigned fixed"))
      {
        header.Kind = ValueKind::Unsigned;
      }
      else if (EqualsNoCase(value, "signed fixed"))
      {
        header.Kind = ValueKind::Signed;
      }
      else if (EqualsNoCase(value, "float"))
      {
        header.Kind = ValueKind::Float;
      }
      else
      {
        diag.Error = "the INR header's TYPE is " + Quote(value) +
          ": only \"unsigned fixed\", \"signed fixed\" and \"float\" are supported";
        return false;
      }
      haveType = true;
    }
    else if (index == 5) // PIXSIZE, "16 bits"
    {
      std::string_view number = value;
      const std::size_t space = number.find_first_of(" \t");
      std::string_view unit;
      if (space != std::string_view::npos)
      {
        unit = Trim(number.substr(space));
        number = number.substr(0, space);
      }
      if (!ParseInteger(number, pixelBits) || !(unit.empty() || EqualsNoCase(unit, "bits")))
      {
        diag.Error = "the INR header's PIXSIZE is " + Quote(value) + ", not \"<n> bits\"";
        return false;
      }
    }
    else if (index == 6) // SCALE: only meaningful for fixed-point values, always 2**0 in practice
    {
      if (value != "2**0")
      {
        diag.Warnings.push_back("SCALE=" + std::string(value) + " ignored (values read as stored)");
      }
    }
    else if (index == 7) // CPU
    {
      if (EqualsNoCase(value, "decm") || EqualsNoCase(value, "pc") ||
        EqualsNoCase(value, "alpha") || EqualsNoCase(value, "little"))
      {
        header.BigEndian = false;
      }
      else if (EqualsNoCase(value, "sun") || EqualsNoCase(value, "sgi") ||
        EqualsNoCase(value, "big"))
      {
        header.BigEndian = true;
      }
      else
      {
        diag.Error = "the INR header's CPU is " + Quote(value) +
          ": expected decm, pc, alpha (little endian) or sun, sgi (big endian)";
        return false;
      }
    }
    else // VX VY VZ
    {
      double v = 0.0;
      if (!ParseDouble(value, v) || !std::isfinite(v) || v <= 0.0)
      {
        diag.Warnings.push_back(std::string(keys[index]) + "=" + Quote(value) +
          " is not a positive voxel size: 1 used instead");
        v = 1.0;
      }
      header.Spacing[index - 8] = v;
    }
  }

  if (!seen[0] || !seen[1])
  {
    diag.Error = "the INR header lacks XDIM or YDIM";
    return false;
  }
  if (!seen[2])
  {
    header.Dimensions[2] = 1; // a 2-D image
  }
  if (!haveType)
  {
    diag.Error = "the INR header lacks TYPE";
    return false;
  }
  if (header.VectorDimension != 1)
  {
    diag.Error = "VDIM=" + std::to_string(header.VectorDimension) +
      ": images with several values per voxel are not supported (a label image has VDIM=1)";
    return false;
  }
  if (!seen[5])
  {
    if (header.Kind != ValueKind::Float)
    {
      diag.Error = "the INR header lacks PIXSIZE";
      return false;
    }
    pixelBits = 32;
  }
  const bool fixedSize = pixelBits == 8 || pixelBits == 16 || pixelBits == 32 || pixelBits == 64;
  const bool floatSize = pixelBits == 32 || pixelBits == 64;
  if (header.Kind == ValueKind::Float ? !floatSize : !fixedSize)
  {
    diag.Error = "PIXSIZE=" + std::to_string(pixelBits) +
      " bits is not supported for TYPE=" + TypeName(header.Kind) + " (" +
      (header.Kind == ValueKind::Float ? "32 or 64" : "8, 16, 32 or 64") + " bits are)";
    return false;
  }
  header.BytesPerValue = static_cast<int>(pixelBits / 8);

  // The payload must be addressable: check the product without overflowing.
  std::uint64_t bytes = static_cast<std::uint64_t>(header.BytesPerValue);
  for (int axis = 0; axis < 3; ++axis)
  {
    const auto n = static_cast<std::uint64_t>(header.Dimensions[axis]);
    if (bytes > MaximumPayload / n)
    {
      diag.Error =
        "the INR header announces " + Describe(header) + ": far too large to be a real image";
      return false;
    }
    bytes *= n;
  }
  header.HeaderSize = end;
  return true;
}

std::string FormatHeader(const Header& header)
{
  std::string text = std::string(Magic) + "\n";
  const char* axes[3] = { "X", "Y", "Z" };
  for (int axis = 0; axis < 3; ++axis)
  {
    text += std::string(axes[axis]) + "DIM=" + std::to_string(header.Dimensions[axis]) + "\n";
  }
  text += "VDIM=" + std::to_string(header.VectorDimension) + "\n";
  text += std::string("TYPE=") + TypeName(header.Kind) + "\n";
  text += "PIXSIZE=" + std::to_string(8 * header.BytesPerValue) + " bits\n";
  text += std::string("CPU=") + (header.BigEndian ? "sun" : "decm") + "\n";
  for (int axis = 0; axis < 3; ++axis)
  {
    // "%f" like the MARS tools when it is exact, the shortest exact form otherwise.
    const double v = header.Spacing[axis];
    std::string s = ToString(v, true);
    double back = 0.0;
    if (!ParseDouble(s, back) || back != v)
    {
      s = ToString(v, false);
    }
    text += "V" + std::string(axes[axis]) + "=" + s + "\n";
  }
  const std::string close = "##}\n";
  const std::size_t total = RoundUpToBlock(text.size() + close.size());
  text.append(total - text.size() - close.size(), '\n');
  return text + close;
}

void SwapBytes(void* data, std::size_t count, int bytesPerValue)
{
  auto* p = static_cast<unsigned char*>(data);
  const std::size_t n = static_cast<std::size_t>(bytesPerValue);
  if (n < 2)
  {
    return;
  }
  for (std::size_t i = 0; i < count; ++i, p += n)
  {
    std::reverse(p, p + n);
  }
}

bool ReadMemory(
  const void* data, std::size_t size, Header& header, const Allocator& allocate, Diagnostics& diag)
{
  try
  {
    const auto* bytes = static_cast<const unsigned char*>(data);
    if (size == 0)
    {
      diag.Error = "the file is empty";
      return false;
    }
    if (IsGzip(bytes, size))
    {
      GzipStream stream(bytes, size);
      return ReadStream(stream, header, &allocate, diag);
    }
    MemoryStream stream(bytes, size);
    return ReadStream(stream, header, &allocate, diag);
  }
  catch (const std::exception& e)
  {
    diag.Error = std::string("cannot read the image: ") + e.what();
  }
  return false;
}

bool ReadMemory(const void* data, std::size_t size, Header& header,
  std::vector<unsigned char>& values, Diagnostics& diag)
{
  const Allocator allocate = [&values](const Header&, std::uint64_t bytes) -> void*
  {
    values.resize(static_cast<std::size_t>(bytes));
    return values.data();
  };
  return ReadMemory(data, size, header, allocate, diag);
}

bool ReadFileHeader(const std::string& path, Header& header, Diagnostics& diag)
{
  try
  {
    return ReadFileImpl(path, header, nullptr, diag);
  }
  catch (const std::exception& e)
  {
    diag.Error = std::string("cannot read '") + path + "': " + e.what();
  }
  return false;
}

bool ReadFile(const std::string& path, Header& header, const Allocator& allocate, Diagnostics& diag)
{
  try
  {
    return ReadFileImpl(path, header, &allocate, diag);
  }
  catch (const std::exception& e)
  {
    diag.Error = std::string("cannot read '") + path + "': " + e.what();
  }
  return false;
}

bool WriteFile(const std::string& path, const Header& header, const void* values, bool compress,
  int compressionLevel, Diagnostics& diag)
{
  if (header.VectorDimension != 1 || header.Dimensions[0] < 1 || header.Dimensions[1] < 1 ||
    header.Dimensions[2] < 1 ||
    !(header.BytesPerValue == 1 || header.BytesPerValue == 2 || header.BytesPerValue == 4 ||
      header.BytesPerValue == 8) ||
    (header.Kind == ValueKind::Float && header.BytesPerValue < 4))
  {
    diag.Error = "cannot write this image as INR (" + Describe(header) + ")";
    return false;
  }
  try
  {
    const std::string text = FormatHeader(header);
    const std::uint64_t payload = header.PayloadSize();
    const bool swap = header.BytesPerValue > 1 && header.BigEndian == IsLittleEndianMachine();
    // Values go out in pieces, swapped in a scratch buffer when the byte order differs.
    const std::size_t piece = std::size_t(4) << 20;
    std::vector<unsigned char> scratch(swap ? piece : 0);
    const auto* in = static_cast<const unsigned char*>(values);
    // The header, then the values piece by piece, through `write` (gzip or plain file).
    auto writeAll = [&](const auto& write) {
      bool good = write(text.data(), text.size());
      for (std::uint64_t done = 0; good && done < payload;)
      {
        const std::size_t n =
          static_cast<std::size_t>(std::min<std::uint64_t>(piece, payload - done));
        const unsigned char* src = in + done;
        if (swap)
        {
          std::memcpy(scratch.data(), src, n);
          SwapBytes(scratch.data(), n / header.BytesPerValue, header.BytesPerValue);
          src = scratch.data();
        }
        good = write(src, n);
        done += n;
      }
      return good;
    };

    bool ok = true;
    if (compress)
    {
      const int level = std::max(1, std::min(9, compressionLevel));
      const std::string mode = "wb" + std::to_string(level);
      gzFile gz = gzopen(path.c_str(), mode.c_str());
      if (!gz)
      {
        diag.Error = "cannot create '" + path + "': " + std::strerror(errno);
        return false;
      }
      gzbuffer(gz, 1 << 18);
      ok = writeAll([gz](const void* data, std::size_t n) {
        return gzwrite(gz, data, static_cast<unsigned>(n)) == int(n);
      });
      int errnum = Z_OK;
      const std::string gzMessage = ok ? std::string() : gzerror(gz, &errnum);
      ok = (gzclose(gz) == Z_OK) && ok;
      if (!ok)
      {
        diag.Error = "cannot write '" + path + "'" + (gzMessage.empty() ? "" : ": " + gzMessage);
      }
    }
    else
    {
      FilePointer file(std::fopen(path.c_str(), "wb"));
      if (!file)
      {
        diag.Error = "cannot create '" + path + "': " + std::strerror(errno);
        return false;
      }
      std::FILE* f = file.get();
      ok = writeAll([f](const void* data, std::size_t n) { return std::fwrite(data, 1, n, f) == n; });
      ok = (std::fclose(file.release()) == 0) && ok;
      if (!ok)
      {
        diag.Error = "cannot write '" + path + "': " + std::strerror(errno);
      }
    }
    if (!ok)
    {
      std::remove(path.c_str()); // no half-written image left behind
    }
    return ok;
  }
  catch (const std::exception& e)
  {
    diag.Error = std::string("cannot write '") + path + "': " + e.what();
  }
  return false;
}
} // namespace inr
} // namespace tissuemesh
