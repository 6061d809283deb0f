#pragma once
/// The swarm's frame (paper Algorithm 1, step 1: "construct a local coordinate system by
/// selecting one reference point and using the relative position between the robots").
/// From what every robot measures at the start, in its own frame (range and bearing to
/// the robots and markers within its localization range), the start pose of every robot
/// in one frame. A pure function of the surveys: every agent that holds the same surveys
/// computes the same frame, bit for bit. docs/localization.md says why this method.
#include <optional>
#include <stdexcept>
#include <vector>

#include "common/messages.hpp"
#include "common/types.hpp"

namespace swarm {

/// What one robot measured at the start, in its own frame (its odometry's origin).
struct FrameSurvey {
  RobotId robot = 0;
  /// Other robots: id, range (m, centre to centre), bearing (rad, robot frame).
  std::vector<RangeBearing> robots;
  /// Markers: id = index into the markers' field positions; range (m), bearing (rad, robot frame).
  std::vector<RangeBearing> markers;
};

/// The measurement noise the solve weighs by (Gaussian sigmas). Zero is taken as a floor
/// (kMinRangeSigmaM, kMinBearingSigmaRad) so that exact measurements weigh finitely.
struct FrameNoise {
  double range_sigma = 0.0;    ///< m
  double bearing_sigma = 0.0;  ///< rad
};
inline constexpr double kMinRangeSigmaM = 1e-3;
inline constexpr double kMinBearingSigmaRad = 1e-3;

/// What agree_frame found.
struct AgreedFrame {
  /// The robot whose start is the swarm frame's origin and axes: the lowest id among the
  /// robots on the convex hull of the starts (the paper's reference point on the hull).
  RobotId reference = 0;
  /// Each robot's start pose in the swarm frame (the reference at (0, 0, 0)), from the
  /// robots' and the markers' measurements, the markers' places unknown.
  std::vector<Pose2> swarm_poses;
  /// The swarm frame in the field frame (m, rad): a point p of the swarm frame is
  /// R(heading) p + position in the field's. The least-squares fit of the markers'
  /// places in the swarm frame to their surveyed places.
  Pose2 swarm_in_field;
  /// Each robot's start pose in the field frame (m, rad): the swarm poses carried over by
  /// swarm_in_field, then solved again with the markers fixed at their surveyed places.
  std::vector<Pose2> field_poses;
  /// Root mean square of the measurement residuals of the field solve (m).
  double rms_residual_m = 0.0;
  /// Gauss-Newton iterations of the two solves together.
  int iterations = 0;
};

/// Why there is no frame, naming the robots or markers at fault.
class FrameError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Pose `b`, given in the frame of pose `a`, in a's own frame's parent (m, rad).
Pose2 compose(const Pose2& a, const Pose2& b);
/// The parent frame's pose in the frame of `a`: compose(a, inverse(a)) is the identity.
Pose2 inverse(const Pose2& a);

/// Where the markers a robot measured put it (m, rad, the markers' frame), by least
/// squares from `guess`: two or more distinct markers fix the whole pose; one fixes the
/// position at the guess's heading.
/// @return none without a marker reading
std::optional<Pose2> locate_by_markers(const std::vector<RangeBearing>& readings, const std::vector<Vec2>& markers,
                                       const Pose2& guess, const FrameNoise& noise);

/// The swarm's frame from every robot's survey (any order, one per robot 0..n-1).
///
/// A robot is placed from a placed robot when each measured the other (their relative
/// pose), or from two placed markers it measured; a marker from a placed robot that
/// measured it. The range graph needs to be connected in that sense, not complete: a
/// robot that sees neither the reference nor a marker is placed through its neighbours.
/// Then Gauss-Newton over every measurement, weighted by `noise`.
/// @param markers the markers' surveyed places (m, field frame)
/// @throws FrameError if a survey is missing, repeated or names an unknown robot or
///         marker or a bad range; if some robots cannot be placed (the range graph is
///         not connected: it names them); if fewer than two distinct markers are seen
///         (the field's edges cannot be placed in the swarm frame).
AgreedFrame agree_frame(const std::vector<FrameSurvey>& surveys, const std::vector<Vec2>& markers,
                        const FrameNoise& noise);

}  // namespace swarm
