/// @file
/// Test-time planning over the graph memory: the waypoint a goal-conditioned policy should head
/// for on the way to a far goal (in the spirit of Search on the Replay Buffer, Eysenbach et al.
/// 2019, and Sparse Graphical Memory, Emmons et al. 2020).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/graph/builder_config.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/nearest_nodes.hpp"
#include "gofresh/graph/reachability_graph.hpp"
#include "gofresh/graph/single_source_paths.hpp"
#include "gofresh/reachability/concepts.hpp"
#include "gofresh/reachability/node_query.hpp"

namespace gofresh {

/// What the planner does when a waypoint is not reached within its patience.
enum class PlannerStall {
  kGoal,          ///< hand the policy the goal itself for the rest of the episode
  kNextWaypoint,  ///< pass the waypoint for the next one along the path
  /// Head back for the waypoint last passed for being within reach, and pass it again only once
  /// the state's own node is that waypoint; with none passed since the last stall (the policy
  /// never got back), or at the third stall, the goal itself. Around a wall corner the waypoint
  /// within reach is the corner's and the one beyond it lies behind the wall: a policy sent on at
  /// once drives into the wall, one sent back to the corner's node first goes round.
  kBackOff,
};

/// GraphPlanner settings.
struct GraphPlannerConfig {
  /// How a new state finds its node: the argmax of R over the K nodes nearest in embedding
  /// space (0 = all nodes). Empty (the default): the value the memory was built with, so the
  /// planner follows the builder's rule.
  std::optional<Index> nearest_candidates = std::nullopt;
  /// A waypoint or the goal is within reach of the state when R(state -> it) exceeds this logit
  /// (0: sigmoid 0.5, the reachability network's own decision).
  double reach_logit = 0.0;
  /// How many hops along the path the waypoint lies: 1 is the next node (the rule of Search on
  /// the Replay Buffer); more hands the policy sub-goals as far as it was trained to reach.
  Index lookahead = 1;
  /// The goal itself once its node is at most this many hops from the state's (0: the
  /// lookahead): a policy heads for a near goal better than along the path's nodes.
  Index direct_hops = 2;
  /// Policy steps a waypoint is held without being reached before the planner gives it up
  /// (`on_stall`): a waypoint behind a wall corner, one the policy cannot match or one the reach
  /// test never accepts would otherwise hold the episode; 0 holds it until it is reached. About
  /// twice the steps an edge spans (tau_reach) suits: the default is the U-maze's (tau_reach 5).
  Index patience = 10;
  PlannerStall on_stall = PlannerStall::kBackOff;
  /// Once the goal itself is handed over because it is near (within the hops above, within
  /// reach, or the waypoint's node is the goal's), keep it for the rest of the episode. Off (the
  /// default), a state whose node flickers away from the goal's gets a waypoint again, and a
  /// policy between a waypoint behind it and the goal ahead can cycle between the two.
  bool keep_goal = false;
  /// Policy steps without getting a hop closer to the goal's node after which the planner takes
  /// a detour (0, the default: never): for the rest of the episode it no longer gives the state
  /// its current node, and it drops the first edge of the path from there. An edge the RNet
  /// joined across a wall makes a path the policy cannot follow; a state pushed against that
  /// wall takes the node behind it for its own. With the goal one hop away no waypoint rule
  /// helps: the planner hands the goal over, and the policy drives into the wall. Where a
  /// dropped edge was the only way into the goal's node, the goal's node becomes the best of
  /// those still reachable (NN_in among them). After a detour the goal is handed over by hops
  /// alone, since R(state -> goal) made the same mistake. Longer than `patience`, so that a
  /// waypoint stalls before a detour.
  Index detour_patience = 0;
  /// Detours per episode at most: a policy that cannot reach even the next node would otherwise
  /// take the graph apart.
  Index max_detours = 4;
  /// What a join between components (an edge no transition made, `transitions_behind` empty)
  /// counts in the episode's paths, in hops; 1 (the default): a hop like any other, the
  /// memory's own paths. More makes the paths follow the data's transitions where they can: a
  /// join is the RNet's guess over every node, and some join places across the maze. Each
  /// episode then keeps its own paths to the goal's node (one weighted search per episode).
  Index join_hops = 1;

  /// @throws std::invalid_argument naming the bad field.
  void validate() const {
    GOFRESH_EXPECTS(!nearest_candidates || *nearest_candidates >= 0,
                    cat("GraphPlannerConfig: nearest_candidates must be >= 0, got ",
                        nearest_candidates.value_or(0)));
    GOFRESH_EXPECTS(std::isfinite(reach_logit),
                    cat("GraphPlannerConfig: reach_logit must be finite, got ", reach_logit));
    GOFRESH_EXPECTS(lookahead >= 1,
                    cat("GraphPlannerConfig: lookahead must be >= 1, got ", lookahead));
    GOFRESH_EXPECTS(direct_hops >= 0,
                    cat("GraphPlannerConfig: direct_hops must be >= 0, got ", direct_hops));
    GOFRESH_EXPECTS(patience >= 0,
                    cat("GraphPlannerConfig: patience must be >= 0, got ", patience));
    GOFRESH_EXPECTS(detour_patience >= 0,
                    cat("GraphPlannerConfig: detour_patience must be >= 0, got ", detour_patience));
    GOFRESH_EXPECTS(max_detours >= 0,
                    cat("GraphPlannerConfig: max_detours must be >= 0, got ", max_detours));
    GOFRESH_EXPECTS(join_hops >= 1,
                    cat("GraphPlannerConfig: join_hops must be >= 1, got ", join_hops));
  }
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const GraphPlannerConfig& c, F&& f) {
  f("nearest_candidates", c.nearest_candidates);
  f("reach_logit", c.reach_logit);
  f("lookahead", c.lookahead);
  f("direct_hops", c.direct_hops);
  f("patience", c.patience);
  f("on_stall", c.on_stall);
  f("keep_goal", c.keep_goal);
  f("detour_patience", c.detour_patience);
  f("max_detours", c.max_detours);
  f("join_hops", c.join_hops);
}

/// What the planner keeps of one episode: its goal and the waypoint it heads for.
struct PlannerEpisode {
  Vector<float> goal;      ///< the goal observation
  Vector<float> goal_emb;  ///< its embedding (in the model's scalar type, as float)
  /// NN_in(goal); once a dropped edge cuts it off, the goal's node among those still reachable
  Vertex goal_node = -1;
  Vertex waypoint = -1;  ///< the node headed for; -1 when heading for the goal itself
  Index replans = 0;     ///< times the waypoint was chosen afresh from the state's node
  Index held = 0;        ///< steps the current waypoint has been held
  Index stalls = 0;      ///< waypoints given up for want of patience
  bool direct = false;   ///< the goal itself from now on (a stall, or keep_goal)
  Vertex passed = -1;    ///< the waypoint last passed for being within reach (kBackOff)
  bool hold = false;     ///< the waypoint is passed only once the state's node is it
  Index best_hops = std::numeric_limits<Index>::max();  ///< fewest hops to goal_node so far
  Index stuck = 0;                                      ///< steps since best_hops last fell
  Index detours = 0;                                    ///< detours taken (detour_patience)
  /// Per node, whether the state may be given it (empty: every node); a detour clears the
  /// state's node of the time.
  std::vector<char> state_nodes;
  /// Edges dropped for this episode, and the paths to goal_node without them (unused while none
  /// is dropped: the memory's own paths).
  std::vector<std::pair<Vertex, Vertex>> dropped;
  PathTree<Vertex> detour;
};

/// The goal the planner hands a policy, and the node it comes from (-1: the goal itself).
struct PlannerWaypoint {
  Vertex node = -1;
  Vector<float> target;
};

/// Chooses, at each step of an episode, the goal to condition a goal-conditioned policy on:
/// a node of the graph memory on the shortest path to the goal, or the goal itself once it is
/// near.
///
/// The rule, for a state s and the episode's goal g with g_node = NN_in(g), L = `lookahead` and
/// D = max(L, `direct_hops`):
/// - once the episode has stalled (below), or if R(s -> g) exceeds `reach_logit`, or NN_out(s)
///   is at most D hops from g_node, or g_node cannot be reached from NN_out(s) in the graph: the
///   goal itself (the policy on its own);
/// - otherwise the episode's waypoint, chosen as the node L hops along the shortest path from
///   NN_out(s) to g_node (L = 1: the next node), and chosen afresh when the state's node is
///   already closer to the goal than the waypoint (the policy overshot, or was pushed back); a
///   waypoint within reach (R(s -> waypoint) > `reach_logit`) is passed for the node L hops
///   beyond it, and a waypoint that reaches g_node hands over to the goal;
/// - a waypoint held for `patience` steps without being reached stalls the episode. By default
///   (PlannerStall::kBackOff) the policy is sent back to the waypoint it last passed, which is
///   passed again only at its own node; with none passed since the last stall, or at the third
///   stall, the goal itself from then on (PlannerStall::kGoal: always the goal; kNextWaypoint: the
///   next waypoint). A policy that drives into a wall corner toward a waypoint beyond it would
///   otherwise stay there; heading for the goal, it gets only what it gets without the
///   planner.
/// - with `keep_goal`, the goal once handed over because it is near stays for the rest of the
///   episode.
/// - with `detour_patience`, an episode that gets no hop closer to g_node for that many steps
///   takes a detour: NN_out(s) is no longer given to the state (its node from then on is the
///   builder's rule among the others), and the first edge of the path from it is dropped (an
///   edge the policy cannot follow, such as one the RNet joined across a wall). The episode goes
///   on over its own shortest paths without the edge, to the goal's node among those still
///   reachable if g_node is cut off: it plans afresh, a stall or a kept goal is forgotten, and
///   the goal is handed over by hops alone. At most `max_detours` detours per episode.
///
/// It keeps per-episode state (PlannerEpisode: the waypoint), not a stateless query: nearest
/// nodes of consecutive states flicker between neighbouring nodes, and a waypoint chosen afresh
/// at every step would flicker with them; holding it until it is within reach (or passed) keeps
/// the policy on one sub-goal at a time. NN_out / NN_in of new states follow the builder's rule
/// (`nearest_candidates`) from the model alone.
///
/// Cost per state and step: one embedding, one distance per node (num_nodes x feature size
/// multiply-adds), the model's logits against every node (its fast path when it has one), and
/// one or two pair logits; the path itself is O(1) per hop from the memory's next-hop table.
/// A detour costs one or two breadth-first searches over the memory (O(V + E)), and the
/// episode's own paths then hold O(V) entries.
/// The planner is const after construction and may serve several threads, each with its own
/// episodes.
template <ReachabilityModel M, MemoryGraphStorage Storage = CSRGraph>
class GraphPlanner {
 public:
  using S = typename M::scalar_type;
  using memory_type = BasicReachabilityGraph<Storage>;

  /// @pre the graph and the model outlive the planner, which keeps pointers to them (a
  /// temporary does not compile).
  /// @throws std::invalid_argument for a bad config or an empty graph.
  GraphPlanner(const memory_type& graph, const M& model, GraphPlannerConfig config = {})
      : graph_(&graph),
        model_(&model),
        config_((config.validate(), config)),
        chooser_(model, graph.node_embeddings().template cast<S>(),
                 config.nearest_candidates.value_or(graph.nearest_candidates())),
        reverse_(config_.detour_patience > 0 || config_.join_hops > 1
                     ? CSRGraph(graph.graph.topology()).reversed()
                     : CSRGraph()) {}

  template <class G, class Mo>
  requires AnyTemporary<G, Mo> GraphPlanner(G&&, Mo&&, GraphPlannerConfig = {})
  = delete;

  [[nodiscard]] const GraphPlannerConfig& config() const noexcept { return config_; }
  [[nodiscard]] const memory_type& graph() const noexcept { return *graph_; }

  /// Starts an episode toward the goal observation `goal`.
  [[nodiscard]] PlannerEpisode start(const Vector<float>& goal) const {
    PlannerEpisode ep;
    ep.goal = goal;
    const Matrix<S> emb = model_->embed(Matrix<S>(goal.template cast<S>()));
    ep.goal_emb = emb.col(0).template cast<float>();
    typename NodeChooser<M>::Scratch scratch;
    ep.goal_node = node_of(emb.col(0), Direction::kIn, scratch);
    if (own_paths(ep)) ep.detour = paths_without_dropped(ep, ep.goal_node);
    return ep;
  }

  /// The goal to condition the policy on at observation `obs` (the single-state form, for a
  /// robot's control loop); updates the episode's waypoint.
  [[nodiscard]] Vector<float> goal_for(PlannerEpisode& ep, const Vector<float>& obs) const {
    const Matrix<S> emb = model_->embed(Matrix<S>(obs.template cast<S>()));
    typename NodeChooser<M>::Scratch scratch;
    return target(ep, emb.col(0), scratch);
  }

  /// The batch form (for lockstep evaluation): column k of `obs` is a state of `episodes[k]`;
  /// returns one goal per column. Embeds all states in one call and decides in parallel.
  /// @throws std::invalid_argument if the counts differ.
  [[nodiscard]] Matrix<float> goals_for(std::span<PlannerEpisode> episodes,
                                        const Matrix<float>& obs) const {
    GOFRESH_EXPECTS(static_cast<Index>(episodes.size()) == obs.cols(),
                    cat("GraphPlanner::goals_for: ", episodes.size(), " episodes for ", obs.cols(),
                        " observations"));
    const Matrix<S> emb = model_->embed(Matrix<S>(obs.template cast<S>()));
    Matrix<float> out(obs.rows(), obs.cols());
    parallel_for_chunks(obs.cols(), 16, [&](Index, Index b, Index e) {
      typename NodeChooser<M>::Scratch scratch;
      for (Index k = b; k < e; ++k)
        out.col(k) = target(episodes[static_cast<std::size_t>(k)], emb.col(k), scratch);
    });
    return out;
  }

  /// What a fresh episode toward `goal` hands the policy at `obs`: a query for a live state
  /// that keeps no episode (the same as start(goal) followed by goal_for).
  [[nodiscard]] PlannerWaypoint waypoint(const Vector<float>& obs,
                                         const Vector<float>& goal) const {
    PlannerEpisode ep = start(goal);
    Vector<float> target = goal_for(ep, obs);
    return {ep.waypoint, std::move(target)};
  }

  /// Whether the episode follows its own paths (PlannerEpisode::detour) rather than the
  /// memory's: with join_hops, or once it has dropped an edge.
  [[nodiscard]] bool own_paths(const PlannerEpisode& ep) const noexcept {
    return config_.join_hops > 1 || !ep.dropped.empty();
  }

  /// The node the builder's rule gives an embedding in `direction` (NN_out or NN_in).
  template <class Derived>
  [[nodiscard]] Vertex node_of(const Eigen::MatrixBase<Derived>& e, Direction direction,
                               typename NodeChooser<M>::Scratch& scratch) const {
    return chooser_.choose(e, direction, scratch);
  }

 private:
  template <class Derived>
  [[nodiscard]] bool within_reach(const Eigen::MatrixBase<Derived>& e,
                                  const Vector<float>& to) const {
    const Matrix<S> from = e.derived().template cast<S>();
    const Matrix<S> dest = to.template cast<S>();
    return static_cast<double>(model_->logits(from, dest)(0)) > config_.reach_logit;
  }

  // Hops, next hop and reachability toward the episode's goal node: the memory's table, or the
  // episode's own paths once it has dropped an edge.
  [[nodiscard]] bool reaches(const PlannerEpisode& ep, Vertex v) const {
    return !own_paths(ep) ? graph_->paths.reachable(v, ep.goal_node) : ep.detour.reachable(v);
  }
  [[nodiscard]] Index hops(const PlannerEpisode& ep, Vertex v) const {
    return !own_paths(ep) ? static_cast<Index>(graph_->paths.hops(v, ep.goal_node))
                          : static_cast<Index>(ep.detour.distance[static_cast<std::size_t>(v)]);
  }
  [[nodiscard]] Vertex next_hop(const PlannerEpisode& ep, Vertex v) const {
    return !own_paths(ep) ? graph_->paths.next_hop(v, ep.goal_node)
                          : ep.detour.step[static_cast<std::size_t>(v)];
  }

  // The episode's paths to `root` (kToRoot) or from it (kFromRoot) without its dropped edges.
  // Breadth-first over the in-edges, sorted, as the memory's table is built, so that the paths
  // to the goal's node break ties as the table's do.
  [[nodiscard]] PathTree<Vertex> paths_without_dropped(
      const PlannerEpisode& ep, Vertex root,
      PathDirection direction = PathDirection::kToRoot) const {
    const bool to_root = direction == PathDirection::kToRoot;
    std::vector<Vertex> heads;
    auto heads_of = [&](Vertex v) -> const std::vector<Vertex>& {
      heads.clear();
      auto keep = [&](Vertex u) {
        const auto edge = to_root ? std::pair(u, v) : std::pair(v, u);
        if (std::find(ep.dropped.begin(), ep.dropped.end(), edge) == ep.dropped.end())
          heads.push_back(u);
      };
      if (to_root) {
        for (const Vertex u : reverse_.out_edges(v)) keep(u);
      } else {
        for (const auto u : graph_->out_edges(v)) keep(static_cast<Vertex>(u));
      }
      return heads;
    };
    const Vertex n = reverse_.num_vertices();
    if (config_.join_hops <= 1 || graph_->provenance.offsets.size() <= 1)
      return detail::breadth_first<Vertex, false>(n, root, direction, heads_of);
    // Joins weigh join_hops, other edges 1: Dijkstra by scanning (the memory has at most
    // thousands of nodes, and this runs once per episode and detour). detail::dijkstra's
    // priority queue trips GCC 12's -Wnull-dereference (a false positive) when inlined here.
    constexpr auto kFar = PathTree<Vertex>::kUnreachable;
    PathTree<Vertex> t;
    t.root = root;
    t.direction = direction;
    t.distance.assign(static_cast<std::size_t>(n), kFar);
    t.step.assign(static_cast<std::size_t>(n), Vertex{-1});
    std::vector<char> done(static_cast<std::size_t>(n), 0);
    t.distance[static_cast<std::size_t>(root)] = 0;
    t.step[static_cast<std::size_t>(root)] = root;
    for (;;) {
      Vertex v = -1;
      for (Vertex x = 0; x < n; ++x)
        if (!done[static_cast<std::size_t>(x)] && t.distance[static_cast<std::size_t>(x)] != kFar &&
            (v < 0 ||
             t.distance[static_cast<std::size_t>(x)] < t.distance[static_cast<std::size_t>(v)]))
          v = x;
      if (v < 0) break;
      done[static_cast<std::size_t>(v)] = 1;
      for (const Vertex u : heads_of(v)) {
        const bool join = to_root ? graph_->transitions_behind(u, v).empty()
                                  : graph_->transitions_behind(v, u).empty();
        const auto du = t.distance[static_cast<std::size_t>(v)] +
                        (join ? static_cast<std::uint32_t>(config_.join_hops) : 1U);
        if (du < t.distance[static_cast<std::size_t>(u)]) {
          t.distance[static_cast<std::size_t>(u)] = du;
          t.step[static_cast<std::size_t>(u)] = v;
        }
      }
    }
    return t;
  }

  // The state's node: NN_out, among the nodes the episode still gives a state.
  template <class Derived>
  [[nodiscard]] Vertex state_node(const PlannerEpisode& ep, const Eigen::MatrixBase<Derived>& e,
                                  typename NodeChooser<M>::Scratch& scratch) const {
    return ep.state_nodes.empty()
               ? node_of(e, Direction::kOut, scratch)
               : chooser_.choose_among(e, Direction::kOut, ep.state_nodes, scratch);
  }

  // Counts a step without progress toward the goal's node from `here`; after detour_patience of
  // them, takes a detour (GraphPlannerConfig::detour_patience). Returns whether it took one.
  bool detour(PlannerEpisode& ep, Vertex here) const {
    if (!reaches(ep, here)) return false;
    const Index h = hops(ep, here);
    if (h < ep.best_hops) {
      ep.best_hops = h;
      ep.stuck = 0;
      return false;
    }
    if (++ep.stuck < config_.detour_patience || ep.detours >= config_.max_detours) return false;
    ++ep.detours;
    const auto n = static_cast<std::size_t>(graph_->num_nodes());
    if (ep.state_nodes.empty()) ep.state_nodes.assign(n, 1);
    // Keep one node for the state, whatever happens.
    if (std::count(ep.state_nodes.begin(), ep.state_nodes.end(), char{1}) > 1)
      ep.state_nodes[static_cast<std::size_t>(here)] = 0;
    if (h > 0) {
      ep.dropped.emplace_back(here, next_hop(ep, here));
      ep.detour = paths_without_dropped(ep, ep.goal_node);
    }
    ep.stuck = 0;
    ep.best_hops = std::numeric_limits<Index>::max();
    ep.direct = false;
    ep.waypoint = -1;
    ep.hold = false;
    return true;
  }

  // After a detour that cut the goal's node off from the state's: the goal's node by the
  // builder's rule among the nodes `here` still reaches.
  void retarget(PlannerEpisode& ep, Vertex here, typename NodeChooser<M>::Scratch& scratch) const {
    if (!own_paths(ep) || reaches(ep, here)) return;
    const PathTree<Vertex> from = paths_without_dropped(ep, here, PathDirection::kFromRoot);
    std::vector<char> reachable(from.distance.size());
    for (std::size_t v = 0; v < reachable.size(); ++v)
      reachable[v] = static_cast<char>(from.reachable(static_cast<Vertex>(v)));
    const Vertex node =
        chooser_.choose_among(ep.goal_emb.template cast<S>(), Direction::kIn, reachable, scratch);
    if (node >= 0 && node != ep.goal_node) {
      ep.goal_node = node;
      ep.detour = paths_without_dropped(ep, node);
    }
  }

  template <class Derived>
  Vector<float> target(PlannerEpisode& ep, const Eigen::MatrixBase<Derived>& e,
                       typename NodeChooser<M>::Scratch& scratch) const {
    const bool detours = config_.detour_patience > 0;
    if (ep.direct && !detours) return ep.goal;
    Vertex here = state_node(ep, e, scratch);
    if (detours && detour(ep, here)) {
      here = state_node(ep, e, scratch);
      retarget(ep, here, scratch);
      // A fresh plan: the stalls start again, and a stall backs off to where it started.
      ep.stalls = 0;
      ep.passed = here;
    }
    if (ep.direct) return ep.goal;
    const Vertex g = ep.goal_node;
    const Index direct = std::max(config_.lookahead, config_.direct_hops);
    if (!reaches(ep, here) || hops(ep, here) <= direct ||
        (ep.detours == 0 && within_reach(e, ep.goal_emb))) {
      ep.waypoint = -1;
      ep.direct = config_.keep_goal && reaches(ep, here);  // false before: returned above
      return ep.goal;
    }
    // `lookahead` hops from v toward g (g itself if it is nearer).
    const auto ahead = [&](Vertex v) {
      for (Index k = 0; k < config_.lookahead && v != g; ++k) v = next_hop(ep, v);
      return v;
    };
    const Vertex before = ep.waypoint;
    if (ep.waypoint < 0 || !reaches(ep, ep.waypoint) || hops(ep, here) < hops(ep, ep.waypoint)) {
      ep.waypoint = ahead(here);
      ep.hold = false;
      ++ep.replans;
    }
    if (ep.hold && here == ep.waypoint) ep.hold = false;
    while (!ep.hold && ep.waypoint != g &&
           within_reach(e, graph_->graph.node(ep.waypoint).embedding)) {
      ep.passed = ep.waypoint;
      ep.waypoint = ahead(ep.waypoint);
    }
    ep.held = ep.waypoint == before ? ep.held + 1 : 0;
    if (config_.patience > 0 && ep.held >= config_.patience && ep.waypoint != g) {
      ++ep.stalls;
      ep.held = 0;
      if (config_.on_stall == PlannerStall::kNextWaypoint) {
        ep.waypoint = ahead(ep.waypoint);
      } else if (config_.on_stall == PlannerStall::kBackOff && ep.passed >= 0 && ep.stalls < 3) {
        ep.waypoint = ep.passed;
        ep.passed = -1;
        ep.hold = true;
      } else {
        ep.direct = true;
        ep.waypoint = -1;
        return ep.goal;
      }
    }
    if (ep.waypoint == g) {
      ep.waypoint = -1;
      ep.direct = config_.keep_goal;
      return ep.goal;
    }
    return graph_->graph.node(ep.waypoint).observation;
  }

  const memory_type* graph_;
  const M* model_;
  GraphPlannerConfig config_;
  NodeChooser<M> chooser_;
  CSRGraph reverse_;  // the memory's in-edges, for the paths of episodes that drop an edge
};

/// A policy that heads for the planner's waypoints: wraps `policy(obs, goal)` (batched, as
/// `evaluate` calls it) so that each column's goal is replaced by the planner's choice. The
/// episodes start at the first call (their goals are that call's goals); call reset() before
/// the next evaluation.
template <ReachabilityModel M, MemoryGraphStorage Storage, class Policy>
class PlannedPolicy {
 public:
  /// @pre `planner` outlives the policy (a temporary does not compile).
  template <class P>
  requires AnyTemporary<P> PlannedPolicy(P&&, Policy)
  = delete;
  PlannedPolicy(const GraphPlanner<M, Storage>& planner, Policy policy)
      : planner_(&planner), policy_(std::move(policy)) {}

  Matrix<float> operator()(const Matrix<float>& obs, const Matrix<float>& goals) {
    if (static_cast<Index>(episodes_.size()) != goals.cols()) {
      episodes_.clear();
      for (Index k = 0; k < goals.cols(); ++k)
        episodes_.push_back(planner_->start(Vector<float>(goals.col(k))));
    }
    return policy_(obs, planner_->goals_for(episodes_, obs));
  }

  void reset() { episodes_.clear(); }
  [[nodiscard]] const std::vector<PlannerEpisode>& episodes() const noexcept { return episodes_; }

 private:
  const GraphPlanner<M, Storage>* planner_;
  Policy policy_;
  std::vector<PlannerEpisode> episodes_;
};

}  // namespace gofresh
