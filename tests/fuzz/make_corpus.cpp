// Writes the regression corpus of hostile input files (hostile_inputs.hpp) into a directory,
// for the fuzz driver and for inspection:  make_corpus DIR
#include <cstdio>
#include <exception>
#include <filesystem>

#include <gofresh/core/archive.hpp>

#include "fuzz/hostile_inputs.hpp"

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_corpus DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  const auto corpus = gofresh::test::hostile_inputs();
  for (const auto& input : corpus) gofresh::write_file_atomic(dir / input.name, input.bytes);
  std::printf("make_corpus: %zu files in %s\n", corpus.size(), dir.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "make_corpus: error: %s\n", e.what());
  return 1;
}
