/// @file
/// Minimal zip archives: what NumPy's savez / savez_compressed write (stored and deflate
/// entries, zip64 extensions) and what np.load reads.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "gofresh/core/checksum.hpp"
#include "gofresh/core/config.hpp"

namespace gofresh::io {

/// One member of a zip archive.
struct ZipEntry {
  std::string name;
  std::uint16_t method = 0;  ///< 0 stored, 8 deflate
  std::uint32_t crc = 0;
  std::uint64_t compressed_size = 0;
  std::uint64_t size = 0;
  std::uint64_t data_offset = 0;  ///< start of the member's data in the archive
};

/// The largest expansion of a deflate stream (its output per input byte, about 1032).
inline constexpr std::uint64_t kMaxDeflateRatio = 1032;

namespace detail {

inline std::uint16_t le16(std::string_view b, std::size_t at) {
  return static_cast<std::uint16_t>(static_cast<unsigned char>(b[at]) |
                                    (static_cast<unsigned char>(b[at + 1]) << 8));
}
inline std::uint32_t le32(std::string_view b, std::size_t at) {
  return static_cast<std::uint32_t>(le16(b, at)) |
         (static_cast<std::uint32_t>(le16(b, at + 2)) << 16);
}
inline std::uint64_t le64(std::string_view b, std::size_t at) {
  return static_cast<std::uint64_t>(le32(b, at)) |
         (static_cast<std::uint64_t>(le32(b, at + 4)) << 32);
}
inline void put16(std::string& out, std::uint32_t v) {
  out += static_cast<char>(v & 0xFF);
  out += static_cast<char>((v >> 8) & 0xFF);
}
inline void put32(std::string& out, std::uint32_t v) {
  put16(out, v & 0xFFFF);
  put16(out, v >> 16);
}

}  // namespace detail

/// Lists the members of a zip archive held in memory, checking every offset and size against
/// the archive's bounds. `source` names the file in errors.
/// @throws IoError for a malformed or truncated archive, encrypted or unsupported members.
[[nodiscard]] inline std::vector<ZipEntry> list_zip(std::string_view zip, std::string_view source) {
  using detail::le16;
  using detail::le32;
  using detail::le64;
  auto fail = [&](const std::string& what) { throw IoError(cat(source, ": zip: ", what)); };
  constexpr std::size_t kEocd = 22;
  if (zip.size() < kEocd) fail("file too short to be a zip archive");
  // The end-of-central-directory record sits in the last 22 + 65535 bytes.
  std::size_t eocd = std::string_view::npos;
  const std::size_t lowest = zip.size() > kEocd + 65535 ? zip.size() - kEocd - 65535 : 0;
  for (std::size_t p = zip.size() - kEocd + 1; p-- > lowest;)
    if (le32(zip, p) == 0x06054b50U) {
      eocd = p;
      break;
    }
  if (eocd == std::string_view::npos) fail("no end-of-central-directory record (truncated?)");
  std::uint64_t count = le16(zip, eocd + 10);
  std::uint64_t cd_size = le32(zip, eocd + 12);
  std::uint64_t cd_offset = le32(zip, eocd + 16);
  if (count == 0xFFFF || cd_size == 0xFFFFFFFFU || cd_offset == 0xFFFFFFFFU) {
    // zip64: the locator precedes the EOCD and points at the zip64 EOCD record.
    if (eocd < 20 || le32(zip, eocd - 20) != 0x07064b50U) fail("missing zip64 locator");
    const std::uint64_t z64 = le64(zip, eocd - 12);
    if (zip.size() < 56 || z64 > zip.size() - 56 ||
        le32(zip, static_cast<std::size_t>(z64)) != 0x06064b50U)
      fail("bad zip64 end-of-central-directory record");
    count = le64(zip, static_cast<std::size_t>(z64) + 32);
    cd_size = le64(zip, static_cast<std::size_t>(z64) + 40);
    cd_offset = le64(zip, static_cast<std::size_t>(z64) + 48);
  }
  if (cd_offset > zip.size() || cd_size > zip.size() - cd_offset)
    fail("central directory lies outside the file");
  if (count > cd_size / 46) fail(cat("central directory too small for ", count, " entries"));
  std::vector<ZipEntry> entries;
  std::size_t p = static_cast<std::size_t>(cd_offset);
  const std::size_t cd_end = static_cast<std::size_t>(cd_offset + cd_size);
  for (std::uint64_t i = 0; i < count; ++i) {
    if (p + 46 > cd_end || le32(zip, p) != 0x02014b50U)
      fail(cat("bad central directory entry ", i));
    ZipEntry e;
    const std::uint16_t flags = le16(zip, p + 8);
    e.method = le16(zip, p + 10);
    e.crc = le32(zip, p + 16);
    e.compressed_size = le32(zip, p + 20);
    e.size = le32(zip, p + 24);
    const std::size_t name_len = le16(zip, p + 28);
    const std::size_t extra_len = le16(zip, p + 30);
    const std::size_t comment_len = le16(zip, p + 32);
    std::uint64_t local = le32(zip, p + 42);
    if (p + 46 + name_len + extra_len + comment_len > cd_end)
      fail(cat("central directory entry ", i, " runs past the directory"));
    e.name.assign(zip.substr(p + 46, name_len));
    if (flags & 1U) fail(cat("entry '", e.name, "' is encrypted"));
    if (e.method != 0 && e.method != 8)
      fail(cat("entry '", e.name, "' uses compression method ", e.method,
               " (only stored and deflate are supported)"));
    // zip64 extra field: the 64-bit values appear in order for the fields saturated above.
    std::size_t x = p + 46 + name_len;
    const std::size_t x_end = x + extra_len;
    while (x + 4 <= x_end) {
      const std::uint16_t id = le16(zip, x);
      const std::size_t len = le16(zip, x + 2);
      if (x + 4 + len > x_end) fail(cat("entry '", e.name, "': bad extra field"));
      if (id == 0x0001) {
        std::size_t q = x + 4;
        auto take = [&](std::uint64_t& field) {
          if (q + 8 > x + 4 + len) fail(cat("entry '", e.name, "': short zip64 field"));
          field = le64(zip, q);
          q += 8;
        };
        if (e.size == 0xFFFFFFFFU) take(e.size);
        if (e.compressed_size == 0xFFFFFFFFU) take(e.compressed_size);
        if (local == 0xFFFFFFFFU) take(local);
      }
      x += 4 + len;
    }
    if (zip.size() < 30 || local > zip.size() - 30 ||
        le32(zip, static_cast<std::size_t>(local)) != 0x04034b50U)
      fail(cat("entry '", e.name, "': bad local header"));
    const std::size_t lp = static_cast<std::size_t>(local);
    const std::size_t local_name_len = le16(zip, lp + 26);
    e.data_offset = local + 30 + local_name_len + le16(zip, lp + 28);
    // The local header must agree with the central directory (as Python's zipfile checks).
    if (lp + 30 + local_name_len > zip.size() ||
        zip.substr(lp + 30, local_name_len) != std::string_view(e.name))
      fail(cat("entry '", e.name, "': local header names a different file"));
    if (le16(zip, lp + 8) != e.method)
      fail(cat("entry '", e.name, "': local header disagrees on the compression method"));
    if ((le16(zip, lp + 6) & 8U) == 0) {
      // Without a data descriptor the local sizes and CRC are final; zip64 saturates them.
      const std::uint32_t lcrc = le32(zip, lp + 14);
      const std::uint32_t lcsize = le32(zip, lp + 18);
      const std::uint32_t lsize = le32(zip, lp + 22);
      if (lcrc != e.crc || (lcsize != 0xFFFFFFFFU && lcsize != e.compressed_size) ||
          (lsize != 0xFFFFFFFFU && lsize != e.size))
        fail(cat("entry '", e.name, "': local header disagrees with the central directory"));
    }
    if (e.data_offset > zip.size() || e.compressed_size > zip.size() - e.data_offset)
      fail(cat("entry '", e.name, "': data runs past the end of the file (truncated?)"));
    if (e.method == 0 && e.compressed_size != e.size)
      fail(cat("entry '", e.name, "': stored entry with differing sizes"));
    entries.push_back(std::move(e));
    p += 46 + name_len + extra_len + comment_len;
  }
  return entries;
}

/// Extracts one member (inflating it if needed) and checks its size and CRC-32.
/// @throws IoError naming the source and the entry on any inconsistency.
[[nodiscard]] inline std::string extract_zip_entry(std::string_view zip, const ZipEntry& e,
                                                   std::string_view source) {
  auto fail = [&](const std::string& what) {
    throw IoError(cat(source, ": entry '", e.name, "': ", what));
  };
  // Deflate expands at most 1032:1, so a larger declared size is a lie; and memory grows with
  // what actually inflates, never with what the header declares.
  if (e.method == 8 && e.size > e.compressed_size * kMaxDeflateRatio + 1024)
    fail(cat("declares ", e.size, " bytes, more than its ", e.compressed_size,
             " compressed bytes can inflate to"));
  const std::string_view packed = zip.substr(static_cast<std::size_t>(e.data_offset),
                                             static_cast<std::size_t>(e.compressed_size));
  std::string out;
  auto grow = [&](std::size_t size) {
    try {
      out.resize(size);
    } catch (const std::bad_alloc&) {
      fail(cat("out of memory for its ", e.size, " bytes"));
    } catch (const std::length_error&) {
      fail(cat("out of memory for its ", e.size, " bytes"));
    }
  };
  if (e.method == 0) {
    grow(packed.size());
    std::copy(packed.begin(), packed.end(), out.begin());
  } else {
    constexpr std::size_t kFirst = std::size_t{1} << 24;
    grow(static_cast<std::size_t>(std::min<std::uint64_t>(e.size, kFirst)));
    z_stream zs{};
    if (inflateInit2(&zs, -MAX_WBITS) != Z_OK) fail("zlib initialisation failed");
    std::size_t in_done = 0;
    std::size_t out_done = 0;
    int rc = Z_OK;
    // zlib counts in 32-bit units: feed large members in pieces.
    constexpr std::size_t kPiece = 1U << 30;
    while (rc == Z_OK) {
      if (out_done == out.size() && out.size() < e.size)
        grow(static_cast<std::size_t>(std::min<std::uint64_t>(e.size, 2 * out.size())));
      zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(packed.data() + in_done));
      zs.avail_in = static_cast<uInt>(std::min(kPiece, packed.size() - in_done));
      zs.next_out = reinterpret_cast<Bytef*>(out.data() + out_done);
      zs.avail_out = static_cast<uInt>(std::min(kPiece, out.size() - out_done));
      const uInt in_before = zs.avail_in;
      const uInt out_before = zs.avail_out;
      rc = inflate(&zs, Z_NO_FLUSH);
      in_done += in_before - zs.avail_in;
      out_done += out_before - zs.avail_out;
      if (rc == Z_OK && in_before == zs.avail_in && out_before == zs.avail_out) rc = Z_BUF_ERROR;
    }
    inflateEnd(&zs);
    if (rc != Z_STREAM_END) fail(cat("corrupt deflate stream (zlib error ", rc, ")"));
    if (out_done != e.size) fail(cat("inflated to ", out_done, " bytes, expected ", e.size));
  }
  if (out.size() != e.size) fail("size mismatch");
  if (crc32(out) != e.crc) fail("CRC-32 mismatch (corrupted data)");
  return out;
}

/// A member to be written by build_zip.
struct ZipMember {
  std::string name;
  std::string data;
};

/// Builds a zip archive in memory with every member stored (`compress` false) or deflated.
/// @throws std::invalid_argument if the archive would need zip64 (4 GiB or more).
[[nodiscard]] inline std::string build_zip(const std::vector<ZipMember>& members, bool compress) {
  using detail::put16;
  using detail::put32;
  std::string out;
  std::string directory;
  for (const auto& m : members) {
    std::string packed;
    if (compress) {
      z_stream zs{};
      GOFRESH_EXPECTS(deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -MAX_WBITS, 8,
                                   Z_DEFAULT_STRATEGY) == Z_OK,
                      "build_zip: zlib initialisation failed");
      GOFRESH_EXPECTS(m.data.size() < (std::size_t{1} << 32),
                      cat("build_zip: member '", m.name, "' too large"));
      packed.resize(deflateBound(&zs, static_cast<uLong>(m.data.size())));
      zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(m.data.data()));
      zs.avail_in = static_cast<uInt>(m.data.size());
      zs.next_out = reinterpret_cast<Bytef*>(packed.data());
      zs.avail_out = static_cast<uInt>(packed.size());
      const int rc = deflate(&zs, Z_FINISH);
      packed.resize(zs.total_out);
      deflateEnd(&zs);
      GOFRESH_EXPECTS(rc == Z_STREAM_END, cat("build_zip: deflate failed for '", m.name, "'"));
    }
    const std::string& body = compress ? packed : m.data;
    GOFRESH_EXPECTS(out.size() + body.size() + m.name.size() + 30 < 0xFFFFFFFFULL,
                    "build_zip: archive of 4 GiB or more would need zip64");
    const std::uint32_t crc = crc32(m.data);
    const auto offset = static_cast<std::uint32_t>(out.size());
    const std::uint32_t method = compress ? 8 : 0;
    auto common = [&](std::string& h) {
      put16(h, 20);  // version needed: 2.0
      put16(h, 0);   // flags
      put16(h, method);
      put16(h, 0);     // mod time
      put16(h, 0x21);  // mod date: 1980-01-01
      put32(h, crc);
      put32(h, static_cast<std::uint32_t>(body.size()));
      put32(h, static_cast<std::uint32_t>(m.data.size()));
      put16(h, static_cast<std::uint32_t>(m.name.size()));
      put16(h, 0);  // extra length
    };
    put32(out, 0x04034b50U);
    common(out);
    out += m.name;
    out += body;
    put32(directory, 0x02014b50U);
    put16(directory, 20);  // version made by
    common(directory);
    put16(directory, 0);  // comment length
    put16(directory, 0);  // disk number
    put16(directory, 0);  // internal attributes
    put32(directory, 0);  // external attributes
    put32(directory, offset);
    directory += m.name;
  }
  GOFRESH_EXPECTS(members.size() < 0xFFFF, "build_zip: too many members");
  const auto cd_offset = static_cast<std::uint32_t>(out.size());
  out += directory;
  put32(out, 0x06054b50U);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint32_t>(members.size()));
  put16(out, static_cast<std::uint32_t>(members.size()));
  put32(out, static_cast<std::uint32_t>(directory.size()));
  put32(out, cd_offset);
  put16(out, 0);
  return out;
}

}  // namespace gofresh::io
