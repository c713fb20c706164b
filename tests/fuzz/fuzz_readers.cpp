// Fuzz target for the readers of untrusted files: zip / npz, npy, OGBench datasets, CSV tables
// and goal files, and the programs' results.json (through compare) and metrics.jsonl. Any input
// must either parse or throw gofresh's IoError / std::invalid_argument; anything else (a crash,
// a sanitizer report, another exception, an allocation the readers did not bound) is a bug.
//
// Built with -DGOFRESH_LIBFUZZER and clang's -fsanitize=fuzzer it is a libFuzzer target.
// Otherwise its own driver runs every file it is given (the regression corpus), then seeded
// random mutations of them for a bounded number of runs or seconds:
//
//   fuzz_readers [-runs=N] [-max_total_time=SECONDS] [-seed=S] FILE_OR_DIR...
#include <gofresh/core/archive.hpp>
#include <gofresh/core/random.hpp>
#include <gofresh/envs/umaze_goals.hpp>
#include <gofresh/io/csv.hpp>
#include <gofresh/io/dataset_files.hpp>
#include <gofresh/io/npy.hpp>
#include <gofresh/io/npz.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "harness/compare.hpp"

namespace {

template <class F>
void expect_clean(F&& f) {
  try {
    f();
  } catch (const gofresh::IoError&) {
  } catch (const std::invalid_argument&) {
  }
}

void read_all(std::string_view bytes) {
  expect_clean([&] {
    const auto npz = gofresh::io::parse_npz(bytes, "fuzz.npz");
    for (const auto& [name, array] : npz.arrays()) {
      (void)array.as_matrix<float>(name);
      (void)array.as_matrix<double>(name);
    }
  });
  expect_clean([&] { (void)gofresh::io::parse_npy(bytes, "fuzz.npy").as_matrix<float>("a"); });
  expect_clean([&] {
    const auto npz = gofresh::io::parse_npz(bytes, "fuzz.npz");
    (void)gofresh::io::load_ogbench(npz, "fuzz.npz");
  });
  expect_clean([&] {
    const auto table = gofresh::io::parse_csv(std::string(bytes), "fuzz.csv");
    for (gofresh::Index r = 0; r < table.num_rows(); ++r)
      for (gofresh::Index c = 0; c < static_cast<gofresh::Index>(table.header().size()); ++c)
        expect_clean([&] { (void)table.number(r, c); });
  });
  expect_clean([&] {
    (void)gofresh::envs::read_umaze_goals(gofresh::io::CsvReader(
        std::make_unique<std::istringstream>(std::string(bytes)), "fuzz.csv"));
  });
  // The programs' own files, read from disk as the programs read them.
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("gofresh-fuzz-" + std::to_string(gofresh::current_process_id()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const auto file = dir / "results.json";
  gofresh::write_file_atomic(file, bytes);
  expect_clean([&] { (void)gofresh::examples::summarize_results({file.string()}, "rooms"); });
  expect_clean([&] { (void)gofresh::examples::read_metric_lines(file, 1000); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  read_all(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}

#if !defined(GOFRESH_LIBFUZZER)

namespace {

// One random edit of `s`: flip, set to an extreme byte, overwrite with an extreme 32- or
// 64-bit integer (sizes and offsets), truncate, duplicate or erase a chunk, insert bytes.
void mutate(std::string& s, gofresh::Rng& rng) {
  using gofresh::uniform_int;
  const auto at = [&](std::size_t room) {
    return s.size() > room ? static_cast<std::size_t>(
                                 uniform_int(rng, 0, static_cast<gofresh::Index>(s.size() - room)))
                           : std::size_t{0};
  };
  switch (uniform_int(rng, 0, 6)) {
    case 0:
      if (!s.empty()) s[at(1)] ^= static_cast<char>(1 << uniform_int(rng, 0, 7));
      break;
    case 1: {
      static constexpr char kBytes[] = {'\0', '\x7F', '\x80', '\xFF', ',', '\n', '('};
      if (!s.empty()) s[at(1)] = kBytes[uniform_int(rng, 0, 6)];
      break;
    }
    case 2: {
      static constexpr std::uint64_t kValues[] = {0,          1,          0x7FFFFFFF, 0xFFFFFFFF,
                                                  0xFFFFFFF0, 1ULL << 40, ~0ULL};
      const std::uint64_t v = kValues[uniform_int(rng, 0, 6)];
      const std::size_t width = uniform_int(rng, 0, 1) ? 8 : 4;
      if (s.size() >= width) {
        const std::size_t p = at(width);
        for (std::size_t k = 0; k < width; ++k) s[p + k] = static_cast<char>((v >> (8 * k)) & 0xFF);
      }
      break;
    }
    case 3:
      s.resize(at(0));
      break;
    case 4: {
      const std::size_t p = at(0);
      s.insert(p, s.substr(p, static_cast<std::size_t>(uniform_int(rng, 1, 64))));
      break;
    }
    case 5:
      if (!s.empty()) s.erase(at(1), static_cast<std::size_t>(uniform_int(rng, 1, 16)));
      break;
    default:
      s.insert(at(0), std::string(static_cast<std::size_t>(uniform_int(rng, 1, 8)),
                                  static_cast<char>(uniform_int(rng, 0, 255))));
  }
}

}  // namespace

int main(int argc, char** argv) try {
  long runs = 10000;
  double max_seconds = 60;
  std::uint64_t seed = 1;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a.starts_with("-runs="))
      runs = std::stol(std::string(a.substr(6)));
    else if (a.starts_with("-max_total_time="))
      max_seconds = std::stod(std::string(a.substr(16)));
    else if (a.starts_with("-seed="))
      seed = std::stoull(std::string(a.substr(6)));
    else if (std::filesystem::is_directory(a))
      for (const auto& e : std::filesystem::recursive_directory_iterator(a)) {
        if (e.is_regular_file()) inputs.push_back(gofresh::read_file(e.path()));
      }
    else
      inputs.push_back(gofresh::read_file(std::string(a)));
  }
  if (inputs.empty()) throw std::invalid_argument("no input files");
  for (const auto& in : inputs) read_all(in);
  std::fprintf(stderr, "fuzz_readers: %zu corpus files read\n", inputs.size());
  gofresh::Rng rng(seed);
  const auto start = std::chrono::steady_clock::now();
  long done = 0;
  for (; done < runs; ++done) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        max_seconds)
      break;
    std::string s = inputs[static_cast<std::size_t>(
        gofresh::uniform_int(rng, 0, static_cast<gofresh::Index>(inputs.size() - 1)))];
    for (gofresh::Index k = gofresh::uniform_int(rng, 1, 4); k > 0; --k) mutate(s, rng);
    read_all(s);
  }
  std::fprintf(stderr, "fuzz_readers: %ld mutated inputs, none crashed\n", done);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "fuzz_readers: error: %s\n", e.what());
  return 1;
}

#endif
