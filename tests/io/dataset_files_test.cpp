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

gofresh::Vector<float> Vector2(float a, float b) {
  return (gofresh::Vector<float>(2) << a, b).finished();
}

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

TEST_CASE("actions outside the actor's range are refused at load time, or rescaled",
          "[io][dataset]") {
  gofresh::test::TempDir tmp;
  // Two episodes of 3 steps whose second action dimension is in robot units, [0, 4].
  EpisodeDataset d(2, 2);
  for (int e = 0; e < 2; ++e) {
    Matrix<float> obs = Matrix<float>::Zero(2, 4);
    Matrix<float> act(2, 3);
    act << -1.0f, 0.5f, 1.0f, 0.0f, 2.0f, e == 0 ? 4.0f : 3.0f;
    d.add_episode(obs, act);
  }
  gofresh::io::save_ogbench(d, tmp / "robot.npz");
  gofresh::io::save_episode_directory(d, tmp / "robot");
  for (const auto& path : {tmp / "robot.npz", tmp / "robot"}) {
    INFO(path.string());
    CHECK_THROWS_AS(gofresh::io::load_dataset(path), IoError);
    CHECK_THROWS_WITH(
        gofresh::io::load_dataset(path),
        Contains(path.string()) && Contains("action 1 of episode 0 (dimension 1) is 2") &&
            Contains("[-1, 1]") && Contains("span [-1, 4]") && Contains("rescale_from"));
    const auto any = gofresh::io::load_dataset(path, {.action_bound = 0});
    CHECK(any.actions() == d.actions());
    const gofresh::ActionRange robot{Vector2(-1, 0), Vector2(1, 4)};
    const auto unit = gofresh::io::load_dataset(path, {.rescale_from = robot});
    Matrix<float> expected = d.actions();
    expected.row(1) = expected.row(1).array() / 2.0f - 1.0f;
    CHECK(unit.actions().isApprox(expected));
    CHECK(unit.actions().cwiseAbs().maxCoeff() <= 1.0f);
    // A range too narrow for the data still fails, after rescaling.
    const gofresh::ActionRange narrow{Vector2(-1, 0), Vector2(1, 2)};
    CHECK_THROWS_WITH(gofresh::io::load_dataset(path, {.rescale_from = narrow}),
                      Contains("(dimension 1) is 3"));
    const gofresh::ActionRange flat{Vector2(-1, 1), Vector2(1, 1)};
    CHECK_THROWS_WITH(gofresh::io::load_dataset(path, {.rescale_from = flat}),
                      Contains(path.string()) && Contains("dimension 1 has low 1 and high 1"));
  }
  const auto observed = gofresh::observed_action_range(d);
  CHECK(observed.low == Vector2(-1, 0));
  CHECK(observed.high == Vector2(1, 4));
  EpisodeDataset copy = d;
  CHECK_THROWS_WITH(copy.rescale_actions(Vector2(0, 0), gofresh::Vector<float>::Ones(3)),
                    Contains("sizes 2 and 3"));
}

TEST_CASE("OGBench layout: bool terminals, qpos / qvel, one-state episodes, regular form",
          "[io][dataset][ogbench]") {
  gofresh::test::TempDir tmp;
  using gofresh::Index;
  using gofresh::io::NpyArray;
  const EpisodeDataset d = gofresh::io::load_episode_directory(kData + "/episodes");
  REQUIRE(d.sim_dim() == 3);

  SECTION("written as OGBench writes it, simulator states as qpos / qvel") {
    gofresh::io::save_ogbench(d, tmp / "og.npz", {.qpos_dim = 2});
    const auto npz = gofresh::io::read_npz(tmp / "og.npz");
    CHECK(npz.at("terminals").dtype == gofresh::io::DType::kBool);
    CHECK(npz.at("qpos").shape == std::vector<Index>{d.num_states(), 2});
    CHECK(npz.at("qvel").shape == std::vector<Index>{d.num_states(), 1});
    const EpisodeDataset back = gofresh::io::load_dataset(tmp / "og.npz");
    check_same_transitions(d, back);
    CHECK(back.sim_states() == d.sim_states());
    CHECK_THROWS_WITH(gofresh::io::save_ogbench(d, tmp / "bad.npz", {.qpos_dim = 4}),
                      Contains("qpos_dim 4"));
  }

  // Raw arrays in the file's row layout: 7 states, episodes [0, 2], [3] (one state), [4, 6].
  Matrix<float> obs(2, 7), act(1, 7);
  for (Index i = 0; i < 7; ++i) {
    obs.col(i) << static_cast<float>(i), static_cast<float>(10 * i);
    act(0, i) = 0.125f * static_cast<float>(i);
  }
  Eigen::Matrix<bool, 1, Eigen::Dynamic> term(7);
  term << false, false, true, true, false, false, true;

  SECTION("a one-state episode is skipped, as OGBench's loader yields nothing from it") {
    gofresh::io::Npz npz;
    npz.set("observations", NpyArray::from_matrix(obs));
    npz.set("actions", NpyArray::from_matrix(act));
    npz.set("terminals", NpyArray::from_matrix(term, true));
    npz.set("qpos", NpyArray::from_matrix(Matrix<float>(obs.topRows(1))));
    gofresh::io::write_npz(tmp / "one.npz", npz);
    CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "one.npz"),
                      Contains("one.npz") && Contains("'qpos' without 'qvel'"));
    npz.set("qvel", NpyArray::from_matrix(Matrix<float>(obs.bottomRows(1))));
    gofresh::io::write_npz(tmp / "one.npz", npz);
    const EpisodeDataset one = gofresh::io::load_dataset(tmp / "one.npz");
    REQUIRE(one.num_episodes() == 2);
    CHECK(one.num_transitions() == 4);
    CHECK(one.episode_observations(1).col(0) == obs.col(4));
    CHECK(one.transition(2).action(0) == act(0, 4));
    CHECK(one.sim_states().col(3) == obs.col(4));
  }

  SECTION("the regular form, one row per transition with next_observations") {
    // Transitions of episodes [0, 2] and [4, 6]: rows 0, 1 and 4, 5.
    Matrix<float> o(2, 4), next(2, 4), a(1, 4);
    const Index rows[] = {0, 1, 4, 5};
    for (Index k = 0; k < 4; ++k) {
      o.col(k) = obs.col(rows[k]);
      next.col(k) = obs.col(rows[k] + 1);
      a(0, k) = act(0, rows[k]);
    }
    Eigen::Matrix<bool, 1, Eigen::Dynamic> last(4);
    last << false, true, false, true;
    gofresh::io::Npz npz;
    npz.set("observations", NpyArray::from_matrix(o));
    npz.set("next_observations", NpyArray::from_matrix(next));
    npz.set("actions", NpyArray::from_matrix(a));
    npz.set("terminals", NpyArray::from_matrix(last, true));
    gofresh::io::write_npz(tmp / "regular.npz", npz);
    const EpisodeDataset r = gofresh::io::load_dataset(tmp / "regular.npz");
    REQUIRE(r.num_episodes() == 2);
    REQUIRE(r.num_transitions() == 4);
    for (Index k = 0; k < 4; ++k) {
      CHECK(r.transition(k).obs == o.col(k));
      CHECK(r.transition(k).next_obs == next.col(k));
      CHECK(r.transition(k).action(0) == a(0, k));
    }
    next(1, 0) += 1;  // no longer the next row's observation
    npz.set("next_observations", NpyArray::from_matrix(next));
    gofresh::io::write_npz(tmp / "regular.npz", npz);
    CHECK_THROWS_WITH(gofresh::io::load_dataset(tmp / "regular.npz"),
                      Contains("regular.npz") && Contains("next_observations row 0"));
  }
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
