/// @file
/// Reading and writing NumPy `.npy` arrays (format versions 1.0, 2.0 and 3.0, C order).
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh::io {

/// Element types an .npy array may hold here.
enum class DType : std::uint8_t {
  kBool,
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat32,
  kFloat64
};

/// Size in bytes of one element.
[[nodiscard]] constexpr std::size_t dtype_size(DType t) noexcept {
  switch (t) {
    case DType::kBool:
    case DType::kInt8:
    case DType::kUInt8:
      return 1;
    case DType::kInt16:
    case DType::kUInt16:
      return 2;
    case DType::kInt32:
    case DType::kUInt32:
    case DType::kFloat32:
      return 4;
    case DType::kInt64:
    case DType::kUInt64:
    case DType::kFloat64:
      return 8;
  }
  return 0;
}

/// NumPy's name of a dtype ('<f4' and so on).
[[nodiscard]] constexpr std::string_view dtype_descr(DType t) noexcept {
  switch (t) {
    case DType::kBool:
      return "|b1";
    case DType::kInt8:
      return "|i1";
    case DType::kUInt8:
      return "|u1";
    case DType::kInt16:
      return "<i2";
    case DType::kUInt16:
      return "<u2";
    case DType::kInt32:
      return "<i4";
    case DType::kUInt32:
      return "<u4";
    case DType::kInt64:
      return "<i8";
    case DType::kUInt64:
      return "<u8";
    case DType::kFloat32:
      return "<f4";
    case DType::kFloat64:
      return "<f8";
  }
  return "";
}

/// The DType of a C++ element type.
template <class T>
[[nodiscard]] constexpr DType dtype_of() noexcept {
  if constexpr (std::is_same_v<T, bool>)
    return DType::kBool;
  else if constexpr (std::is_same_v<T, std::int8_t>)
    return DType::kInt8;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return DType::kUInt8;
  else if constexpr (std::is_same_v<T, std::int16_t>)
    return DType::kInt16;
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return DType::kUInt16;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return DType::kInt32;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return DType::kUInt32;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return DType::kInt64;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return DType::kUInt64;
  else if constexpr (std::is_same_v<T, float>)
    return DType::kFloat32;
  else {
    static_assert(std::is_same_v<T, double>, "unsupported element type");
    return DType::kFloat64;
  }
}

/// An n-dimensional array in C (row-major) order, as stored in an .npy file.
///
/// A C-order array of shape (N, d) has the memory layout of a column-major d x N matrix, i.e.
/// gofresh's `dim x batch` convention: as_matrix() gives that matrix without reordering.
struct NpyArray {
  DType dtype = DType::kFloat32;
  std::vector<Index> shape;
  std::string data;  ///< raw little-endian bytes, product(shape) * dtype_size(dtype) of them

  [[nodiscard]] Index size() const noexcept {
    Index n = 1;
    for (const Index d : shape) n *= d;
    return n;
  }

  /// Builds an array from a column-major `dim x n` matrix, stored with shape (n, dim) — or (n,)
  /// when `as_vector` (then the matrix must have one row).
  template <class Derived>
  [[nodiscard]] static NpyArray from_matrix(const Eigen::MatrixBase<Derived>& m,
                                            bool as_vector = false) {
    using T = typename Derived::Scalar;
    const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> dense = m;
    NpyArray a;
    a.dtype = dtype_of<T>();
    if (as_vector) {
      GOFRESH_EXPECTS(dense.rows() == 1,
                      cat("NpyArray::from_matrix: a vector needs 1 row, got ", dense.rows()));
      a.shape = {dense.cols()};
    } else {
      a.shape = {dense.cols(), dense.rows()};
    }
    a.data.assign(reinterpret_cast<const char*>(dense.data()),
                  static_cast<std::size_t>(dense.size()) * sizeof(T));
    return a;
  }

  /// The array as a column-major matrix of T with `shape[1..]` flattened into rows and
  /// shape[0] columns (a 1-D array gives a 1 x n matrix; a 0-D one 1 x 1). Integer, bool and
  /// float types convert to T.
  /// @throws IoError (prefixed by `name`) if a value cannot be represented.
  template <class T>
  [[nodiscard]] Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> as_matrix(
      std::string_view name = "array") const {
    const Index cols = shape.empty() ? 1 : shape[0];
    const Index rows = cols == 0 ? 0 : size() / cols;
    Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> m(shape.size() <= 1 ? 1 : rows,
                                                       shape.size() <= 1 ? size() : cols);
    const char* p = data.data();
    auto convert = [&](auto tag) {
      using U = decltype(tag);
      if constexpr (std::is_same_v<U, T>) {
        if (m.size() > 0) std::memcpy(m.data(), p, static_cast<std::size_t>(m.size()) * sizeof(T));
        return;
      }
      for (Index i = 0; i < m.size(); ++i) {
        U v;
        std::memcpy(&v, p + static_cast<std::size_t>(i) * sizeof(U), sizeof(U));
        m.data()[i] = static_cast<T>(v);
      }
    };
    switch (dtype) {
      case DType::kBool: {
        for (Index i = 0; i < m.size(); ++i) {
          const auto b = static_cast<unsigned char>(p[i]);
          if (b > 1) throw IoError(cat(name, ": bool entry ", i, " holds byte ", int{b}));
          m.data()[i] = static_cast<T>(b);
        }
        break;
      }
      case DType::kInt8:
        convert(std::int8_t{});
        break;
      case DType::kUInt8:
        convert(std::uint8_t{});
        break;
      case DType::kInt16:
        convert(std::int16_t{});
        break;
      case DType::kUInt16:
        convert(std::uint16_t{});
        break;
      case DType::kInt32:
        convert(std::int32_t{});
        break;
      case DType::kUInt32:
        convert(std::uint32_t{});
        break;
      case DType::kInt64:
        convert(std::int64_t{});
        break;
      case DType::kUInt64:
        convert(std::uint64_t{});
        break;
      case DType::kFloat32:
        convert(float{});
        break;
      case DType::kFloat64:
        convert(double{});
        break;
    }
    return m;
  }
};

namespace detail {

// Minimal parser for the Python-literal header dict of an .npy file.
class NpyHeaderParser {
 public:
  NpyHeaderParser(std::string_view text, std::string_view source) : s_(text), source_(source) {}

  NpyArray parse() {
    NpyArray a;
    bool have_descr = false, have_order = false, have_shape = false;
    skip_space();
    expect('{');
    while (true) {
      skip_space();
      if (peek() == '}') break;
      const std::string key = parse_string();
      skip_space();
      expect(':');
      skip_space();
      if (key == "descr") {
        a.dtype = parse_descr(parse_string());
        have_descr = true;
      } else if (key == "fortran_order") {
        if (consume("False")) {
        } else if (consume("True")) {
          fail("fortran_order is True; only C-order arrays are supported");
        } else {
          fail("fortran_order must be True or False");
        }
        have_order = true;
      } else if (key == "shape") {
        a.shape = parse_shape();
        have_shape = true;
      } else {
        fail(cat("unexpected header key '", key, "'"));
      }
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      skip_space();
      if (peek() != '}') fail("expected ',' or '}' in header");
    }
    if (!have_descr || !have_order || !have_shape)
      fail("header lacks one of 'descr', 'fortran_order', 'shape'");
    return a;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(cat(source_, ": .npy header: ", what));
  }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void skip_space() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
  }
  void expect(char c) {
    if (peek() != c) fail(cat("expected '", c, "'"));
    ++pos_;
  }
  bool consume(std::string_view word) {
    if (s_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }
  std::string parse_string() {
    const char quote = peek();
    if (quote != '\'' && quote != '"') fail("expected a quoted string");
    ++pos_;
    const auto end = s_.find(quote, pos_);
    if (end == std::string_view::npos) fail("unterminated string");
    std::string out(s_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return out;
  }
  std::vector<Index> parse_shape() {
    expect('(');
    std::vector<Index> shape;
    while (true) {
      skip_space();
      if (peek() == ')') break;
      std::uint64_t v = 0;
      bool any = false;
      while (peek() >= '0' && peek() <= '9') {
        const auto digit = static_cast<std::uint64_t>(peek() - '0');
        if (v > (static_cast<std::uint64_t>(std::numeric_limits<Index>::max()) - digit) / 10)
          fail("shape entry overflows");
        v = v * 10 + digit;
        ++pos_;
        any = true;
      }
      if (!any) fail("shape entries must be non-negative integers");
      if (shape.size() >= 32) fail("more than 32 dimensions");
      shape.push_back(static_cast<Index>(v));
      skip_space();
      if (peek() == ',')
        ++pos_;
      else if (peek() != ')')
        fail("expected ',' or ')' in shape");
    }
    ++pos_;
    return shape;
  }
  DType parse_descr(const std::string& d) const {
    if (d.size() < 3) fail(cat("unsupported dtype '", d, "'"));
    const char order = d[0];
    const std::string kind = d.substr(1);
    if (order == '>' && kind != "b1" && kind != "i1" && kind != "u1")
      fail(cat("big-endian dtype '", d, "' is not supported"));
    if (order != '<' && order != '|' && order != '=' && order != '>')
      fail(cat("unsupported dtype '", d, "'"));
    static constexpr std::pair<std::string_view, DType> kKinds[] = {
        {"b1", DType::kBool},    {"i1", DType::kInt8},    {"u1", DType::kUInt8},
        {"i2", DType::kInt16},   {"u2", DType::kUInt16},  {"i4", DType::kInt32},
        {"u4", DType::kUInt32},  {"i8", DType::kInt64},   {"u8", DType::kUInt64},
        {"f4", DType::kFloat32}, {"f8", DType::kFloat64},
    };
    for (const auto& [name, t] : kKinds)
      if (kind == name) return t;
    fail(cat("unsupported dtype '", d, "'"));
  }

  std::string_view s_;
  std::string_view source_;
  std::size_t pos_ = 0;
};

}  // namespace detail

/// Parses the bytes of an .npy file, taking them over (the data is not copied again).
/// `source` names the file (and entry) in errors.
/// @throws IoError for a bad magic string, version, header, dtype, or a data size that does
/// not match the shape.
[[nodiscard]] inline NpyArray parse_npy(std::string&& file, std::string_view source) {
  const std::string_view bytes = file;
  auto fail = [&](const std::string& what) -> void { throw IoError(cat(source, ": ", what)); };
  if (bytes.size() < 10 || bytes.substr(0, 6) != std::string_view("\x93NUMPY", 6))
    fail("not an .npy file (bad magic string)");
  const auto major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0;
  std::size_t header_start = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) |
                 (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail("truncated .npy header");
    for (int k = 0; k < 4; ++k)
      header_len |= static_cast<std::size_t>(
                        static_cast<unsigned char>(bytes[8 + static_cast<std::size_t>(k)]))
                    << (8 * k);
    header_start = 12;
  } else {
    fail(cat("unsupported .npy format version ", int{major}));
  }
  if (header_len > bytes.size() - header_start) fail("truncated .npy header");
  NpyArray a = detail::NpyHeaderParser(bytes.substr(header_start, header_len), source).parse();
  std::uint64_t count = 1;
  for (const Index d : a.shape) {
    if (d != 0 && count > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(d))
      fail("shape overflows");
    count *= static_cast<std::uint64_t>(d);
  }
  const std::size_t data_start = header_start + header_len;
  const std::uint64_t available = bytes.size() - data_start;
  if (count > available / dtype_size(a.dtype) || count * dtype_size(a.dtype) != available)
    fail(cat("data holds ", available, " bytes, shape and dtype need ", count, " x ",
             dtype_size(a.dtype)));
  file.erase(0, data_start);
  a.data = std::move(file);
  return a;
}

/// Parses the bytes of an .npy file (copying them).
[[nodiscard]] inline NpyArray parse_npy(std::string_view bytes, std::string_view source) {
  return parse_npy(std::string(bytes), source);
}

/// Serialises an array as an .npy file (format 1.0, header padded to 64 bytes, as NumPy does).
/// @throws std::invalid_argument if the data size does not match the shape.
[[nodiscard]] inline std::string serialize_npy(const NpyArray& a) {
  GOFRESH_EXPECTS(static_cast<std::size_t>(a.size()) * dtype_size(a.dtype) == a.data.size(),
                  cat("serialize_npy: ", a.data.size(), " data bytes do not match the shape"));
  std::string shape = "(";
  for (std::size_t i = 0; i < a.shape.size(); ++i) shape += std::to_string(a.shape[i]) + ", ";
  if (a.shape.size() > 1) shape.resize(shape.size() - 2);
  if (a.shape.size() == 1) shape.resize(shape.size() - 1);
  shape += ")";
  std::string header = cat("{'descr': '", dtype_descr(a.dtype),
                           "', 'fortran_order': False, 'shape': ", shape, ", }");
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  GOFRESH_EXPECTS(header.size() <= 65535, "serialize_npy: header too long for format 1.0");
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xFF);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out += a.data;
  return out;
}

}  // namespace gofresh::io
