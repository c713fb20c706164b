#include <catch2/catch.hpp>

#include <gofresh/envs/umaze_goals.hpp>
#include <gofresh/io/dataset_files.hpp>

#include <sys/stat.h>

#include "fuzz/hostile_inputs.hpp"
#include "support/temp_dir.hpp"

using Catch::Matchers::Contains;

TEST_CASE("hostile corpus: every file is refused with its name, nothing crashes", "[io][hostile]") {
  gofresh::test::TempDir tmp;
  const auto corpus = gofresh::test::hostile_inputs();
  REQUIRE(corpus.size() > 30);
  for (const auto& input : corpus) {
    INFO(input.name);
    const auto path = tmp / input.name;
    gofresh::write_file_atomic(path, input.bytes);
    if (path.extension() == ".npz")
      CHECK_THROWS_WITH(gofresh::io::load_dataset(path), Contains(input.name));
    else
      CHECK_THROWS_WITH(gofresh::envs::read_umaze_goals(path), Contains(input.name));
    // Messages quote what is wrong, never a whole file or cell.
    try {
      if (path.extension() == ".npz")
        (void)gofresh::io::load_dataset(path);
      else
        (void)gofresh::envs::read_umaze_goals(path);
    } catch (const std::exception& e) {
      CHECK(std::string(e.what()).size() < 400);
    }
  }
}

TEST_CASE("hostile corpus: special files are refused without blocking", "[io][hostile]") {
  gofresh::test::TempDir tmp;
  // A directory named like a dataset file, inside a dataset directory and as a goal file.
  std::filesystem::create_directories(tmp / "data" / "x.npz");
  CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "data"),
                    Contains("x.npz") && Contains("not a regular file"));
  CHECK_THROWS_WITH(gofresh::envs::read_umaze_goals(tmp / "data"),
                    Contains("data") && Contains("not a regular file"));
  // A FIFO would block a plain open forever.
  const auto fifo = tmp / "goals.csv";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(gofresh::envs::read_umaze_goals(fifo),
                    Contains("goals.csv") && Contains("not a regular file"));
  CHECK_THROWS_WITH(gofresh::io::load_dataset(fifo), Contains("goals.csv"));
}
