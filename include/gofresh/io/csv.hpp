/// @file
/// A small CSV reader for goal files: '#' comment lines, one header row, comma-separated cells.
/// Files are read as a stream, a row at a time, so memory does not grow with the file; line
/// ends may be LF, CRLF or CR (as spreadsheets write them), and a UTF-8 byte order mark before
/// the header is skipped.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/memory.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh::io {

namespace detail {

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// A cell's text for a message: quoted, and cut after 40 bytes with the full size named, so
/// that a huge cell does not flood the terminal.
inline std::string quoted(std::string_view text) {
  constexpr std::size_t kShown = 40;
  if (text.size() <= kShown) return cat("'", text, "'");
  return cat("'", text.substr(0, kShown), "...' (", text.size(), " bytes)");
}

/// A CSV header and the source it came from: column lookups by name.
class CsvHeader {
 public:
  CsvHeader(std::string source, std::vector<std::string> names)
      : source_(std::move(source)), header_(std::move(names)) {}

  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] const std::vector<std::string>& header() const noexcept { return header_; }

  /// Index of a column, or -1 if there is none of that name.
  [[nodiscard]] Index find_column(std::string_view name) const noexcept {
    for (std::size_t c = 0; c < header_.size(); ++c)
      if (header_[c] == name) return static_cast<Index>(c);
    return -1;
  }

  /// Index of a column that must exist.
  /// @throws IoError naming the file and the missing column.
  [[nodiscard]] Index column(std::string_view name) const {
    const Index c = find_column(name);
    if (c < 0) throw IoError(cat(source_, ": no column '", name, "' in the header"));
    return c;
  }

 protected:
  /// A cell's text as a finite number.
  /// @throws IoError naming the file, line and column of a cell that is not one.
  [[nodiscard]] double parse_number(std::string_view text, Index line, Index col) const {
    double value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(value))
      throw IoError(cat(source_, ":", line, ": column '", header_[static_cast<std::size_t>(col)],
                        "': ", quoted(text), " is not a finite number"));
    return value;
  }

  std::string source_;
  std::vector<std::string> header_;
};

}  // namespace detail

/// Reads a CSV source row by row: the header when it is opened, then one row per next().
/// Lines that start with '#' and blank lines are skipped; cells are trimmed of blanks; a row
/// with fewer cells than the header reads the missing ones as empty.
class CsvReader : public detail::CsvHeader {
 public:
  /// Reads from `in`; `source` names it in messages.
  /// @throws IoError for a missing header, an empty column name, or a read error.
  CsvReader(std::unique_ptr<std::istream> in, std::string source)
      : CsvHeader(std::move(source), {}), in_(std::move(in)) {
    while (read_line()) {
      if (skip()) continue;
      split();
      for (const auto& c : cells_) {
        if (c.empty()) throw IoError(cat(source_, ":", line_, ": empty column name in the header"));
        header_.emplace_back(c);
      }
      return;
    }
    throw IoError(cat(source_, ": no header row"));
  }

  /// Opens a file.
  /// @throws IoError naming the file when it is missing, not a regular file, or malformed.
  [[nodiscard]] static CsvReader open(const std::filesystem::path& path) {
    expect_regular_file(path);
    auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
    if (!*in) throw IoError(cat(path.string(), ": cannot open for reading"));
    return CsvReader(std::move(in), path.string());
  }

  /// The number of rows of a CSV file, read without keeping them (to size what holds them).
  /// @throws IoError as open() and next() do.
  [[nodiscard]] static Index count_rows(const std::filesystem::path& path) {
    CsvReader csv = open(path);
    Index rows = 0;
    while (csv.next()) ++rows;
    return rows;
  }

  /// An empty vector with room for the rows of a CSV file, counted first, so that it never grows
  /// past them (a growing vector peaks at one and a half times its size).
  /// @throws std::invalid_argument when they need more memory than the process may use;
  /// IoError as count_rows().
  template <class T>
  [[nodiscard]] static std::vector<T> vector_for_rows(const std::filesystem::path& path) {
    return vector_with_room<T>(count_rows(path), path.string());
  }

  /// An empty vector with room for `rows` values read from `source` (named with `what` in the
  /// message).
  /// @throws std::invalid_argument when they need more memory than the process may use.
  template <class T>
  [[nodiscard]] static std::vector<T> vector_with_room(Index rows, const std::string& source,
                                                       std::string_view what = "rows") {
    check_memory(static_cast<double>(rows) * sizeof(T), cat(source, ": reading ", rows, " ", what));
    std::vector<T> v;
    v.reserve(static_cast<std::size_t>(rows));
    return v;
  }

  /// Moves to the next row; false at the end of the source.
  /// @throws IoError for a row with more cells than the header, or a read error.
  bool next() {
    while (read_line()) {
      if (skip()) continue;
      split();
      if (cells_.size() > header_.size())
        throw IoError(cat(source_, ":", line_, ": ", cells_.size(), " cells, the header has ",
                          header_.size()));
      cells_.resize(header_.size());
      return true;
    }
    return false;
  }

  /// The 1-based line number of the current row, for messages.
  [[nodiscard]] Index line() const noexcept { return line_; }

  /// The text of a cell of the current row (valid until next()).
  /// @throws std::out_of_range for a column out of range.
  [[nodiscard]] std::string_view cell(Index col) const {
    if (col < 0 || col >= static_cast<Index>(cells_.size()))
      throw std::out_of_range(cat(source_, ":", line_, ": no column ", col));
    return cells_[static_cast<std::size_t>(col)];
  }

  /// A cell of the current row as a finite number.
  /// @throws IoError naming the file, line and column of a cell that is not one.
  [[nodiscard]] double number(Index col) const { return parse_number(cell(col), line_, col); }

 private:
  // The next line into line_text_, without its end (LF, CRLF or CR); false at the end.
  bool read_line() {
    line_text_.clear();
    bool any = false;
    for (;;) {
      const int c = in_->get();
      if (c == std::char_traits<char>::eof()) break;
      any = true;
      if (c == '\n') break;
      if (c == '\r') {
        if (in_->peek() == '\n') in_->get();
        break;
      }
      line_text_.push_back(static_cast<char>(c));
    }
    if (in_->bad()) throw IoError(cat(source_, ": read failed"));
    if (!any) return false;
    ++line_;
    if (line_ == 1 && line_text_.starts_with("\xEF\xBB\xBF")) line_text_.erase(0, 3);
    return true;
  }

  [[nodiscard]] bool skip() const {
    const std::string_view line = detail::trim(line_text_);
    return line.empty() || line.front() == '#';
  }

  void split() {
    cells_.clear();
    const std::string_view line = detail::trim(line_text_);
    std::size_t begin = 0;
    for (;;) {
      const std::size_t comma = line.find(',', begin);
      cells_.push_back(detail::trim(line.substr(begin, comma - begin)));
      if (comma == std::string_view::npos) break;
      begin = comma + 1;
    }
  }

  std::unique_ptr<std::istream> in_;
  std::string line_text_;
  std::vector<std::string_view> cells_;  // into line_text_
  Index line_ = 0;
};

/// A whole CSV table in memory: column names and rows of cells (text as written, surrounding
/// blanks trimmed), as CsvReader reads them. For files of unknown size, read rows with
/// CsvReader instead.
class CsvTable : public detail::CsvHeader {
 public:
  /// Reads every row of `reader`.
  explicit CsvTable(CsvReader reader) : CsvHeader(reader.source(), reader.header()) {
    while (reader.next()) {
      for (Index c = 0; c < static_cast<Index>(header_.size()); ++c)
        cells_.emplace_back(reader.cell(c));
      lines_.push_back(reader.line());
    }
  }

  [[nodiscard]] Index num_rows() const noexcept { return static_cast<Index>(lines_.size()); }
  /// The text of a cell (valid as long as the table).
  /// @throws std::out_of_range for a row or column out of range.
  [[nodiscard]] std::string_view cell(Index row, Index col) const {
    if (row < 0 || row >= num_rows() || col < 0 || col >= static_cast<Index>(header_.size()))
      throw std::out_of_range(cat(source_, ": no cell (", row, ", ", col, ")"));
    return cells_[static_cast<std::size_t>(row) * header_.size() + static_cast<std::size_t>(col)];
  }

  /// A cell as a finite number.
  /// @throws IoError naming the file, line and column of a cell that is not one.
  [[nodiscard]] double number(Index row, Index col) const {
    return parse_number(cell(row, col), lines_[static_cast<std::size_t>(row)], col);
  }

 private:
  std::vector<std::string> cells_;
  std::vector<Index> lines_;  // 1-based line number of each row, for messages
};

/// Parses CSV text; `source` names it in error messages.
/// @throws IoError for a missing header, an empty column name, or a row with more cells than
/// the header.
[[nodiscard]] inline CsvTable parse_csv(std::string text, const std::string& source) {
  return CsvTable(CsvReader(std::make_unique<std::istringstream>(std::move(text)), source));
}

/// Reads and parses a whole CSV file.
/// @throws IoError naming the file for unreadable or malformed content.
[[nodiscard]] inline CsvTable read_csv(const std::filesystem::path& path) {
  return CsvTable(CsvReader::open(path));
}

}  // namespace gofresh::io
