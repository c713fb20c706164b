#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <string>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

#include <gofresh/envs/umaze_goals.hpp>
#include <gofresh/io/csv.hpp>

#include "support/temp_dir.hpp"

using gofresh::Rng;
using gofresh::envs::UMazeGoalEnv;

TEST_CASE("parse_csv: comments, header, cells; errors name the line", "[io][csv]") {
  const auto t = gofresh::io::parse_csv("# goals\nidx, x,y\n0,1.5,-2\n\n1, 3 ,4e-1\n", "g.csv");
  REQUIRE(t.num_rows() == 2);
  CHECK(t.header() == std::vector<std::string>{"idx", "x", "y"});
  CHECK(t.number(1, t.column("x")) == 3.0);
  CHECK(t.number(1, t.column("y")) == 0.4);
  CHECK_THROWS_WITH(t.column("ori"), Catch::Contains("g.csv") && Catch::Contains("'ori'"));
  CHECK_THROWS_WITH(gofresh::io::parse_csv("x,y\n1,2\n3,4,5\n", "bad.csv"),
                    Catch::Contains("bad.csv:3") && Catch::Contains("3 cells"));
  const auto ragged = gofresh::io::parse_csv("x,y\n1\n", "short.csv");
  CHECK_THROWS_WITH(ragged.number(0, 1), Catch::Contains("short.csv:2") && Catch::Contains("''"));
  CHECK_THROWS_WITH(gofresh::io::parse_csv("x,y\n1,nan\n", "nan.csv").number(0, 1),
                    Catch::Contains("nan.csv:2") && Catch::Contains("column 'y'"));
  CHECK_THROWS_WITH(gofresh::io::parse_csv("x,y\n1,2abc\n", "t.csv").number(0, 1),
                    Catch::Contains("'2abc'"));
  CHECK_THROWS_WITH(gofresh::io::parse_csv("# only a comment\n", "e.csv"),
                    Catch::Contains("no header"));
}

TEST_CASE("parse_csv: spreadsheets' byte order mark and CR or CRLF line ends", "[io][csv]") {
  for (const std::string& text : {std::string("\xEF\xBB\xBFx,y\n1,2\n"), std::string("x,y\r1,2\r"),
                                  std::string("x,y\r\n1,2\r\n"), std::string("x,y\r1,2")}) {
    const auto t = gofresh::io::parse_csv(text, "s.csv");
    REQUIRE(t.num_rows() == 1);
    CHECK(t.number(0, t.column("x")) == 1.0);
    CHECK(t.number(0, t.column("y")) == 2.0);
  }
  // Line numbers count CR-only lines too.
  CHECK_THROWS_WITH(gofresh::io::parse_csv("x,y\r1,2\r3,a\r", "cr.csv").number(1, 1),
                    Catch::Contains("cr.csv:3"));
}

TEST_CASE("CsvReader: a huge cell is cut in messages", "[io][csv]") {
  const std::string cell(10'000'000, '7');
  const auto t = gofresh::io::parse_csv("x,y\n1," + cell + "z\n", "big.csv");
  try {
    (void)t.number(0, 1);
    FAIL("no error");
  } catch (const gofresh::IoError& e) {
    const std::string what = e.what();
    CHECK(what.size() < 200);
    CHECK_THAT(what, Catch::Contains("big.csv:2") && Catch::Contains("(10000001 bytes)"));
  }
}

TEST_CASE("read_umaze_goals: x, y and optional ori; rooms; invalid positions", "[envs][umaze]") {
  gofresh::test::TempDir dir;
  gofresh::write_file_atomic(dir / "goals.csv", "x,y,ori,note\n5,-20,0.5,a\n20,-4,0,b\n");
  const auto goals = gofresh::envs::read_umaze_goals(dir / "goals.csv");
  REQUIRE(goals.size() == 2);
  CHECK(goals[0].room == 2);
  CHECK(goals[0].pose.ori == 0.5);
  CHECK(goals[1].room == 4);
  gofresh::write_file_atomic(dir / "xy.csv", "x,y\n0,0\n");
  CHECK(gofresh::envs::read_umaze_goals(dir / "xy.csv")[0].pose.ori == 0);
  gofresh::write_file_atomic(dir / "wall.csv", "x,y\n12,-5\n");
  CHECK_THROWS_WITH(gofresh::envs::read_umaze_goals(dir / "wall.csv"),
                    Catch::Contains("wall.csv:2") && Catch::Contains("not a valid position"));
  gofresh::write_file_atomic(dir / "noy.csv", "x,z\n1,2\n");
  CHECK_THROWS_WITH(gofresh::envs::read_umaze_goals(dir / "noy.csv"), Catch::Contains("'y'"));
  CHECK_THROWS_WITH(gofresh::envs::read_umaze_goals(dir / "missing.csv"),
                    Catch::Contains("missing.csv"));
}

TEST_CASE("UMazeGoalEnv: start, goal observation, success and distance", "[envs][umaze]") {
  UMazeGoalEnv env({{{20, -4, 0.3}, 4}, {{1, 0, 0}, 1}});
  CHECK(env.max_steps() == 100);
  Rng rng(1);
  env.reset(rng, 0);
  CHECK(env.goal_group() == "4");
  CHECK(env.goal_observation()(0) == 20);
  CHECK(env.goal_observation()(2) == Approx(0.3));
  CHECK(std::abs(env.observation()(0)) <= 0.1f);
  // Through rooms 2 and 3: far longer than the straight line through the wall.
  CHECK(env.distance() > 40);
  CHECK_FALSE(env.success());
  env.reset(rng, 1);
  for (int i = 0; i < 2; ++i) env.step(gofresh::Vector<float>::Constant(2, 0.5f).eval());
  CHECK(static_cast<double>(env.observation()(6)) == Approx(0.002));
  CHECK(env.success() == (env.distance() < 1.0));
  CHECK_THROWS(env.reset(rng, 2));
  CHECK_THROWS_WITH(UMazeGoalEnv({}), Catch::Contains("empty"));
}

#if defined(__linux__) && !defined(__SANITIZE_ADDRESS__)
// In a child process, so that the peak resident size is the reader's alone.
TEST_CASE("read_umaze_goals holds at most twice the file's size", "[envs][umaze][memory]") {
  const gofresh::test::TempDir dir;
  std::string text = "x,y\n";
  Rng rng(3);
  while (text.size() < (std::size_t{16} << 20)) {
    for (const auto& g : gofresh::envs::UMaze::make_eval_goals(1000, rng)) {
      char row[64];
      const int n = std::snprintf(row, sizeof row, "%.6f,%.6f\n", g.pose.x, g.pose.y);
      text.append(row, static_cast<std::size_t>(n));
    }
  }
  gofresh::write_file_atomic(dir / "goals.csv", text);
  const double file_bytes = static_cast<double>(text.size());
  std::string().swap(text);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    long pages = 0, resident = 0;
    std::FILE* statm = std::fopen("/proc/self/statm", "r");
    if (statm == nullptr || std::fscanf(statm, "%ld %ld", &pages, &resident) != 2) ::_exit(2);
    std::fclose(statm);
    const double before =
        static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE));
    const auto goals = gofresh::envs::read_umaze_goals(dir / "goals.csv");
    rusage usage{};
    ::getrusage(RUSAGE_SELF, &usage);
    const double grown = static_cast<double>(usage.ru_maxrss) * 1024.0 - before;
    // The growth in tenths of the file's size.
    ::_exit(goals.empty() ? 255 : std::min(254, static_cast<int>(10 * grown / file_bytes)));
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  INFO("grew by " << WEXITSTATUS(status) / 10.0 << " times the file's size");
  CHECK(WEXITSTATUS(status) <= 20);
}
#endif
