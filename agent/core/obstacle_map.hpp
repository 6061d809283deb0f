#pragma once
/// Which grid cells lie inside obstacles, learned from the proximity ring's readings only
/// (issue #4: the agent never reads obstacle ground truth).
///
/// Every hit is a point of an obstacle's boundary. Hits are kept on a raster of L/8 and
/// grouped: hits within L/2 of each other belong to one obstacle. For a convex obstacle
/// (the scenarios' circles and convex polygons) the convex hull of its boundary points
/// lies inside it, so a cell centre deeper than `margin` inside a group's hull is inside
/// the obstacle: it is blocked, and needs no visit. The hull grows toward the obstacle as
/// robots see more of its sides, and never covers free ground (two obstacles closer than
/// L/2 would be taken for one).
///
/// Moving obstacles leave hits behind. Each hit keeps a probe point 3 raster steps
/// beyond it along its ray: inside a static obstacle that point is never seen free
/// again, but once a moving one has gone, a ray passes it without a hit and the hit is
/// dropped, so the swept ground is not blocked once a robot has seen it free. Hits whose
/// probe lies beyond the rays' reach are left out until the robot is nearer. (The probe,
/// not the hit itself: rays that graze a static obstacle pass right by its boundary.)
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "common/grid.hpp"
#include "common/messages.hpp"
#include "common/types.hpp"

namespace swarm {

class ObstacleMap {
 public:
  /// @param rays rays of the ring (ray k at bearing 2 pi k / rays from the heading)
  /// @param range reach (m) of the rays
  /// @param margin how deep (m) inside a hull a cell centre must lie to be blocked: more
  ///        than the range noise, so that noisy hits do not block free centres
  /// @throws std::invalid_argument if rays < 1, range <= 0 or margin < 0
  ObstacleMap(const Grid& grid, int rays, double range, double margin);

  /// Takes one frame of readings at `pose` (swarm frame).
  /// @returns true if the blocked cells changed
  bool observe(const Pose2& pose, const std::vector<ObstacleReading>& readings);

  bool blocked(CellIndex cell) const { return blocked_[cell] != 0; }
  /// Blocked cells, increasing.
  std::vector<CellIndex> blocked_cells() const;

 private:
  using Key = std::int64_t;
  Key key_of(const Vec2& p) const;
  Vec2 point_of(Key k) const;
  void mark_free(const Vec2& from, const Vec2& dir, double length);
  void rebuild();

  const Grid* grid_;
  int rays_;
  double range_;
  double margin_;
  double quantum_;
  /// Hit raster point -> its probe's raster point.
  std::unordered_map<Key, Key> hits_;
  /// Probe raster point -> hits that hold it.
  std::unordered_multimap<Key, Key> probes_;
  std::unordered_set<Key> free_;
  bool dirty_ = false;
  std::vector<std::uint8_t> blocked_;
};

}  // namespace swarm
