#include "agent/core/swarm_frame.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <tuple>

#include "agent/core/voronoi.hpp"  // convex_hull_vertices
#include "common/angles.hpp"

namespace swarm {
namespace {

/// Gauss-Newton ends when no unknown moves more than this (m or rad), or after kMaxIterations.
constexpr double kConvergedStep = 1e-10;
constexpr int kMaxIterations = 50;
/// Two markers nearer than this (m) in the field give no rotation.
constexpr double kDistinctMarkersM = 1e-6;

/// One measurement: robot `from` saw a robot or a marker at `z` (m, its own frame).
struct Measurement {
  int from = 0;
  bool marker = false;
  int to = 0;
  double range = 0.0;
  double bearing = 0.0;
  Vec2 z() const { return range * Vec2(std::cos(bearing), std::sin(bearing)); }
};

Eigen::Matrix2d rotation(double heading) {
  Eigen::Matrix2d r;
  r << std::cos(heading), -std::sin(heading), std::sin(heading), std::cos(heading);
  return r;
}

std::string id_list(const std::vector<int>& ids) {
  std::string s;
  for (std::size_t k = 0; k < ids.size(); ++k) s += (k ? ", " : "") + std::to_string(ids[k]);
  return s;
}

/// The surveys as measurements, checked.
std::vector<Measurement> measurements_of(const std::vector<FrameSurvey>& surveys, std::size_t markers) {
  const auto n = surveys.size();
  std::vector<bool> seen(n, false);
  std::vector<Measurement> out;
  auto check = [&](const FrameSurvey& s, const RangeBearing& m, const char* what) {
    if (!(std::isfinite(m.range) && m.range > 0.0 && std::isfinite(m.bearing))) {
      throw FrameError("frame: robot " + std::to_string(s.robot) + "'s survey has a bad reading of " + what + " " +
                       std::to_string(m.id) + ": range " + std::to_string(m.range) + " m, bearing " +
                       std::to_string(m.bearing) + " rad");
    }
  };
  for (const auto& s : surveys) {
    if (static_cast<std::size_t>(s.robot) >= n) {
      throw FrameError("frame: a survey of robot " + std::to_string(s.robot) + " in a swarm of " + std::to_string(n));
    }
    if (seen[static_cast<std::size_t>(s.robot)]) {
      throw FrameError("frame: two surveys of robot " + std::to_string(s.robot));
    }
    seen[static_cast<std::size_t>(s.robot)] = true;
    for (const auto& r : s.robots) {
      if (r.id < 0 || static_cast<std::size_t>(r.id) >= n || r.id == s.robot) {
        throw FrameError("frame: robot " + std::to_string(s.robot) + "'s survey names robot " + std::to_string(r.id) +
                         " (robots 0.." + std::to_string(n - 1) + ", not itself)");
      }
      check(s, r, "robot");
      out.push_back({static_cast<int>(s.robot), false, r.id, r.range, r.bearing});
    }
    for (const auto& m : s.markers) {
      if (m.id < 0 || static_cast<std::size_t>(m.id) >= markers) {
        throw FrameError("frame: robot " + std::to_string(s.robot) + "'s survey names marker " + std::to_string(m.id) +
                         " of " + std::to_string(markers));
      }
      check(s, m, "marker");
      out.push_back({static_cast<int>(s.robot), true, m.id, m.range, m.bearing});
    }
  }
  // Sorted, so that the surveys' order (their arrival) changes no bit of the result.
  std::sort(out.begin(), out.end(), [](const Measurement& a, const Measurement& b) {
    return std::tie(a.from, a.marker, a.to, a.range, a.bearing) < std::tie(b.from, b.marker, b.to, b.range, b.bearing);
  });
  return out;
}

/// A first guess by chaining relative measurements from robot 0 (at the origin, heading 0).
struct Chain {
  std::vector<std::optional<Pose2>> robots;
  std::vector<std::optional<Vec2>> markers;
};

Chain chain_from_robot0(const std::vector<Measurement>& ms, std::size_t robots, std::size_t markers) {
  Chain c{std::vector<std::optional<Pose2>>(robots), std::vector<std::optional<Vec2>>(markers)};
  // The first reading of each ordered pair (the measurements are sorted).
  auto reading = [&](int from, bool marker, int to) -> const Measurement* {
    for (const auto& m : ms) {
      if (m.from == from && m.marker == marker && m.to == to) return &m;
    }
    return nullptr;
  };
  c.robots[0] = Pose2{};
  for (bool progress = true; progress;) {
    progress = false;
    for (const auto& m : ms) {
      const auto& from = c.robots[static_cast<std::size_t>(m.from)];
      if (!from) continue;
      if (m.marker && !c.markers[static_cast<std::size_t>(m.to)]) {
        c.markers[static_cast<std::size_t>(m.to)] = compose(*from, Pose2{m.z(), 0.0}).position;
        progress = true;
      } else if (!m.marker && !c.robots[static_cast<std::size_t>(m.to)]) {
        const Measurement* back = reading(m.to, false, m.from);
        if (!back) continue;
        // i sees j at bearing b_ij, j sees i at b_ji: heading_j = heading_i + b_ij - b_ji + pi.
        const double heading = wrap_angle(from->heading + m.bearing - back->bearing + std::numbers::pi);
        const Vec2 at = compose(*from, Pose2{m.z(), 0.0}).position;
        c.robots[static_cast<std::size_t>(m.to)] = Pose2{at, heading};
        progress = true;
      }
    }
    // A robot that measured two placed markers: its heading from the pair's direction.
    for (std::size_t k = 0; k < robots; ++k) {
      if (c.robots[k]) continue;
      const Measurement* first = nullptr;
      for (const auto& m : ms) {
        if (m.from != static_cast<int>(k) || !m.marker || !c.markers[static_cast<std::size_t>(m.to)]) continue;
        if (!first) {
          first = &m;
        } else if ((*c.markers[static_cast<std::size_t>(m.to)] - *c.markers[static_cast<std::size_t>(first->to)])
                       .norm() > kDistinctMarkersM) {
          const Vec2 in_frame =
              *c.markers[static_cast<std::size_t>(m.to)] - *c.markers[static_cast<std::size_t>(first->to)];
          const Vec2 in_robot = m.z() - first->z();
          const double heading =
              wrap_angle(std::atan2(in_frame.y(), in_frame.x()) - std::atan2(in_robot.y(), in_robot.x()));
          c.robots[k] =
              Pose2{*c.markers[static_cast<std::size_t>(first->to)] - rotation(heading) * first->z(), heading};
          progress = true;
          break;
        }
      }
    }
  }
  return c;
}

/// Gauss-Newton over robot poses and (optionally) marker places. Robot `fixed` (or none:
/// -1) and the markers in `fixed_markers` (or their unknown places) hold.
struct Solve {
  std::vector<Pose2>& robots;
  std::vector<Vec2>& markers;
  const std::vector<bool>& marker_unknown;
  int fixed_robot;
};

/// @return iterations; `rms` gets the residuals' root mean square at the end (m).
int gauss_newton(const std::vector<Measurement>& ms, Solve s, const FrameNoise& noise, double& rms) {
  const double sr = std::max(noise.range_sigma, kMinRangeSigmaM);
  const double sb = std::max(noise.bearing_sigma, kMinBearingSigmaRad);
  std::vector<int> robot_var(s.robots.size(), -1);
  std::vector<int> marker_var(s.markers.size(), -1);
  int size = 0;
  for (std::size_t k = 0; k < s.robots.size(); ++k) {
    if (static_cast<int>(k) != s.fixed_robot) robot_var[k] = size, size += 3;
  }
  for (std::size_t k = 0; k < s.markers.size(); ++k) {
    if (s.marker_unknown[k]) marker_var[k] = size, size += 2;
  }
  int iterations = 0;
  auto residuals = [&](bool accumulate, Eigen::MatrixXd* h, Eigen::VectorXd* g) {
    double sum = 0.0;
    for (const auto& m : ms) {
      const Pose2& from = s.robots[static_cast<std::size_t>(m.from)];
      const Vec2 point =
          m.marker ? s.markers[static_cast<std::size_t>(m.to)] : s.robots[static_cast<std::size_t>(m.to)].position;
      const Eigen::Matrix2d rt = rotation(from.heading).transpose();
      const Vec2 d = point - from.position;
      const Eigen::Vector2d e = rt * d - m.z();
      sum += e.squaredNorm();
      if (!accumulate) continue;
      // The reading's information: sigma_r along the ray, range x sigma_b across it.
      const Vec2 u(std::cos(m.bearing), std::sin(m.bearing));
      const Vec2 across(-u.y(), u.x());
      const double across_sigma = std::max(m.range * sb, kMinRangeSigmaM);
      const Eigen::Matrix2d w =
          u * u.transpose() / (sr * sr) + across * across.transpose() / (across_sigma * across_sigma);
      const double c = std::cos(from.heading), sn = std::sin(from.heading);
      Eigen::Matrix2d drt;  // d(R^T)/d(heading)
      drt << -sn, c, -c, -sn;
      // The blocks: (var offset, Jacobian 2 x k).
      Eigen::Matrix<double, 2, 5> j = Eigen::Matrix<double, 2, 5>::Zero();
      int offs[2] = {-1, -1};
      int widths[2] = {3, 2};
      offs[0] = robot_var[static_cast<std::size_t>(m.from)];
      j.block<2, 2>(0, 0) = -rt;
      j.col(2) = drt * d;
      offs[1] = m.marker ? marker_var[static_cast<std::size_t>(m.to)] : robot_var[static_cast<std::size_t>(m.to)];
      j.block<2, 2>(0, 3) = rt;  // the point's position (a robot's heading does not enter)
      const int cols[2] = {0, 3};
      for (int a = 0; a < 2; ++a) {
        if (offs[a] < 0) continue;
        const auto ja = j.block(0, cols[a], 2, widths[a]);
        g->segment(offs[a], widths[a]) += ja.transpose() * w * e;
        for (int b = 0; b < 2; ++b) {
          if (offs[b] < 0) continue;
          const auto jb = j.block(0, cols[b], 2, widths[b]);
          h->block(offs[a], offs[b], widths[a], widths[b]) += ja.transpose() * w * jb;
        }
      }
    }
    return sum;
  };
  for (; iterations < kMaxIterations; ++iterations) {
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(size, size);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(size);
    residuals(true, &h, &g);
    const Eigen::VectorXd step = h.ldlt().solve(-g);
    if (!step.allFinite()) break;
    for (std::size_t k = 0; k < s.robots.size(); ++k) {
      if (robot_var[k] < 0) continue;
      s.robots[k].position += step.segment<2>(robot_var[k]);
      s.robots[k].heading = wrap_angle(s.robots[k].heading + step(robot_var[k] + 2));
    }
    for (std::size_t k = 0; k < s.markers.size(); ++k) {
      if (marker_var[k] >= 0) s.markers[k] += step.segment<2>(marker_var[k]);
    }
    if (step.size() == 0 || step.cwiseAbs().maxCoeff() < kConvergedStep) {
      ++iterations;
      break;
    }
  }
  rms = ms.empty() ? 0.0 : std::sqrt(residuals(false, nullptr, nullptr) / static_cast<double>(ms.size()));
  return iterations;
}

/// The rigid transform that carries `from` onto `to` in least squares (2-D Kabsch).
Pose2 fit_rigid(const std::vector<Vec2>& from, const std::vector<Vec2>& to) {
  Vec2 cf(0.0, 0.0), ct(0.0, 0.0);
  for (std::size_t k = 0; k < from.size(); ++k) cf += from[k], ct += to[k];
  cf /= static_cast<double>(from.size());
  ct /= static_cast<double>(to.size());
  double dot = 0.0, cross = 0.0;
  for (std::size_t k = 0; k < from.size(); ++k) {
    const Vec2 a = from[k] - cf, b = to[k] - ct;
    dot += a.dot(b);
    cross += a.x() * b.y() - a.y() * b.x();
  }
  const double heading = std::atan2(cross, dot);
  return Pose2{ct - rotation(heading) * cf, heading};
}

}  // namespace

Pose2 compose(const Pose2& a, const Pose2& b) {
  return Pose2{a.position + rotation(a.heading) * b.position, wrap_angle(a.heading + b.heading)};
}

Pose2 inverse(const Pose2& a) { return Pose2{-(rotation(a.heading).transpose() * a.position), wrap_angle(-a.heading)}; }

std::optional<Pose2> locate_by_markers(const std::vector<RangeBearing>& readings, const std::vector<Vec2>& markers,
                                       const Pose2& guess, const FrameNoise& noise) {
  std::vector<Measurement> ms;
  bool distinct = false;
  for (const auto& r : readings) {
    if (r.id < 0 || static_cast<std::size_t>(r.id) >= markers.size() || !(r.range > 0.0)) continue;
    if (!ms.empty()) {
      distinct = distinct ||
                 (markers[static_cast<std::size_t>(r.id)] - markers[static_cast<std::size_t>(ms.front().to)]).norm() >
                     kDistinctMarkersM;
    }
    ms.push_back({0, true, r.id, r.range, r.bearing});
  }
  if (ms.empty()) return std::nullopt;
  if (!distinct) {
    const Measurement& m = ms.front();
    return Pose2{markers[static_cast<std::size_t>(m.to)] - rotation(guess.heading) * m.z(), guess.heading};
  }
  std::vector<Pose2> robot{guess};
  std::vector<Vec2> fixed = markers;
  const std::vector<bool> none(markers.size(), false);
  double rms = 0.0;
  gauss_newton(ms, Solve{robot, fixed, none, -1}, noise, rms);
  return robot.front();
}

AgreedFrame agree_frame(const std::vector<FrameSurvey>& surveys, const std::vector<Vec2>& markers,
                        const FrameNoise& noise) {
  const std::size_t n = surveys.size();
  if (n == 0) throw FrameError("frame: no survey");
  const std::vector<Measurement> ms = measurements_of(surveys, markers.size());
  const Chain chain = chain_from_robot0(ms, n, markers.size());
  std::vector<int> unplaced;
  for (std::size_t k = 0; k < n; ++k) {
    if (!chain.robots[k]) unplaced.push_back(static_cast<int>(k));
  }
  if (!unplaced.empty()) {
    throw FrameError("frame: the range graph is not connected: robots " + id_list(unplaced) +
                     " share no two-way range and bearing with robot 0's group, nor two markers it placed");
  }
  std::vector<int> seen_markers;
  for (std::size_t k = 0; k < markers.size(); ++k) {
    if (chain.markers[k]) seen_markers.push_back(static_cast<int>(k));
  }
  bool distinct = false;
  for (int k : seen_markers)
    distinct =
        distinct || (markers[static_cast<std::size_t>(k)] - markers[static_cast<std::size_t>(seen_markers[0])]).norm() >
                        kDistinctMarkersM;
  if (!distinct) {
    throw FrameError("frame: the swarm sees " + std::to_string(seen_markers.size()) + " distinct marker(s)" +
                     (seen_markers.empty() ? "" : " (" + id_list(seen_markers) + ")") +
                     ": at least two are needed to place the field's edges");
  }
  AgreedFrame out;
  // The reference: the lowest id on the hull of the chained starts; the swarm frame is its start.
  std::vector<Vec2> starts;
  for (const auto& r : chain.robots) starts.push_back(r->position);
  const std::vector<std::size_t> hull = convex_hull_vertices(starts);
  out.reference = static_cast<RobotId>(hull.empty() ? 0 : *std::min_element(hull.begin(), hull.end()));
  const Pose2 to_reference = inverse(*chain.robots[static_cast<std::size_t>(out.reference)]);
  std::vector<Pose2> poses;
  for (const auto& r : chain.robots) poses.push_back(compose(to_reference, *r));
  std::vector<Vec2> marker_places(markers.size(), Vec2(0.0, 0.0));
  std::vector<bool> unknown(markers.size(), false);
  for (int k : seen_markers) {
    marker_places[static_cast<std::size_t>(k)] =
        compose(to_reference, Pose2{*chain.markers[static_cast<std::size_t>(k)], 0.0}).position;
    unknown[static_cast<std::size_t>(k)] = true;
  }
  double rms = 0.0;
  out.iterations = gauss_newton(ms, Solve{poses, marker_places, unknown, static_cast<int>(out.reference)}, noise, rms);
  poses[static_cast<std::size_t>(out.reference)] = Pose2{};
  out.swarm_poses = poses;
  // The field's edges in the swarm frame: the markers' places fitted to their surveyed ones.
  std::vector<Vec2> from, to;
  for (int k : seen_markers) {
    from.push_back(marker_places[static_cast<std::size_t>(k)]);
    to.push_back(markers[static_cast<std::size_t>(k)]);
  }
  out.swarm_in_field = fit_rigid(from, to);
  for (auto& p : poses) p = compose(out.swarm_in_field, p);
  std::vector<Vec2> surveyed = markers;
  const std::vector<bool> none(markers.size(), false);
  out.iterations += gauss_newton(ms, Solve{poses, surveyed, none, -1}, noise, rms);
  out.field_poses = poses;
  out.rms_residual_m = rms;
  return out;
}

}  // namespace swarm
