#pragma once
/// Where another robot is, from the true poses its bridge reports (`RobotTruth`, docs/robot-bridge.md):
/// what swarm_bridge_sim's range sensing measures. Pure, no DDS.
#include "common/types.hpp"

namespace swarm::bridge {

/// One peer's reported track: its newest pose, that pose's time and the velocity between
/// its last two poses.
struct PeerTrack {
  /// The newest reported pose (m, m, rad; mission frame).
  Pose2 pose;
  /// The time the newest pose holds at (s, system clock; the sample's source timestamp). 0: none yet.
  double holds_at_s = 0.0;
  /// The velocity between the last two poses (m/s, mission frame); 0 after the first one
  /// or after a silence of a second or more.
  Vec2 velocity{0.0, 0.0};

  /// Takes a pose holding at `holds_at_s`.
  /// @return false (and keeps the track) when it is not newer than the pose held
  bool take(const Pose2& reported, double reported_at_s);

  /// Where the peer is at `t_s` (system clock). Up to `horizon_s` past its pose's time it
  /// has moved on at its velocity (its next report is on its way). Past that its reports
  /// stopped: it stands at its last pose, as swarm_observe takes it to, since a robot
  /// whose bridge died stands where it last was. (Held at the horizon instead, a robot
  /// killed at full speed was sensed two steps of its motion from where it stood, and a
  /// robot that came near it touched it.) Before its pose's time it is moved back at most
  /// `horizon_s`.
  Vec2 position_at(double t_s, double horizon_s) const;
};

}  // namespace swarm::bridge
