#include <catch2/catch.hpp>
#include <cmath>
#include <gofresh/core/random.hpp>
#include <gofresh/data/observation_normalizer.hpp>

using namespace gofresh;

namespace {

// Two episodes of 3-D observations: a wide dimension, a narrow one and a constant one.
EpisodeDataset three_dims(Rng& rng) {
  EpisodeDataset d(3, 2, 1);
  for (const Index states : {Index{40}, Index{61}}) {
    Matrix<float> obs(3, states), act(2, states - 1), sim(1, states);
    for (Index s = 0; s < states; ++s) {
      obs(0, s) = static_cast<float>(uniform(rng, -2.0, 26.0));
      obs(1, s) = static_cast<float>(normal(rng, 0.001, 0.0003));
      obs(2, s) = 0.5f;
      sim(0, s) = static_cast<float>(s);
    }
    fill_normal(rng, act);
    d.add_episode(obs, act, sim);
  }
  return d;
}

}  // namespace

TEST_CASE("ObservationNormalizer: standardises varying dimensions, passes flat ones",
          "[data][normalizer]") {
  Rng rng(3);
  const EpisodeDataset data = three_dims(rng);
  const ObservationNormalizer z = ObservationNormalizer::fit(data);
  const Matrix<float> out = z(Matrix<float>(data.observations()));
  for (Index i = 0; i < 2; ++i) {
    const double mean = static_cast<double>(out.row(i).mean());
    const double var =
        static_cast<double>((out.row(i).array() - out.row(i).mean()).square().mean());
    CHECK(std::abs(mean) < 1e-4);
    CHECK(var == Approx(1.0).epsilon(1e-4));
  }
  // The constant dimension is left as it is: a zero standard deviation has no scale.
  CHECK(z.offset(2) == 0.0f);
  CHECK(z.scale(2) == 1.0f);
  CHECK((out.row(2).array() == 0.5f).all());
  // An affine map: a new observation is mapped with the fitted offset and scale.
  Matrix<float> x(3, 1);
  x << 30.0f, 0.0f, 7.0f;
  const Matrix<float> y = z(x);
  CHECK(y(0, 0) == Approx((30.0f - z.offset(0)) * z.scale(0)));
  CHECK(y(2, 0) == 7.0f);
}

TEST_CASE("ObservationNormalizer: the normalized dataset keeps episodes, actions and indices",
          "[data][normalizer]") {
  Rng rng(5);
  const EpisodeDataset data = three_dims(rng);
  const ObservationNormalizer z = ObservationNormalizer::fit(data);
  const EpisodeDataset n = z.normalized(data);
  REQUIRE(n.num_episodes() == data.num_episodes());
  REQUIRE(n.num_states() == data.num_states());
  for (Index e = 0; e < data.num_episodes(); ++e)
    CHECK(n.episode_state_begin(e) == data.episode_state_begin(e));
  CHECK(n.actions() == data.actions());
  CHECK(n.sim_states() == data.sim_states());
  for (const Index s : {Index{0}, Index{39}, Index{40}, Index{100}})
    CHECK(Matrix<float>(n.observation(s)) == z(Matrix<float>(data.observation(s))));
  // The identity maps every observation to itself.
  const ObservationNormalizer id = ObservationNormalizer::identity(3);
  CHECK(id(Matrix<float>(data.observations())) == Matrix<float>(data.observations()));
}

TEST_CASE("ObservationNormalizer: bad input is refused with the sizes named",
          "[data][normalizer]") {
  CHECK_THROWS_WITH(ObservationNormalizer::fit(EpisodeDataset(3, 1)),
                    Catch::Contains("no episodes"));
  const ObservationNormalizer z = ObservationNormalizer::identity(3);
  CHECK_THROWS_WITH(z(Matrix<float>::Zero(4, 2)), Catch::Contains("4 rows, expected 3"));
  Rng rng(1);
  EpisodeDataset two(2, 1);
  Matrix<float> obs = Matrix<float>::Zero(2, 3), act = Matrix<float>::Zero(1, 2);
  two.add_episode(obs, act);
  CHECK_THROWS_WITH(z.normalized(two), Catch::Contains("2 dimensions, expected 3"));
}
