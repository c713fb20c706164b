#include <catch2/catch.hpp>

#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/graph_file.hpp>
#include <gofresh/io/npz.hpp>

#include <algorithm>
#include <vector>

#include "support/graph_toys.hpp"
#include "support/temp_dir.hpp"

using Catch::Matchers::Contains;
using gofresh::Vertex;
using gofresh::test::node_states;
using gofresh::test::random_walks;
using DriftModel = gofresh::test::RightDriftModel;

TEST_CASE("graph: save/load round trip and npz export", "[graph][builder]") {
  gofresh::test::TempDir dir;
  const DriftModel model;
  const auto data = random_walks(20, 30, 6);
  const auto g = gofresh::build_graph(model, data, {.capacity = 1000});
  gofresh::save_graph(dir / "g.bin", g);
  const auto back = gofresh::load_graph(dir / "g.bin");
  CHECK(node_states(back) == node_states(g));
  CHECK(back.graph.topology().targets() == g.graph.topology().targets());
  CHECK(back.provenance.transitions == g.provenance.transitions);
  CHECK(back.paths.hop_table() == g.paths.hop_table());
  CHECK(back.nn_in == g.nn_in);
  CHECK(back.node_observations() == g.node_observations());
  std::string bytes = gofresh::read_file(dir / "g.bin");
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 4);
  gofresh::write_file_atomic(dir / "bad.bin", bytes);
  CHECK_THROWS_WITH(gofresh::load_graph(dir / "bad.bin"), Catch::Matchers::Contains("checksum"));

  gofresh::export_graph_npz(dir / "g.npz", g);
  const auto npz = gofresh::io::read_npz(dir / "g.npz");
  const Vertex n = g.num_nodes();
  CHECK(npz.at("node_obs", {n, 2}).size() == 2 * n);
  CHECK(npz.at("edges", {g.num_edges(), 2}).size() == 2 * g.num_edges());
  const auto hops = npz.at("hops", {n, n}).as_matrix<int>();  // hops(col = from, row = to)
  for (Vertex a = 0; a < n; ++a)
    for (Vertex b = 0; b < n; ++b) REQUIRE(hops(b, a) == g.paths.hops(a, b));
  CHECK(npz.at("nn_out", {data.num_states()}).size() == data.num_states());
}
