/// @file
/// A small CSV reader for goal files: '#' comment lines, one header row, comma-separated cells.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh::io {

/// A parsed CSV file: column names and rows of cells (text as written, surrounding blanks
/// trimmed). Lines that start with '#' and blank lines are skipped. The cells are views into
/// the file's text, which the table keeps: about 16 bytes per cell beyond the text itself.
class CsvTable {
 public:
  /// Where a cell's text lies in the table's text.
  struct Span {
    std::uint64_t begin = 0;
    std::uint32_t size = 0;
  };

  /// `cells` holds header.size() spans per row, row after row, into `text`.
  CsvTable(std::string source, std::string text, std::vector<std::string> header,
           std::vector<Span> cells, std::vector<Index> lines)
      : source_(std::move(source)),
        text_(std::move(text)),
        header_(std::move(header)),
        cells_(std::move(cells)),
        lines_(std::move(lines)) {}

  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] const std::vector<std::string>& header() const noexcept { return header_; }
  [[nodiscard]] Index num_rows() const noexcept { return static_cast<Index>(lines_.size()); }
  /// The text of a cell (valid as long as the table).
  /// @throws std::out_of_range for a row or column out of range.
  [[nodiscard]] std::string_view cell(Index row, Index col) const {
    if (row < 0 || row >= num_rows() || col < 0 || col >= static_cast<Index>(header_.size()))
      throw std::out_of_range(cat(source_, ": no cell (", row, ", ", col, ")"));
    const Span& c =
        cells_[static_cast<std::size_t>(row) * header_.size() + static_cast<std::size_t>(col)];
    return std::string_view(text_).substr(static_cast<std::size_t>(c.begin), c.size);
  }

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

  /// A cell as a finite number.
  /// @throws IoError naming the file, line and column of a cell that is not one.
  [[nodiscard]] double number(Index row, Index col) const {
    const std::string_view text = cell(row, col);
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
  std::string text_;
  std::vector<std::string> header_;
  std::vector<Span> cells_;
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

// Appends the trimmed cells of `line` (which starts at `offset` in the text) to `cells`;
// returns how many.
inline std::size_t split_csv_line(std::string_view line, std::size_t offset,
                                  std::vector<CsvTable::Span>& cells) {
  std::size_t begin = 0, count = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    const std::string_view raw = line.substr(begin, comma - begin);
    const std::string_view cell = trim(raw);
    cells.push_back({static_cast<std::uint64_t>(offset + begin +
                                                static_cast<std::size_t>(cell.data() - raw.data())),
                     static_cast<std::uint32_t>(cell.size())});
    ++count;
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return count;
}

}  // namespace detail

/// Parses CSV text; `source` names it in error messages.
/// @throws IoError for a missing header, an empty column name, or a row with more cells than
/// the header.
[[nodiscard]] inline CsvTable parse_csv(std::string text, const std::string& source) {
  if (text.size() > std::numeric_limits<std::uint32_t>::max())
    throw IoError(cat(source, ": ", text.size(), " bytes, more than a CSV table holds (4 GiB)"));
  std::vector<std::string> header;
  std::vector<CsvTable::Span> cells;
  std::vector<Index> lines;
  Index line_no = 0;
  std::size_t pos = 0;
  const std::string_view all(text);
  while (pos <= all.size()) {
    std::size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    const std::string_view raw = all.substr(pos, end - pos);
    const std::string_view line = detail::trim(raw);
    const std::size_t offset = pos + static_cast<std::size_t>(line.data() - raw.data());
    ++line_no;
    pos = end + 1;
    if (line.empty() || line.front() == '#') continue;
    if (header.empty()) {
      std::vector<CsvTable::Span> spans;
      detail::split_csv_line(line, offset, spans);
      for (const auto& c : spans) {
        if (c.size == 0)
          throw IoError(cat(source, ":", line_no, ": empty column name in the header"));
        header.emplace_back(all.substr(static_cast<std::size_t>(c.begin), c.size));
      }
      continue;
    }
    // Short rows are allowed (their missing cells read as empty, and number() rejects them).
    const std::size_t count = detail::split_csv_line(line, offset, cells);
    if (count > header.size())
      throw IoError(
          cat(source, ":", line_no, ": ", count, " cells, the header has ", header.size()));
    cells.resize(cells.size() + header.size() - count);
    lines.push_back(line_no);
  }
  if (header.empty()) throw IoError(cat(source, ": no header row"));
  return CsvTable(source, std::move(text), std::move(header), std::move(cells), std::move(lines));
}

/// Reads and parses a CSV file.
/// @throws IoError naming the file for unreadable or malformed content.
[[nodiscard]] inline CsvTable read_csv(const std::filesystem::path& path) {
  return parse_csv(read_file(path), path.string());
}

}  // namespace gofresh::io
