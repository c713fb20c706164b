/// @file
/// A small CSV reader for goal files: '#' comment lines, one header row, comma-separated cells.
#pragma once

#include <charconv>
#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh::io {

/// A parsed CSV file: column names and rows of cells (text as written, surrounding blanks
/// trimmed). Lines that start with '#' and blank lines are skipped.
class CsvTable {
 public:
  CsvTable(std::string source, std::vector<std::string> header,
           std::vector<std::vector<std::string>> rows, std::vector<Index> lines)
      : source_(std::move(source)),
        header_(std::move(header)),
        rows_(std::move(rows)),
        lines_(std::move(lines)) {}

  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] const std::vector<std::string>& header() const noexcept { return header_; }
  [[nodiscard]] Index num_rows() const noexcept { return static_cast<Index>(rows_.size()); }
  [[nodiscard]] const std::string& cell(Index row, Index col) const {
    return rows_.at(static_cast<std::size_t>(row)).at(static_cast<std::size_t>(col));
  }

  /// Index of a column, or -1 if there is none of that name.
  [[nodiscard]] Index find_column(std::string_view name) const noexcept {
    for (std::size_t i = 0; i < header_.size(); ++i)
      if (header_[i] == name) return static_cast<Index>(i);
    return -1;
  }

  /// Index of a column that must exist.
  /// @throws IoError naming the file and the missing column.
  [[nodiscard]] Index column(std::string_view name) const {
    const Index c = find_column(name);
    if (c < 0) throw IoError(cat(source_, ": no column '", name, "' in the header"));
    return c;
  }

  /// A cell as a finite number.
  /// @throws IoError naming the file, line and column of a cell that is not one.
  [[nodiscard]] double number(Index row, Index col) const {
    const std::string& text = cell(row, col);
    double value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(value))
      throw IoError(cat(source_, ":", lines_[static_cast<std::size_t>(row)], ": column '",
                        header_[static_cast<std::size_t>(col)], "': '", text,
                        "' is not a finite number"));
    return value;
  }

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<Index> lines_;  // 1-based line number of each row, for messages
};

namespace detail {

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

inline std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    cells.emplace_back(trim(line.substr(begin, comma - begin)));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return cells;
}

}  // namespace detail

/// Parses CSV text; `source` names it in error messages.
/// @throws IoError for a missing header, an empty column name, or a row with more cells than
/// the header.
[[nodiscard]] inline CsvTable parse_csv(std::string_view text, const std::string& source) {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<Index> lines;
  Index line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = detail::trim(text.substr(pos, end - pos));
    ++line_no;
    pos = end + 1;
    if (line.empty() || line.front() == '#') continue;
    auto cells = detail::split_csv_line(line);
    if (header.empty()) {
      for (const auto& c : cells)
        if (c.empty())
          throw IoError(cat(source, ":", line_no, ": empty column name in the header"));
      header = std::move(cells);
      continue;
    }
    // Short rows are allowed (their missing cells read as empty, and number() rejects them).
    if (cells.size() > header.size())
      throw IoError(
          cat(source, ":", line_no, ": ", cells.size(), " cells, the header has ", header.size()));
    cells.resize(header.size());
    rows.push_back(std::move(cells));
    lines.push_back(line_no);
  }
  if (header.empty()) throw IoError(cat(source, ": no header row"));
  return CsvTable(source, std::move(header), std::move(rows), std::move(lines));
}

/// Reads and parses a CSV file.
/// @throws IoError naming the file for unreadable or malformed content.
[[nodiscard]] inline CsvTable read_csv(const std::filesystem::path& path) {
  return parse_csv(read_file(path), path.string());
}

}  // namespace gofresh::io
