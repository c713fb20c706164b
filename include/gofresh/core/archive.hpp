/// @file
/// The gofresh binary file container: versioned, checksummed, written atomically (plain file
/// reads and writes are in file.hpp, Rng states in rng_io.hpp).
///
/// Layout (little-endian), container version 2:
///
///     magic "GOFRESH\x1a" (8 bytes) | u32 container version | u32 kind length | kind bytes
///     | u32 payload version | u32 label length | label bytes | u64 payload size
///     | u32 CRC-32 of label and payload | payload
///
/// The label is the writer's own text (a program stores the key of what the file was made
/// from there, so that a file swapped in from another run is recognised; it is empty by
/// default). Version 1 files, without a label, are read as having an empty one.
///
/// Writers build the payload in memory with ByteWriter, then write_archive() writes it to a
/// temporary file in the same folder, flushes it to disk and renames it over the target, so a
/// crash leaves either the old file or the new one, never half of one. read_archive() checks
/// every header field, the size and the checksum before any byte of the payload is used.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "gofresh/core/checksum.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/file.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh {

/// The longest archive label (see write_archive).
inline constexpr std::size_t kMaxArchiveLabel = std::size_t{1} << 24;

namespace detail {

template <class T>
inline constexpr std::uint8_t kScalarCode = 0;
template <>
inline constexpr std::uint8_t kScalarCode<float> = 1;
template <>
inline constexpr std::uint8_t kScalarCode<double> = 2;
template <>
inline constexpr std::uint8_t kScalarCode<std::int32_t> = 3;
template <>
inline constexpr std::uint8_t kScalarCode<std::int64_t> = 4;
template <>
inline constexpr std::uint8_t kScalarCode<std::uint16_t> = 5;
template <>
inline constexpr std::uint8_t kScalarCode<std::uint32_t> = 6;
template <>
inline constexpr std::uint8_t kScalarCode<std::uint8_t> = 7;

inline constexpr char kArchiveMagic[8] = {'G', 'O', 'F', 'R', 'E', 'S', 'H', '\x1a'};
inline constexpr std::uint32_t kContainerVersion = 2;

}  // namespace detail

/// Appends plain values, strings and matrices to an in-memory byte buffer.
class ByteWriter {
 public:
  /// Appends the raw bytes of an arithmetic value.
  template <class T>
  requires std::is_arithmetic_v<T>
  void write(T value) { bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T)); }

  /// Appends `n` raw values.
  template <class T>
  requires std::is_arithmetic_v<T>
  void write_array(const T* data, std::size_t n) {
    bytes_.append(reinterpret_cast<const char*>(data), n * sizeof(T));
  }

  /// Appends a length-prefixed string.
  void write_string(std::string_view s) {
    write<std::uint64_t>(s.size());
    bytes_.append(s);
  }

  /// Appends a dense matrix: scalar code, rows, cols, column-major data.
  template <class Derived>
  void write_matrix(const Eigen::DenseBase<Derived>& m) {
    using T = typename Derived::Scalar;
    static_assert(detail::kScalarCode<T> != 0, "unsupported scalar type");
    const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> dense = m;
    write<std::uint8_t>(detail::kScalarCode<T>);
    write<std::int64_t>(dense.rows());
    write<std::int64_t>(dense.cols());
    write_array(dense.data(), static_cast<std::size_t>(dense.size()));
  }

  [[nodiscard]] const std::string& bytes() const noexcept { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads what ByteWriter wrote, bounds-checking every read. Errors name the source (usually a
/// file path) and the field being read.
class ByteReader {
 public:
  ByteReader(std::string source, std::string bytes)
      : source_(std::move(source)), bytes_(std::move(bytes)) {}

  /// Reads one arithmetic value; `field` names it in errors.
  template <class T>
  requires std::is_arithmetic_v<T>
  [[nodiscard]] T read(std::string_view field) {
    T value;
    std::memcpy(&value, take(sizeof(T), field), sizeof(T));
    return value;
  }

  /// Reads `n` raw values into `out`.
  template <class T>
  requires std::is_arithmetic_v<T>
  void read_array(T* out, std::size_t n, std::string_view field) {
    if (n > remaining() / sizeof(T)) fail(field, "truncated");
    if (n > 0) std::memcpy(out, take(n * sizeof(T), field), n * sizeof(T));
  }

  [[nodiscard]] std::string read_string(std::string_view field) {
    const auto n = read<std::uint64_t>(field);
    if (n > remaining()) fail(field, cat("string of ", n, " bytes runs past the end"));
    return std::string(take(static_cast<std::size_t>(n), field), static_cast<std::size_t>(n));
  }

  /// Reads a matrix of scalar type T written by ByteWriter::write_matrix.
  template <class T>
  [[nodiscard]] Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> read_matrix(
      std::string_view field) {
    const auto code = read<std::uint8_t>(field);
    if (code != detail::kScalarCode<T>)
      fail(field, cat("scalar type code ", int{code}, ", expected ", int{detail::kScalarCode<T>}));
    const auto rows = read<std::int64_t>(field);
    const auto cols = read<std::int64_t>(field);
    if (rows < 0 || cols < 0) fail(field, cat("negative shape ", rows, " x ", cols));
    if (cols != 0 && static_cast<std::uint64_t>(rows) >
                         remaining() / sizeof(T) / static_cast<std::uint64_t>(cols))
      fail(field, cat("shape ", rows, " x ", cols, " runs past the end"));
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> m(rows, cols);
    read_array(m.data(), static_cast<std::size_t>(m.size()), field);
    return m;
  }

  /// Reads a matrix and checks its shape.
  template <class T>
  void read_matrix_into(Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& out,
                        std::string_view field) {
    auto m = read_matrix<T>(field);
    if (m.rows() != out.rows() || m.cols() != out.cols())
      fail(field,
           cat("shape ", m.rows(), " x ", m.cols(), ", expected ", out.rows(), " x ", out.cols()));
    out = std::move(m);
  }

  /// @throws IoError unless every byte was consumed.
  void expect_end() const {
    if (remaining() != 0) fail("end of payload", cat(remaining(), " unexpected trailing bytes"));
  }

  [[nodiscard]] std::size_t remaining() const noexcept { return bytes_.size() - pos_; }
  [[nodiscard]] const std::string& source() const noexcept { return source_; }

  [[noreturn]] void fail(std::string_view field, std::string_view what) const {
    throw IoError(cat(source_, ": ", field, ": ", what));
  }

 private:
  const char* take(std::size_t n, std::string_view field) {
    if (n > remaining()) fail(field, "truncated");
    const char* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }

  std::string source_;
  std::string bytes_;
  std::size_t pos_ = 0;
};

/// Writes a payload of the given kind and version as a gofresh archive (see the file comment).
/// @throws std::invalid_argument for a label over kMaxArchiveLabel bytes.
inline void write_archive(const std::filesystem::path& path, std::string_view kind,
                          std::uint32_t version, const ByteWriter& payload,
                          std::string_view label = {}) {
  GOFRESH_EXPECTS(label.size() <= kMaxArchiveLabel,
                  cat("write_archive: a label of ", label.size(), " bytes is over the ",
                      kMaxArchiveLabel, " allowed"));
  ByteWriter file;
  file.write_array(detail::kArchiveMagic, sizeof detail::kArchiveMagic);
  file.write<std::uint32_t>(detail::kContainerVersion);
  file.write<std::uint32_t>(static_cast<std::uint32_t>(kind.size()));
  file.write_array(kind.data(), kind.size());
  file.write<std::uint32_t>(version);
  file.write<std::uint32_t>(static_cast<std::uint32_t>(label.size()));
  file.write_array(label.data(), label.size());
  file.write<std::uint64_t>(payload.bytes().size());
  file.write<std::uint32_t>(crc32(payload.bytes(), crc32(label)));
  std::string bytes = file.bytes();
  bytes += payload.bytes();
  write_file_atomic(path, bytes);
}

/// Payload of an archive, the version it was written with and its label.
struct Archive {
  std::uint32_t version;
  ByteReader payload;
  std::string label;
};

/// Opens and verifies an archive of the expected kind with a version in [1, max_version].
/// @throws IoError naming the file and the field that is wrong (magic, kind, version, size,
/// checksum).
[[nodiscard]] inline Archive read_archive(const std::filesystem::path& path,
                                          std::string_view expected_kind,
                                          std::uint32_t max_version) {
  ByteReader header(path.string(), read_file(path));
  char magic[8];
  header.read_array(magic, sizeof magic, "magic");
  if (std::memcmp(magic, detail::kArchiveMagic, sizeof magic) != 0)
    header.fail("magic", "not a gofresh file");
  const auto container = header.read<std::uint32_t>("container version");
  if (container < 1 || container > detail::kContainerVersion)
    header.fail("container version",
                cat(container, ", this build reads 1..", detail::kContainerVersion));
  const auto kind_size = header.read<std::uint32_t>("kind");
  if (kind_size > 256) header.fail("kind", cat("length ", kind_size, " is implausible"));
  std::string kind(kind_size, '\0');
  header.read_array(kind.data(), kind_size, "kind");
  if (kind != expected_kind)
    header.fail("kind", cat("'", kind, "', expected '", expected_kind, "'"));
  const auto version = header.read<std::uint32_t>("version");
  if (version == 0 || version > max_version)
    header.fail("version", cat(version, ", this build reads 1..", max_version));
  std::string label;
  if (container >= 2) {
    const auto label_size = header.read<std::uint32_t>("label");
    if (label_size > kMaxArchiveLabel)
      header.fail("label", cat("length ", label_size, " is implausible"));
    label.resize(label_size);
    header.read_array(label.data(), label_size, "label");
  }
  const auto size = header.read<std::uint64_t>("payload size");
  const auto crc = header.read<std::uint32_t>("checksum");
  if (size != header.remaining())
    header.fail("payload size",
                cat("header says ", size, " bytes, file holds ", header.remaining()));
  std::string payload(static_cast<std::size_t>(size), '\0');
  header.read_array(payload.data(), payload.size(), "payload");
  if (crc32(payload, crc32(label)) != crc)
    header.fail("checksum", "payload is corrupted (CRC-32 mismatch)");
  return Archive{version, ByteReader(path.string(), std::move(payload)), std::move(label)};
}

/// The label of an archive (see write_archive) after checking the whole file as read_archive
/// does; empty for files written without one.
/// @throws IoError as read_archive does.
[[nodiscard]] inline std::string archive_label(const std::filesystem::path& path,
                                               std::string_view expected_kind,
                                               std::uint32_t max_version) {
  return read_archive(path, expected_kind, max_version).label;
}

}  // namespace gofresh
