#include "deploy/bridge/peer_track.hpp"

#include <algorithm>

namespace swarm::bridge {

namespace {
/// Poses further apart than this (s) give no velocity: the peer was silent in between.
constexpr double kVelocityGapS = 1.0;
}  // namespace

bool PeerTrack::take(const Pose2& reported, double reported_at_s) {
  const double dt = reported_at_s - holds_at_s;
  const bool first = holds_at_s <= 0.0;
  if (!first && dt <= 0.0) return false;
  velocity = !first && dt < kVelocityGapS ? Vec2((reported.position - pose.position) / dt) : Vec2(0.0, 0.0);
  pose = reported;
  holds_at_s = reported_at_s;
  return true;
}

Vec2 PeerTrack::position_at(double t_s, double horizon_s) const {
  const double dt = t_s - holds_at_s;
  if (dt > horizon_s) return pose.position;
  return pose.position + velocity * std::max(dt, -horizon_s);
}

}  // namespace swarm::bridge
