#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/io/dataset_files.hpp>

#include "support/temp_dir.hpp"

using Catch::Matchers::Contains;
using gofresh::EpisodeDataset;
using gofresh::IoError;
using gofresh::Matrix;

namespace {

const std::string kData = GOFRESH_TEST_DATA_DIR;

void check_same_transitions(const EpisodeDataset& a, const EpisodeDataset& b) {
  REQUIRE(a.num_episodes() == b.num_episodes());
  REQUIRE(a.num_transitions() == b.num_transitions());
  for (gofresh::Index t = 0; t < a.num_transitions(); ++t) {
    const auto x = a.transition(t);
    const auto y = b.transition(t);
    REQUIRE(x.obs == y.obs);
    REQUIRE(x.action == y.action);
    REQUIRE(x.next_obs == y.next_obs);
  }
}

}  // namespace

TEST_CASE("episode directory written by numpy loads in our convention", "[io][dataset]") {
  const EpisodeDataset d = gofresh::io::load_episode_directory(kData + "/episodes");
  REQUIRE(d.num_episodes() == 2);  // the hidden file is skipped
  CHECK(d.episode_length(0) == 4);
  CHECK(d.episode_length(1) == 6);
  CHECK(d.obs_dim() == 7);
  CHECK(d.act_dim() == 2);
  CHECK(d.sim_dim() == 3);
  CHECK(d.num_states() == 12);
  CHECK(d.num_transitions() == 10);
  // The file's action[1] led from obs[0] to obs[1]: it is our transition 0's action.
  const auto npz = gofresh::io::read_npz(kData + "/episodes/episode_000001_6.npz");
  const Matrix<double> file_act = npz.at("action").as_matrix<double>();
  const Matrix<double> file_obs = npz.at("observation").as_matrix<double>();
  const auto t = d.transition(d.transition_index(1, 0));
  CHECK(t.action == file_act.col(1).cast<float>());
  CHECK(t.obs == file_obs.col(0).cast<float>());
  CHECK(t.next_obs == file_obs.col(1).cast<float>());
  CHECK(d.sim_state(d.state_index(1, 6)) ==
        npz.at("physics").as_matrix<double>().col(6).cast<float>());
}

TEST_CASE("both dataset layouts load to identical transitions", "[io][dataset]") {
  const EpisodeDataset dir = gofresh::io::load_dataset(kData + "/episodes");
  const EpisodeDataset og = gofresh::io::load_dataset(kData + "/ogbench.npz");
  check_same_transitions(dir, og);
}

TEST_CASE("dataset writers round trip through both layouts", "[io][dataset]") {
  gofresh::test::TempDir tmp;
  const EpisodeDataset d = gofresh::io::load_episode_directory(kData + "/episodes");
  gofresh::io::save_episode_directory(d, tmp / "dir", true);
  gofresh::io::save_ogbench(d, tmp / "og.npz");
  const auto files = gofresh::io::episode_files(tmp / "dir");
  REQUIRE(files.size() == 2);
  CHECK(files[1].filename() == "episode_000001_6.npz");
  const EpisodeDataset a = gofresh::io::load_dataset(tmp / "dir");
  const EpisodeDataset b = gofresh::io::load_dataset(tmp / "og.npz");
  check_same_transitions(d, a);
  check_same_transitions(d, b);
  CHECK(a.sim_states() == d.sim_states());
  // Loading is parallel; the result does not depend on the thread count.
  gofresh::set_num_threads(1);
  const EpisodeDataset serial = gofresh::io::load_dataset(tmp / "dir");
  gofresh::set_num_threads(2);
  CHECK(serial.observations() == a.observations());
}

TEST_CASE("bad dataset files are rejected with the file named", "[io][dataset]") {
  gofresh::test::TempDir tmp;
  using gofresh::io::NpyArray;
  auto write_episode = [&](const std::string& name, Matrix<double> obs, Matrix<double> act) {
    gofresh::io::Npz npz;
    npz.set("observation", NpyArray::from_matrix(obs));
    npz.set("action", NpyArray::from_matrix(act));
    std::filesystem::create_directories(tmp / "d");
    gofresh::io::write_npz(tmp / "d" / name, npz);
  };
  SECTION("empty directory") {
    std::filesystem::create_directories(tmp / "d");
    CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "d"), Contains("no .npz episode files"));
  }
  SECTION("missing path") {
    CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "nothing"), Contains("nothing"));
  }
  SECTION("action length disagrees with observation length") {
    write_episode("e0.npz", Matrix<double>::Zero(7, 5), Matrix<double>::Zero(2, 4));
    CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "d"),
                      Contains("e0.npz") && Contains("'action'") && Contains("shape"));
  }
  SECTION("NaN in an observation") {
    Matrix<double> obs = Matrix<double>::Zero(7, 5);
    obs(2, 3) = std::nan("");
    write_episode("e0.npz", obs, Matrix<double>::Zero(2, 5));
    CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "d"),
                      Contains("e0.npz") && Contains("step 3, dim 2") && Contains("nan"));
  }
  SECTION("episodes with different dimensions") {
    write_episode("e0.npz", Matrix<double>::Zero(7, 5), Matrix<double>::Zero(2, 5));
    write_episode("e1.npz", Matrix<double>::Zero(6, 5), Matrix<double>::Zero(2, 5));
    CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "d"),
                      Contains("e1.npz") && Contains("differ"));
  }
  SECTION("an archive that is not an episode") {
    gofresh::write_file_atomic(tmp / "x.npz", gofresh::read_file(kData + "/npz/savez.npz"));
    CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "x.npz"), Contains("'observations'"));
  }
}

TEST_CASE("EpisodeDataset: indexing, views and validation", "[data][dataset]") {
  EpisodeDataset d(3, 1, 0);
  CHECK(d.empty());
  Matrix<float> obs(3, 4);
  obs << 0, 1, 2, 3, 10, 11, 12, 13, 20, 21, 22, 23;
  Matrix<float> act(1, 3);
  act << 5, 6, 7;
  d.add_episode(obs, act);
  d.add_episode(obs.leftCols(2), act.leftCols(1));
  d.add_episode(obs, act);
  CHECK(d.num_episodes() == 3);
  CHECK(d.num_states() == 10);
  CHECK(d.num_transitions() == 7);
  CHECK(d.common_episode_length() == -1);
  for (gofresh::Index t = 0; t < d.num_transitions(); ++t) {
    const auto e = d.episode_of_transition(t);
    const auto s = d.transition_state(t);
    CHECK(d.episode_of_state(s) == e);
    CHECK(d.episode_of_state(s + 1) == e);  // a transition never crosses an episode boundary
  }
  CHECK(d.transition_index(2, 0) == 4);
  CHECK(d.state_index(2, 0) == 6);
  const auto tr = d.transition(5);
  CHECK(tr.obs(0) == 1.f);
  CHECK(tr.next_obs(0) == 2.f);
  CHECK(tr.action(0) == 6.f);
  CHECK(d.observation_prefix(2).rows() == 2);
  CHECK(d.observation_prefix(2).cols() == 10);
  CHECK(d.episode_observations(1).cols() == 2);
  CHECK_THROWS_WITH(d.observation_prefix(4), Contains("dims"));
  CHECK_THROWS_WITH(d.add_episode(obs, Matrix<float>(1, 2)), Contains("episode 3"));
  CHECK_THROWS_WITH(d.add_episode(obs.leftCols(1), Matrix<float>(1, 0)), Contains("at least 1"));
  CHECK_THROWS_WITH(d.episode_length(3), Contains("out of range"));
  d.shrink_to_fit();
  CHECK(d.observations().cols() == 10);
}
