/// @file
/// NumPy `.npz` archives: read what np.savez / np.savez_compressed write, and write files
/// np.load reads.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/io/npy.hpp"
#include "gofresh/io/zip.hpp"

namespace gofresh::io {

/// The arrays of an .npz file by name (without the ".npy" suffix).
class Npz {
 public:
  Npz() = default;
  explicit Npz(std::string source) : source_(std::move(source)) {}

  /// Adds or replaces an array.
  void set(const std::string& name, NpyArray array) { arrays_[name] = std::move(array); }

  [[nodiscard]] bool contains(const std::string& name) const { return arrays_.count(name) != 0; }

  /// The array called `name`.
  /// @throws IoError naming the file and the missing entry.
  [[nodiscard]] const NpyArray& at(const std::string& name) const {
    const auto it = arrays_.find(name);
    if (it == arrays_.end()) throw IoError(cat(source_, ": no entry '", name, "'"));
    return it->second;
  }

  /// The array `name` with its shape checked: `ndim` dimensions, and any `expected` entry that
  /// is not -1 equal to the actual size.
  /// @throws IoError naming the file and entry.
  [[nodiscard]] const NpyArray& at(const std::string& name, std::vector<Index> expected) const {
    const NpyArray& a = at(name);
    bool ok = a.shape.size() == expected.size();
    for (std::size_t i = 0; ok && i < expected.size(); ++i)
      ok = expected[i] == -1 || expected[i] == a.shape[i];
    if (!ok) {
      std::string want = "(";
      for (const Index d : expected) want += (d == -1 ? std::string("*") : std::to_string(d)) + ",";
      std::string got = "(";
      for (const Index d : a.shape) got += std::to_string(d) + ",";
      throw IoError(
          cat(source_, ": entry '", name, "' has shape ", got, "), expected ", want, ")"));
    }
    return a;
  }

  [[nodiscard]] const std::map<std::string, NpyArray>& arrays() const noexcept { return arrays_; }
  [[nodiscard]] const std::string& source() const noexcept { return source_; }

 private:
  std::string source_;
  std::map<std::string, NpyArray> arrays_;
};

/// Parses an .npz archive held in memory.
/// @throws IoError naming `source` and the entry at fault.
[[nodiscard]] inline Npz parse_npz(std::string_view bytes, const std::string& source) {
  const std::vector<ZipEntry> entries = list_zip(bytes, source);
  std::vector<NpyArray> arrays(entries.size());
  // Members are independent: inflate and parse them in parallel.
  parallel_for(static_cast<Index>(entries.size()), [&](Index i) {
    const ZipEntry& entry = entries[static_cast<std::size_t>(i)];
    arrays[static_cast<std::size_t>(i)] = parse_npy(extract_zip_entry(bytes, entry, source),
                                                    cat(source, ": entry '", entry.name, "'"));
  });
  Npz npz(source);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    std::string name = entries[i].name;
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0)
      name.resize(name.size() - 4);
    npz.set(name, std::move(arrays[i]));
  }
  return npz;
}

/// Reads an .npz file.
/// @throws IoError naming the file and entry on any problem.
[[nodiscard]] inline Npz read_npz(const std::filesystem::path& path) {
  return parse_npz(read_file(path), path.string());
}

/// Writes an .npz file atomically, deflated when `compress` (like np.savez_compressed).
inline void write_npz(const std::filesystem::path& path, const Npz& npz, bool compress = false) {
  std::vector<ZipMember> members;
  for (const auto& [name, array] : npz.arrays())
    members.push_back({name + ".npy", serialize_npy(array)});
  write_file_atomic(path, build_zip(members, compress));
}

}  // namespace gofresh::io
