// Shared plumbing of the example programs: error reporting and JSON output.
#pragma once

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include <gofresh/core/archive.hpp>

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

/// Writes JSON to a file atomically (temporary name, then rename).
inline void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace gofresh::examples
