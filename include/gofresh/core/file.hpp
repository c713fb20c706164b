/// @file
/// Plain file I/O: atomic writes (temporary file, flush, rename), whole-file reads of regular
/// files only, and the clean-up of temporaries that a killed writer left behind.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <string>
#include <string_view>
#include <system_error>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <signal.h>
#include <unistd.h>
#endif

namespace gofresh {

/// This process's id (0 where there is none to ask for): temporaries are named after it.
[[nodiscard]] inline long current_process_id() noexcept {
#if defined(__unix__) || defined(__APPLE__)
  return static_cast<long>(::getpid());
#else
  return 0;
#endif
}

/// Writes `bytes` to `path` atomically: a temporary file beside it, flushed, then renamed.
/// @throws IoError naming the path on any failure; the target is then left untouched.
inline void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  namespace fs = std::filesystem;
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(current_process_id());
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw IoError(cat(path.string(), ": is a directory; give a file name to write"));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr)
    throw IoError(cat(path.string(), ": cannot open '", tmp.string(), "' for writing (",
                      std::strerror(errno), ")"));
  // The first error's errno says why (ENOSPC: the disk is full).
  int error = 0;
  auto check = [&](bool step_ok) {
    if (!step_ok && error == 0) error = errno != 0 ? errno : EIO;
  };
  errno = 0;
  check(std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size());
  check(std::fflush(f) == 0);
#if defined(__unix__) || defined(__APPLE__)
  check(::fsync(fileno(f)) == 0);
#endif
  check(std::fclose(f) == 0);
  if (error == 0) {
    fs::rename(tmp, path, ec);
    if (ec) error = ec.value();
  }
  if (error != 0) {
    fs::remove(tmp, ec);
    throw IoError(cat(path.string(), ": write failed (", std::strerror(error),
                      ") after asking for ", bytes.size(), " bytes",
                      error == ENOSPC ? "; free some space and run again" : "",
                      "; the file is unchanged"));
  }
}

/// Checks that `path` is a regular file that exists: a directory reads as a 2^63-byte file and
/// a FIFO blocks forever.
/// @throws IoError naming the path and why (no such file, a symbolic link loop, ...).
inline void expect_regular_file(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw IoError(cat(path.string(), ": cannot open for reading (", ec.message(), ")"));
  if (!std::filesystem::exists(status))
    throw IoError(cat(path.string(), ": cannot open for reading (no such file)"));
  if (!std::filesystem::is_regular_file(status))
    throw IoError(cat(path.string(), ": not a regular file"));
}

/// Reads a whole file into memory.
/// @throws IoError naming the path if it cannot be read.
[[nodiscard]] inline std::string read_file(const std::filesystem::path& path) {
  expect_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(cat(path.string(), ": cannot open for reading"));
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size < 0) throw IoError(cat(path.string(), ": cannot determine file size"));
  std::string bytes;
  try {
    bytes.resize(static_cast<std::size_t>(size));
  } catch (const std::bad_alloc&) {
    throw IoError(
        cat(path.string(), ": out of memory for its ", static_cast<long long>(size), " bytes"));
  }
  in.seekg(0);
  in.read(bytes.data(), size);
  if (!in) throw IoError(cat(path.string(), ": read failed"));
  return bytes;
}

/// Removes the temporary files `NAME.tmp-PID` that write_file_atomic left in `dir` when its
/// process died mid-write (PID no longer running); returns how many. Files of live processes
/// stay. Only where process ids can be checked (POSIX); elsewhere nothing is removed.
inline Index remove_stale_temporaries(const std::filesystem::path& dir) {
  Index removed = 0;
#if defined(__unix__) || defined(__APPLE__)
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(".tmp-");
    if (at == std::string::npos || !entry.is_regular_file(ec)) continue;
    const std::string pid = name.substr(at + 5);
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9)
      continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) == 0 || errno != ESRCH) continue;
    if (std::filesystem::remove(entry.path(), ec)) ++removed;
  }
#else
  (void)dir;
#endif
  return removed;
}

}  // namespace gofresh
