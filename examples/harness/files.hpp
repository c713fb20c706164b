// Files of the example pipelines: JSON in and out, locks on output directories, and digests of
// the files a run reads.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <gofresh/core/archive.hpp>
#include <gofresh/core/config.hpp>
#include <gofresh/core/file.hpp>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#endif

namespace gofresh::examples {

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

/// Writes JSON to a file atomically (temporary name, then rename).
inline void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  write_file_atomic(path, j.dump(2) + "\n");
}

/// The paths ("policy.sac.alpha") at which two JSON values differ, for messages.
inline void json_differences(const nlohmann::json& a, const nlohmann::json& b,
                             const std::string& path, std::vector<std::string>& out) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items())
      json_differences(v, b.contains(k) ? b[k] : nlohmann::json(),
                       path.empty() ? k : path + "." + k, out);
    for (const auto& [k, v] : b.items())
      if (!a.contains(k)) out.push_back(path.empty() ? k : path + "." + k);
  } else if (a != b) {
    out.push_back(path);
  }
}

/// json_differences as one line: "a.b, c" ("" when they are equal), each path after `prefix`.
inline std::string differences_text(const nlohmann::json& a, const nlohmann::json& b,
                                    const std::string& prefix = "") {
  std::vector<std::string> differ;
  json_differences(a, b, prefix, differ);
  std::string which;
  for (const auto& d : differ) which += (which.empty() ? "" : ", ") + d;
  return which;
}

/// Creates a directory and its parents, if missing.
/// @throws IoError naming the directory and the system's reason (a read-only or full disk, a
/// file in the way), with `what_to_do` after it.
inline void make_directories(const std::filesystem::path& dir,
                             const std::string& what_to_do = "choose a writable --out") {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw IoError(
        cat(dir.string(), ": cannot create the directory (", ec.message(), "); ", what_to_do));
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
    if (fd_ < 0)
      throw IoError(cat(path.string(), ": cannot open the lock file (", std::strerror(errno),
                        "); choose a writable --out"));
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

/// Locks on the files a directory shares between runs (the RNet and graph stages' artifacts).
/// DIR/.stages.lock is held shared by every run that uses the files, for its whole life, and
/// exclusively by a run while it replaces them; DIR/.stages-writer.lock is held by one run at a
/// time while it checks and builds its stages, so a second run of the same inputs waits and
/// then reuses what the first wrote. A run that would replace files that another run is using
/// is refused.
class StageLock {
 public:
  /// Takes the writer's lock, waiting (with a message) while another run checks or builds.
  /// `tag` names the lock files (.stages<tag>.lock): runs of one tag exclude each other.
  /// @throws IoError naming a lock file that cannot be opened.
  StageLock(const std::filesystem::path& dir, std::string program, const std::string& tag = "")
      : dir_(dir), program_(std::move(program)) {
#if defined(__unix__) || defined(__APPLE__)
    use_ = open_lock(dir / (".stages" + tag + ".lock"));
    writer_ = open_lock(dir / (".stages-writer" + tag + ".lock"));
    if (::flock(writer_, LOCK_EX | LOCK_NB) != 0) {
      std::fprintf(stderr, "%s: waiting for another run building the RNet and graph in %s\n",
                   program_.c_str(), dir_.c_str());
      while (::flock(writer_, LOCK_EX) != 0)
        if (errno != EINTR) fail(".stages-writer.lock");
    }
#endif
  }
  ~StageLock() {
#if defined(__unix__) || defined(__APPLE__)
    for (int fd : {writer_, use_})
      if (fd >= 0) ::close(fd);
#endif
  }
  StageLock(const StageLock&) = delete;
  StageLock& operator=(const StageLock&) = delete;

  /// Before replacing the shared files: takes them over from the runs that use them.
  /// @pre the writer's lock is held (before done_writing()).
  /// @throws IoError when another run is using them.
  void will_write() {
#if defined(__unix__) || defined(__APPLE__)
    if (exclusive_) return;
    if (::flock(use_, LOCK_EX | LOCK_NB) != 0)
      throw IoError(cat(dir_.string(),
                        ": another run is using the RNet and graph files here, made from other "
                        "inputs; wait for it to finish or choose another --out"));
    exclusive_ = true;
#endif
  }

  /// After the stages: the files are used (shared) until the run ends, and other runs may
  /// check and build.
  void done_writing() {
#if defined(__unix__) || defined(__APPLE__)
    if (writer_ < 0) return;
    // Nobody else holds the use lock exclusively: that needs the writer's lock, which is ours.
    while (::flock(use_, LOCK_SH) != 0)
      if (errno != EINTR) fail(".stages.lock");
    ::close(writer_);
    writer_ = -1;
#endif
  }

 private:
#if defined(__unix__) || defined(__APPLE__)
  int open_lock(const std::filesystem::path& path) const {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw IoError(cat(path.string(), ": cannot open the lock file (", std::strerror(errno),
                        "); choose a writable --out"));
    return fd;
  }
  [[noreturn]] void fail(const char* name) const {
    throw IoError(cat((dir_ / name).string(), ": ", std::strerror(errno)));
  }
#endif

  std::filesystem::path dir_;
  std::string program_;
  int use_ = -1;
  int writer_ = -1;
  bool exclusive_ = false;
};

/// A digest of a file's bytes (CRC-32 in two halves, as hex), to key results by what a file
/// holds rather than by its path.
/// @throws IoError naming the file when it cannot be read.
inline std::string file_digest(const std::filesystem::path& path) {
  expect_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(cat(path.string(), ": cannot open for reading"));
  // Streamed, so that a large file is never held whole: two CRCs of different seeds, the second
  // over the bytes and the first's final value.
  std::uint32_t a = 0, b = 0x9e3779b9U;
  std::string chunk(1 << 20, '\0');
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    a = crc32(chunk.data(), got, a);
    b = crc32(chunk.data(), got, b);
  }
  if (in.bad()) throw IoError(cat(path.string(), ": read failed"));
  b = crc32(std::string_view(reinterpret_cast<const char*>(&a), sizeof a), b);
  char digest[17];
  std::snprintf(digest, sizeof digest, "%08x%08x", a, b);
  return digest;
}

}  // namespace gofresh::examples
