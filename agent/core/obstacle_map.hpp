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

  /// A hit's raster point (HitRaster with step L/8).
  using Key = HitRaster::Key;
  /// The raster of hits for a grid: step L/8 over its field.
  static HitRaster raster_of(const Grid& grid) {
    return HitRaster(grid.cell_length() / 8.0, grid.field().width, grid.field().height);
  }

  /// Takes one frame of readings at `pose` (swarm frame); blocked() changes at update().
  /// @returns true if the own hits changed
  bool observe(const Pose2& pose, const std::vector<ObstacleReading>& readings);
  /// The own hits, increasing.
  std::vector<Key> hits() const;
  /// Replaces the hits peer `peer` reported (keys increasing, each valid_key()).
  void set_peer_hits(int peer, std::vector<Key> keys);
  /// Recomputes the blocked cells from the own and the peers' hits if any changed.
  /// @returns true if the blocked cells changed
  bool update();
  /// The key names a raster point of the field (or within a raster step of its edges).
  bool valid_key(Key key) const { return raster_.valid(key); }

  bool blocked(CellIndex cell) const { return blocked_[cell] != 0; }
  /// Blocked cells, increasing.
  std::vector<CellIndex> blocked_cells() const;

 private:
  Key key_of(const Vec2& p) const { return raster_.key_of(p); }
  Vec2 point_of(Key k) const { return raster_.point_of(k); }
  void mark_free(const Vec2& from, const Vec2& dir, double length);
  void rebuild();

  const Grid* grid_;
  HitRaster raster_;
  int rays_;
  double range_;
  double margin_;
  double quantum_;
  /// Hit raster point -> its probe's raster point.
  std::unordered_map<Key, Key> hits_;
  /// Probe raster point -> hits that hold it.
  std::unordered_multimap<Key, Key> probes_;
  std::unordered_set<Key> free_;
  std::unordered_map<int, std::vector<Key>> peer_hits_;
  bool dirty_ = false;
  std::vector<std::uint8_t> blocked_;
};

}  // namespace swarm
