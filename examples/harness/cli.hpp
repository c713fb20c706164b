// Shared plumbing of the example programs: error reporting and JSON output.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

#include <gofresh/core/archive.hpp>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#endif

namespace gofresh::examples {

/// Runs `body` and turns any exception into a message on stderr and exit code 1.
template <class Body>
int run_main(const char* program, Body&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

/// A config struct as JSON, every field that its for_each_field names (enums as numbers): the
/// cache keys are made of these, so no setting can be left out of them.
template <class Config>
nlohmann::json config_json(const Config& c) {
  nlohmann::json j = nlohmann::json::object();
  for_each_field(c, [&](const char* name, const auto& v) {
    using V = std::decay_t<decltype(v)>;
    if constexpr (std::is_enum_v<V>)
      j[name] = static_cast<long long>(v);
    else if constexpr (std::is_floating_point_v<V>)
      // JSON has no NaN (it would be written as null and never compare equal again).
      j[name] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(cat(v));
    else
      j[name] = v;
  });
  return j;
}

/// Reads a JSON file.
/// @throws IoError naming the file when it cannot be read or parsed.
inline nlohmann::json read_json(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw IoError(cat(path.string(), ": not valid JSON (", e.what(), ")"));
  }
}

/// Checks that a path given on the command line is valid UTF-8 (results.json records it).
/// @throws std::invalid_argument naming the option.
inline void check_utf8(const std::string& option, const std::string& value) {
  std::size_t i = 0;
  auto bad = [&] {
    throw std::invalid_argument(
        cat(option, ": the path is not valid UTF-8 (byte ", i, "); rename it or choose another"));
  };
  while (i < value.size()) {
    const auto c = static_cast<unsigned char>(value[i]);
    const std::size_t n = c < 0x80         ? 1
                          : (c >> 5) == 6  ? 2
                          : (c >> 4) == 14 ? 3
                          : (c >> 3) == 30 ? 4
                                           : 0;
    if (n == 0 || i + n > value.size()) bad();
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(value[i + k]) >> 6) != 2) bad();
    i += n;
  }
}

/// A CLI11 check for a seed: decimal digits only, at most 2^64 - 1 (CLI11 alone turns "-1" and
/// larger numbers into 2^64 - 1).
inline std::string check_seed(const std::string& v) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), value);
  if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos || ec != std::errc() ||
      end != v.data() + v.size())
    return cat("the seed must be an integer in [0, 18446744073709551615], got '", v, "'");
  return {};
}

/// An exclusive lock on a directory for the lifetime of the object (POSIX advisory lock on
/// DIR/.lock), so two runs never write the same results at once.
class DirectoryLock {
 public:
  /// @throws IoError naming the directory when another process holds it.
  explicit DirectoryLock(const std::filesystem::path& dir) {
#if defined(__unix__) || defined(__APPLE__)
    const std::filesystem::path path = dir / ".lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError(cat(path.string(), ": cannot open the lock file"));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw IoError(
          cat(dir.string(), ": another run is writing here; wait for it or choose another --out"));
    }
#else
    (void)dir;
#endif
  }
  ~DirectoryLock() {
#if defined(__unix__) || defined(__APPLE__)
    if (fd_ >= 0) ::close(fd_);  // releases the lock
#endif
  }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

/// Writes JSON to a file atomically (temporary name, then rename).
inline void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace gofresh::examples
