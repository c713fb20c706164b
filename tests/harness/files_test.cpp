#include <catch2/catch.hpp>

#include <filesystem>
#include <optional>
#include <string>

#include <gofresh/core/file.hpp>

#include "harness/files.hpp"
#include "harness/sweep.hpp"
#include "support/temp_dir.hpp"

using Catch::Matchers::Contains;
using gofresh::IoError;
using gofresh::examples::DirectoryLock;
using gofresh::examples::StageLock;

TEST_CASE("make_directories names the directory and the system's reason", "[harness][files]") {
  const gofresh::test::TempDir tmp;
  gofresh::write_file_atomic(tmp / "file", "x");
  CHECK_THROWS_MATCHES(
      gofresh::examples::make_directories(tmp / "file" / "out"), IoError,
      Catch::Matchers::Message((tmp / "file" / "out").string() +
                               ": cannot create the directory (Not a directory); choose a writable "
                               "--out"));
  gofresh::examples::make_directories(tmp / "a" / "b");
  CHECK(std::filesystem::is_directory(tmp / "a" / "b"));
  gofresh::examples::make_directories(tmp / "a" / "b");  // already there: fine
}

TEST_CASE("DirectoryLock: one writer at a time", "[harness][files]") {
  const gofresh::test::TempDir tmp;
  std::optional<DirectoryLock> first(std::in_place, tmp.path());
  CHECK_THROWS_WITH(DirectoryLock(tmp.path()), Contains("another run is writing here"));
  first.reset();
  CHECK_NOTHROW(DirectoryLock(tmp.path()));
}

TEST_CASE("StageLock: files another run uses are never replaced under it", "[harness][files]") {
  const gofresh::test::TempDir tmp;
  // A run that built the stages and now trains with them.
  std::optional<StageLock> training(std::in_place, tmp.path(), "test");
  training->will_write();
  training->done_writing();
  {
    // A run of the same inputs checks and reuses them; one of other inputs is refused.
    StageLock other(tmp.path(), "test");
    CHECK_THROWS_WITH(other.will_write(),
                      Contains("another run is using the RNet and graph files here"));
  }
  training.reset();
  StageLock later(tmp.path(), "test");
  CHECK_NOTHROW(later.will_write());
}

TEST_CASE("run_local: a second launcher is refused while the first plans and runs",
          "[harness][files][sweep]") {
  const gofresh::test::TempDir tmp;
  const gofresh::examples::SweepPlan plan{{{"a", "policy", {"-c", "echo a >> ran_a"}, {}, {}}}};
  {
    const DirectoryLock planning(tmp.path());
    CHECK_THROWS_WITH(gofresh::examples::run_local(plan, tmp.path(), 1, "/bin/sh", "test"),
                      Contains("another run is writing here"));
    CHECK(gofresh::examples::run_local(plan, tmp.path(), 1, "/bin/sh", "test", &planning) == 0);
  }
  CHECK(gofresh::examples::job_state(tmp.path(), "a") == "done");
}
