#pragma once
/// The local topological graph of paper Sec. IV-D over polygonal obstacles:
/// candidate nodes on a lattice and in the middle of every narrow gap
/// between obstacles (doors), each one that lies in or too near an
/// obstacle moved perpendicular to that obstacle's nearest edge until it is
/// outside with the required clearance (dropped if that fails); edges
/// between mutually visible nodes whose segment keeps the clearance from
/// every obstacle; the shortest topological route from start to goal by
/// Dijkstra, shortened by line of sight. `planSegmented` then runs Hybrid A*
/// between consecutive waypoints of that route (the paper's segmented
/// search), or directly when the goal is near.

#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/option_table.h"
#include "skills/planning/hybrid_astar.h"

namespace trolleybot::skills {

struct TopologicalGraphOptions {
  double spacing = 1.0;         ///< [m] between candidate nodes
  double clearance = 0.4;       ///< [m] nodes and edges keep this from every obstacle (half the width + margin)
  double connect_radius = 2.5;  ///< [m] nodes nearer than this are joined when visible
  int push_iterations = 4;      ///< push-outs per node (a push may land near another obstacle)
  double max_gap = 2.0;         ///< [m] gaps between obstacles up to this (doors) get a node at their middle
  bool isValid(std::string* why) const;
};
/// Its option table (the one range check).
const OptionTable<TopologicalGraphOptions>& topologicalGraphOptionTable();

class TopologicalGraph {
 public:
  /// `obstacles`: simple polygons; nodes are laid over [lo, hi]. Throws
  /// InputError for invalid options or a degenerate box.
  TopologicalGraph(std::vector<Polygon2> obstacles, const Vec2& lo, const Vec2& hi,
                   const TopologicalGraphOptions& options = {});

  struct Node {
    Vec2 position;
    bool pushed = false;  ///< moved out of or away from an obstacle
  };
  const std::vector<Node>& nodes() const { return nodes_; }
  /// Per node: (neighbour, length).
  const std::vector<std::vector<std::pair<int, double>>>& edges() const { return edges_; }

  /// [m] from p to the nearest obstacle (negative inside one), looked up to
  /// `horizon` metres away (farther counts as `horizon`).
  double clearance(const Vec2& p, double horizon = 3.0) const;
  /// Whether the segment keeps the clearance from every obstacle.
  bool visible(const Vec2& a, const Vec2& b) const;
  /// p moved perpendicular to the nearest edge until it is clear, or nothing.
  std::optional<Vec2> pushOut(const Vec2& p) const;
  /// The shortest route through the graph (start and goal joined to the
  /// nodes they see), shortened by line of sight; empty when none.
  std::vector<Vec2> route(const Vec2& start, const Vec2& goal) const;

  const TopologicalGraphOptions& options() const { return options_; }

 private:
  struct Edge {
    Segment2 segment;
    int polygon;
  };
  /// The bucket column / row of a coordinate (clamped to the grid).
  int bucketX(double x) const;
  int bucketY(double y) const;
  /// Obstacle edges whose bounding boxes meet [lo, hi] (bucketed).
  void edgesNear(const Vec2& lo, const Vec2& hi, std::vector<int>* out) const;

  std::vector<Polygon2> obstacles_;
  TopologicalGraphOptions options_;
  std::vector<Edge> obstacle_edges_;
  Vec2 bucket_origin_;
  double bucket_size_ = 1.0;
  int bucket_nx_ = 0, bucket_ny_ = 0;
  std::vector<std::vector<int>> buckets_;
  mutable std::vector<int> stamp_;  ///< de-duplicates edges across buckets
  mutable int stamp_now_ = 0;
  std::vector<Node> nodes_;
  std::vector<std::vector<std::pair<int, double>>> edges_;
};

struct SegmentedPlan {
  PlanResult plan;                ///< the whole path (its status is the search's)
  std::vector<Vec2> waypoints;    ///< the topological route used (empty: searched directly)
  int segments = 0;               ///< Hybrid A* searches that make up the path
  bool fell_back_direct = false;  ///< a segment failed and the whole query was searched directly
};

/// Hybrid A* along the graph's route between consecutive waypoints (heading
/// at a waypoint: along the route), or directly when the goal is within
/// `direct_distance` and in sight, or when the graph has no route. Never
/// throws for an unreachable goal.
SegmentedPlan planSegmented(const HybridAStar& planner, const TopologicalGraph& graph, const Pose2& start,
                            const Pose2& goal, double direct_distance = 4.0);

}  // namespace trolleybot::skills
