#pragma once
/// Which grid cells lie inside obstacles, learned from the proximity ring's readings only
/// (issue #4: the agent never reads obstacle ground truth).
///
/// Every hit is a point of an obstacle's boundary, seen from one side: it keeps the
/// direction back to the robot (in 16 sectors). Hits are kept on a raster of L/8 and
/// grouped: hits within L/2 of each other belong to one obstacle. A cell centre is
/// blocked (inside an obstacle: it needs no visit) when it lies deeper than `margin`
/// inside its group's convex hull, and behind the boundary at its nearest hit: on the far
/// side of the line through that hit along the boundary there (the boundary's direction
/// from the hits around it, its outside from the side the robots saw it from). For one
/// convex obstacle (the scenarios' circles and convex polygons) the second test always
/// holds inside the hull; where touching obstacles form a concave pocket, whose inside
/// the one hull of their hits covers, the pocket's centres lie in front of the walls
/// robots saw from inside it, and are free. A pocket no robot has looked into stays
/// blocked until one does from its mouth.
///
/// Moving obstacles leave hits behind. Each hit keeps a probe point 3 raster steps
/// beyond it along its ray: inside a static obstacle that point is never seen free
/// again, but once a moving one has gone, a ray passes it without a hit and the hit is
/// dropped, so the swept ground is not blocked once a robot has seen it free. Hits whose
/// probe lies beyond the rays' reach are left out until the robot is nearer. (The probe,
/// not the hit itself: rays that graze a static obstacle pass right by its boundary.)
///
/// One robot sees a large obstacle from its own side only, and the hull of that arc is a
/// thin sliver: centres deeper inside stay unblocked and can never be covered. So the
/// robots share their hits (the coverage deltas carry them) and each map groups the hits
/// of all robots: the whole boundary, and the whole footprint. A peer's hits are its own
/// business: it drops those whose probes it sees free.
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "common/grid.hpp"
#include "common/hit_raster.hpp"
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

  /// A hit: its raster point (HitRaster with step L/8) and the sector it was seen from
  /// (HitRaster::hit_key).
  using Key = HitRaster::Key;
  /// The raster of hits for a grid: step L/8 over its field.
  static HitRaster raster_of(const Grid& grid) {
    return HitRaster(grid.cell_length() / 8.0, grid.field().width, grid.field().height);
  }

  /// Takes one frame of readings at `pose` (swarm frame) at step `step`; blocked()
  /// changes at update().
  /// @returns true if the own hits changed
  bool observe(const Pose2& pose, const std::vector<ObstacleReading>& readings, Step step = 0);
  /// Own hits not seen again for more than `steps` steps are dropped (0: kept until seen
  /// free). For missions with moving obstacles: a robot that saw one pass and went away
  /// would otherwise report its hits, and block the swept ground, forever.
  void set_hit_lifetime(Step steps) { hit_lifetime_ = steps; }
  /// The own hits, increasing.
  std::vector<Key> hits() const;
  /// Replaces the hits peer `peer` reported (keys increasing, each valid_key()).
  void set_peer_hits(int peer, std::vector<Key> keys);
  /// The peers' hits, by peer id.
  const std::unordered_map<int, std::vector<Key>>& peer_hits() const { return peer_hits_; }
  /// Recomputes the blocked cells from the own and the peers' hits if any changed.
  /// @returns true if the blocked cells changed
  bool update();
  /// The key names a raster point of the field (or within a raster step of its edges).
  bool valid_key(Key key) const { return raster_.valid_hit(key); }

  bool blocked(CellIndex cell) const { return blocked_[cell] != 0; }
  /// Blocked cells, increasing.
  std::vector<CellIndex> blocked_cells() const;

 private:
  Key key_of(const Vec2& p) const { return raster_.key_of(p); }
  Vec2 point_of(Key k) const { return raster_.point_of(k); }
  void mark_free(const Vec2& from, const Vec2& dir, double length);
  void rebuild();
  /// Blocks the cells inside the obstacle of one group of hits (raster points; `all`:
  /// raster point -> hit key of every hit).
  void block_group(const std::vector<Key>& group, const std::unordered_map<Key, Key>& all);
  /// For each cell of the box of w x h cells from column c0, row r0 (row by row): the
  /// index of the nearest of `points` (close to it: a distance transform of the labels).
  std::vector<int> nearest_points(const std::vector<Vec2>& points, int c0, int r0, int w, int h) const;
  /// Unit normal of the boundary at hit raster point `point`, toward the side it was seen from.
  Vec2 outward_normal(Key point, const std::unordered_map<Key, Key>& all) const;

  const Grid* grid_;
  HitRaster raster_;
  int rays_;
  double range_;
  double margin_;
  double quantum_;
  struct Hit {
    Key probe;  ///< the probe's raster point
    Key key;    ///< the hit's key (point and sector)
    Step seen;  ///< the last step a ray hit it
  };
  void drop_expired(Step step);
  Step hit_lifetime_ = 0;
  /// Hit raster point -> the hit there.
  std::unordered_map<Key, Hit> hits_;
  /// Probe raster point -> hits that hold it.
  std::unordered_multimap<Key, Key> probes_;
  std::unordered_set<Key> free_;
  std::unordered_map<int, std::vector<Key>> peer_hits_;
  bool dirty_ = false;
  std::vector<std::uint8_t> blocked_;
};

}  // namespace swarm
