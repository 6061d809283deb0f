#include "agent/core/agent_core.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

namespace swarm {
namespace {

/// Steps a target's last shared sighting is extrapolated at most (see predicted_target).
constexpr Step kMaxPredictionSteps = 100;
/// A target nobody has reported for this many steps (3 exchanges at K = 10) is lost for
/// the robots that reach its predicted position without seeing it: they search for it.
constexpr Step kLostAfterSteps = 30;
/// Smallest search radius (m) around a lost target's last sighting.
constexpr double kMinSearchRadius = 5.0;
/// In missions with moving obstacles, own obstacle hits not seen again for this many
/// steps are dropped (ObstacleMap::set_hit_lifetime): long enough that a robot going
/// round a static obstacle keeps the hits of its far side.
constexpr Step kMovingObstacleHitLifetime = 150;
/// Steps in a row a robot commanded to move (at least kMinCommand m per step) may stay
/// exactly where it was before it takes its motors for failed.
constexpr int kMotorFailureSteps = 10;
constexpr double kMinCommand = 1e-3;
/// Exchanges at which a peer well within the proximity range (by its own delta) was not
/// among the readings, before a robot takes its sensor for blind.
constexpr int kBlindAfterExchanges = 2;

}  // namespace

namespace {

/// Robot-frame range and bearing to an offset in the mission frame's axes.
template <typename Reading>
std::vector<Vec2> mission_frame_offsets(const std::vector<Reading>& readings, const Pose2& own) {
  std::vector<Vec2> out;
  out.reserve(readings.size());
  for (const auto& n : readings) {
    const double angle = own.heading + n.bearing;
    out.emplace_back(n.range * std::cos(angle), n.range * std::sin(angle));
  }
  return out;
}

}  // namespace

std::vector<Vec2> MissionFrameLocalization::offsets(const std::vector<RangeBearing>& readings, const Pose2& own) const {
  return mission_frame_offsets(readings, own);
}

std::vector<Vec2> MissionFrameLocalization::offsets(const std::vector<ObstacleReading>& readings, const Pose2& own) const {
  return mission_frame_offsets(readings, own);
}

AgentCore::AgentCore(const MissionConfig& mission, RobotId self)
    : mission_(mission), self_(self), grid_(mission.field, mission.grid_length()),
      exchange_period_(std::max(1, mission.exchange_period())),
      controller_(make_controller(mission.controller, grid_)),
      localization_(std::make_unique<MissionFrameLocalization>()), rng_(make_stream(mission.seed, self)),
      lanes_(grid_, mission.controller.bc.sweep_lanes, mission.sensing_range),
      sweep_(grid_, lanes_, mission.sensing_range), coverage_(mission.robots.count, grid_.cell_count()),
      // The margin exceeds the range noise, so noisy hits block no free centre.
      obstacle_map_(grid_, std::max(1, mission.obstacle_sensing.rays), mission.obstacle_range(),
                    std::max(0.2, 3.0 * mission.obstacle_sensing.range_noise)) {
  const double body = mission.robots.body_radius;
  robot_clearance_ = mission.robot_clearance();
  double target_body = 0.0;
  for (const auto& t : mission.targets) {
    target_body = std::max(target_body, t.body_radius);
    target_speed_limit_ = std::max(target_speed_limit_, t.motion.top_speed());
  }
  for (const auto& o : mission.obstacles) obstacle_speed_limit_ = std::max(obstacle_speed_limit_, o.motion.top_speed());
  if (obstacle_speed_limit_ > 0.0) obstacle_map_.set_hit_lifetime(kMovingObstacleHitLifetime);
  dead_.assign(static_cast<std::size_t>(mission.robots.count), false);
  retired_.assign(dead_.size(), false);
  dead_since_.assign(dead_.size(), std::nullopt);
  past_deaths_.assign(dead_.size(), {});
  target_clearance_ = 2.0 * body + target_body;
  obstacle_clearance_ = 2.0 * body;  // a body and a body's margin
  if (self >= mission.robots.count) {
    throw std::invalid_argument("agent: robot id " + std::to_string(self) + " out of range (robots: " +
                                std::to_string(mission.robots.count) + ")");
  }
  peer_hit_steps_.assign(static_cast<std::size_t>(mission.robots.count), 0);
  blocked_.assign(grid_.cell_count(), 0);
}

void AgentCore::count_newly_covered(CellIndex c) {
  if (!owner_.empty()) {
    CellWork& w = cell_work_[owner_[c]];
    --w.remaining;
    uncovered_sum_[owner_[c]] -= grid_.centre(c);
  }
  if (!own_cell_.empty() && own_cell_[c]) --own_uncovered_;
  if (!work_mask_.empty() && work_mask_[c]) --work_uncovered_;
}

void AgentCore::count_newly_open(CellIndex c) {
  if (!owner_.empty()) {
    CellWork& w = cell_work_[owner_[c]];
    ++w.remaining;
    uncovered_sum_[owner_[c]] += grid_.centre(c);
  }
  if (!own_cell_.empty() && own_cell_[c]) ++own_uncovered_;
  if (!work_mask_.empty() && work_mask_[c]) ++work_uncovered_;
}

void AgentCore::record_visits(const std::vector<CellIndex>& cells) {
  for (CellIndex c : cells) {
    const bool was_uncovered = !coverage_.covered(c);
    coverage_.add_visit(self_, c);
    if (was_uncovered) note_covered(c);
  }
}

void AgentCore::note_covered(CellIndex c) {
  if (blocked_[c]) {
    --blocked_uncovered_;  // it counted as done already
  } else {
    count_newly_covered(c);
  }
}

void AgentCore::set_blocked(const std::vector<CellIndex>& cells) {
  std::vector<CellIndex> gone, added;
  std::set_difference(blocked_cells_.begin(), blocked_cells_.end(), cells.begin(), cells.end(), std::back_inserter(gone));
  std::set_difference(cells.begin(), cells.end(), blocked_cells_.begin(), blocked_cells_.end(), std::back_inserter(added));
  blocked_cells_ = cells;
  for (CellIndex c : added) {
    blocked_[c] = 1;
    if (coverage_.covered(c)) continue;
    ++blocked_uncovered_;
    count_newly_covered(c);
  }
  for (CellIndex c : gone) {
    blocked_[c] = 0;
    if (coverage_.covered(c)) continue;
    --blocked_uncovered_;
    count_newly_open(c);
  }
}

void AgentCore::observe(const SensingFrame& sensing) {
  if (sensing.robot != self_) throw std::invalid_argument("agent: sensing for another robot");
  if (last_ && sensing.step != last_->step + 1) {
    throw std::invalid_argument("agent: sensing step " + std::to_string(sensing.step) + " after " +
                                std::to_string(last_->step));
  }
  const Pose2 pose = localization_->own_pose(sensing);
  if (last_) {
    const bool motionless = last_command_.norm() >= kMinCommand && (pose.position - pose_.position).norm() < 1e-9;
    motionless_steps_ = motionless ? motionless_steps_ + 1 : 0;
    if (motionless_steps_ >= kMotorFailureSteps) disabled_ = true;
  }
  if (!last_) {
    record_visits(sweep_.place(pose.position));
  } else {
    record_visits(sweep_.move(pose_.position, pose.position));
  }
  pose_ = pose;
  last_ = sensing;
  // Free rays only matter while the robot holds hits (they drop those of obstacles that
  // moved away); an open field costs nothing.
  if (!sensing.obstacles.empty() || own_hits_) {
    obstacle_map_.observe(pose_, sensing.obstacles, sensing.step);
    own_hits_ = true;
  }
  track_target_bodies();
  seen_before_.swap(seen_now_);
  seen_now_.clear();
  own_velocity_.clear();
  const auto target_offsets = localization_->offsets(sensing.targets, pose_);
  for (std::size_t i = 0; i < sensing.targets.size(); ++i) {
    const TargetReport seen{sensing.targets[i].id, self_, sensing.step, Vec2(pose_.position + target_offsets[i])};
    seen_now_[seen.target] = seen.position;
    if (const auto before = seen_before_.find(seen.target); before != seen_before_.end()) {
      own_velocity_[seen.target] = seen.position - before->second;
    }
    auto [unsent, first] = unsent_sightings_.try_emplace(seen.target, seen, seen);
    if (!first) unsent->second.second = seen;
    if (merge_target(seen)) {
      pending_reports_.push_back(seen);
      leading_ = true;
    }
  }
}

void AgentCore::track_target_bodies() {
  bodies_before_.swap(bodies_now_);
  bodies_now_.clear();
  target_bodies_.clear();
  const auto offsets = localization_->offsets(last_->target_bodies, pose_);
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    const int id = last_->target_bodies[i].id;
    const Vec2 position = pose_.position + offsets[i];
    MovingBody body{offsets[i], std::nullopt};
    if (const auto before = bodies_before_.find(id); before != bodies_before_.end()) body.velocity = position - before->second;
    bodies_now_[id] = position;
    target_bodies_.push_back(body);
  }
}

bool AgentCore::merge_target(const TargetReport& report) {
  auto [it, inserted] = known_targets_.try_emplace(report.target, report);
  if (inserted) return true;
  // Every agent keeps the earliest sighting (ties: lowest reporter id), whatever the order.
  TargetReport& known = it->second;
  if (report.step < known.step || (report.step == known.step && report.reporter < known.reporter)) {
    known = report;
  }
  return false;
}

void AgentCore::merge_sighting(const TargetReport& sighting) {
  auto& by_step = shared_targets_[sighting.target];
  auto [it, inserted] = by_step.try_emplace(sighting.step, sighting);
  if (!inserted && sighting.reporter < it->second.reporter) it->second = sighting;
  while (by_step.size() > 2) by_step.erase(by_step.begin());
}

Vec2 AgentCore::shared_velocity(int target) const {
  const auto shared = shared_targets_.find(target);
  if (shared == shared_targets_.end() || shared->second.size() < 2) return Vec2(0.0, 0.0);
  const TargetReport& prev = shared->second.begin()->second;
  const TargetReport& last = shared->second.rbegin()->second;
  return (last.position - prev.position) / static_cast<double>(last.step - prev.step);
}

Vec2 AgentCore::target_velocity(int target) const {
  if (const auto own = own_velocity_.find(target); own != own_velocity_.end()) return own->second;
  const auto now = bodies_now_.find(target);
  const auto before = bodies_before_.find(target);
  if (now != bodies_now_.end() && before != bodies_before_.end()) return now->second - before->second;
  return shared_velocity(target);
}

Vec2 AgentCore::predicted_target(int target, Step step) const {
  const TargetReport& last = shared_targets_.at(target).rbegin()->second;
  if (step <= last.step) return last.position;
  const Vec2 velocity = shared_velocity(target);
  // No further than kMaxPredictionSteps: a target unseen for long has turned or bounced.
  const Step ahead = std::min<Step>(step - last.step, kMaxPredictionSteps);
  Vec2 p = last.position + velocity * static_cast<double>(ahead);
  p.x() = std::clamp(p.x(), 0.0, mission_.field.width);
  p.y() = std::clamp(p.y(), 0.0, mission_.field.height);
  return p;
}

std::vector<TargetReport> AgentCore::take_target_reports() {
  std::vector<TargetReport> out;
  out.swap(pending_reports_);
  return out;
}

PeerState AgentCore::state() const {
  return PeerState{self_, last_ ? last_->step : 0, pose_, mode()};
}

void AgentCore::partition(const std::vector<PeerState>& initial_states) {
  const auto n = static_cast<std::size_t>(mission_.robots.count);
  std::vector<Vec2> sites(n);
  std::vector<bool> seen(n, false);
  for (const auto& s : initial_states) {
    if (s.robot >= n) throw std::invalid_argument("agent: initial state of unknown robot " + std::to_string(s.robot));
    sites[s.robot] = s.pose.position;
    seen[s.robot] = true;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!seen[i]) throw std::invalid_argument("agent: no initial state of robot " + std::to_string(i));
  }
  cell_polygon_ = bounded_voronoi_cells(sites, mission_.field)[self_];
  owner_ = nearest_site_of_cells(grid_, sites);
  sites_ = sites;
  own_cell_.assign(owner_.size(), 0);
  for (std::size_t c = 0; c < owner_.size(); ++c) own_cell_[c] = owner_[c] == self_ ? 1 : 0;
  count_work();
  positions_.assign(n, std::nullopt);
  position_steps_.assign(n, 0);
  for (const auto& st : initial_states) positions_[st.robot] = st.pose.position;
  set_work_area(self_);
}

void AgentCore::count_work() {
  own_uncovered_ = 0;
  cell_work_.assign(static_cast<std::size_t>(mission_.robots.count), CellWork{});
  uncovered_sum_.assign(cell_work_.size(), Vec2(0.0, 0.0));
  for (std::size_t c = 0; c < owner_.size(); ++c) {
    if (done(static_cast<CellIndex>(c))) continue;
    if (own_cell_[c]) ++own_uncovered_;
    ++cell_work_[owner_[c]].remaining;
    uncovered_sum_[owner_[c]] += grid_.centre(static_cast<CellIndex>(c));
  }
}

void AgentCore::set_work_area(int owner) {
  works_in_ = owner;
  if (owner == self_ && (assignment_.works_in.empty() || !mission_.controller.bc.share_work)) {
    work_mask_ = own_cell_;
    work_uncovered_ = own_uncovered_;
    return;
  }
  work_mask_.assign(owner_.size(), 0);
  work_uncovered_ = 0;
  if (owner != cell_mask_owner_) {
    cell_mask_owner_ = owner;
    cell_mask_.assign(owner_.size(), 0);
    for (std::size_t c = 0; c < owner_.size(); ++c) cell_mask_[c] = owner_[c] == owner ? 1 : 0;
  }
  if (owner < 0) return;
  // The robots working this Voronoi cell split its uncovered grid cells by nearness, so
  // an owner and its helpers do not sweep the same part (ties: lowest id).
  std::vector<std::pair<RobotId, Vec2>> workers;
  for (std::size_t i = 0; i < assignment_.works_in.size(); ++i) {
    if (assignment_.works_in[i] == owner && positions_[i]) workers.emplace_back(static_cast<RobotId>(i), *positions_[i]);
  }
  for (std::size_t c = 0; c < owner_.size(); ++c) {
    if (owner_[c] != owner || done(static_cast<CellIndex>(c))) continue;
    const Vec2 centre = grid_.centre(static_cast<CellIndex>(c));
    RobotId nearest = self_;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [id, p] : workers) {
      const double d = (p - centre).squaredNorm();
      if (d < best) {
        best = d;
        nearest = id;
      }
    }
    if (nearest == self_) {
      work_mask_[c] = 1;
      ++work_uncovered_;
    }
  }
}

void AgentCore::rebalance() {
  for (std::size_t j = 0; j < cell_work_.size(); ++j) {
    CellWork& w = cell_work_[j];
    w.centroid = w.remaining > 0 ? Vec2(uncovered_sum_[j] / static_cast<double>(w.remaining)) : Vec2(0.0, 0.0);
  }
  positions_[self_] = pose_.position;
  HelpCosts costs;
  costs.speed = mission_.max_speed();
  costs.min_work_per_travel = mission_.controller.bc.help_min_work_per_travel;
  if (lanes_.enabled()) costs.cells_per_step = lanes_.height() / mission_.grid_length();
  std::vector<bool> busy(cell_work_.size(), false);
  for (std::size_t j = 0; j < busy.size(); ++j) {
    busy[j] = (j < trap_assignment_.target_of.size() && trap_assignment_.target_of[j] >= 0) ||
              (j < dead_.size() && dead_[j]);
  }
  assignment_ = assign_help(cell_work_, positions_, costs, assignment_, busy);
  if (!mission_.controller.bc.share_work) return;
  const int target = assignment_.works_in[self_];
  int workers = 0;
  for (int w : assignment_.works_in) workers += target >= 0 && w == target ? 1 : 0;
  // Re-split whenever the cell is shared (the workers move); keep the mask otherwise.
  if (target != works_in_ || workers > 1 || shared_last_) set_work_area(target);
  shared_last_ = workers > 1;
}

int AgentCore::merge(const CoverageDelta& delta) {
  newly_covered_.clear();
  const int raised = coverage_.merge(delta, &newly_covered_);
  for (const auto& sighting : delta.sightings) merge_sighting(sighting);
  for (CellIndex c : newly_covered_) note_covered(c);
  if (delta.robot < peer_hit_steps_.size() && delta.robot != self_ && delta.step >= peer_hit_steps_[delta.robot]) {
    peer_hit_steps_[delta.robot] = delta.step;
    obstacle_map_.set_peer_hits(static_cast<int>(delta.robot), delta.hits);
  }
  if (delta.robot < positions_.size() && delta.step >= position_steps_[delta.robot]) {
    positions_[delta.robot] = delta.position;
    position_steps_[delta.robot] = delta.step;
  }
  if (delta.disabled && !retired_[delta.robot]) retire(delta.robot);
  return raised;
}

CoverageDelta AgentCore::take_delta(bool full_state) {
  CoverageDelta d = coverage_.take_delta(self_, last_ ? last_->step : 0);
  if (full_state) d.counts = coverage_.snapshot(self_, d.step).counts;
  d.position = pose_.position;
  d.disabled = disabled_;
  // The others learn it from this delta at this exchange step: retire now, as they do.
  if (disabled_ && !retired_[self_]) retire(self_);
  if (own_hits_) d.hits = obstacle_map_.hits();
  for (const auto& [id, first_last] : unsent_sightings_) {
    if (first_last.first.step != first_last.second.step) d.sightings.push_back(first_last.first);
    d.sightings.push_back(first_last.second);
  }
  unsent_sightings_.clear();
  for (const auto& sighting : d.sightings) merge_sighting(sighting);
  return d;
}

AgentMode AgentCore::mode() const {
  if (disabled_) return AgentMode::kFailed;
  if (trap_target() >= 0) return AgentMode::kTrapping;
  if (field_done()) return AgentMode::kFinished;
  return leading_ ? AgentMode::kLeading : AgentMode::kSearching;
}

ControllerOutput AgentCore::decide() {
  if (!last_ || own_cell_.empty()) throw std::logic_error("agent: decide() before observe() and partition()");
  ControllerInput in;
  in.step = last_->step;
  in.pose = pose_;
  in.target_bodies = target_bodies_;
  in.target_speed_limit = target_speed_limit_;
  in.obstacle_speed_limit = obstacle_speed_limit_;
  in.robot_clearance = robot_clearance_;
  in.target_clearance = target_clearance_;
  in.obstacle_offsets = localization_->offsets(last_->obstacles, pose_);
  in.obstacle_clearance = obstacle_clearance_;
  in.coverage = &coverage_;
  const bool exchange_step = exchange_due(last_->step);
  if (exchange_step) check_sensor();
  // After the exchange every agent holds the same hits: the same blocked cells.
  if (exchange_step && obstacle_map_.update()) set_blocked(obstacle_map_.blocked_cells());
  if (exchange_step) rebalance();
  update_trapping(exchange_step);
  in.trap = trap_goal();
  const auto robot_offsets = localization_->offsets(last_->neighbours, pose_);
  const int target = trap_target();
  for (std::size_t i = 0; i < robot_offsets.size(); ++i) {
    const RangeBearing& n = last_->neighbours[i];
    if (n.range <= mission_.sensing_range) in.neighbour_offsets.push_back(robot_offsets[i]);
    const bool mate = target >= 0 && static_cast<std::size_t>(n.id) < trap_assignment_.target_of.size() &&
                      trap_assignment_.target_of[n.id] == target;
    in.robots.push_back(SensedRobot{robot_offsets[i], mate});
  }
  in.area = SearchArea{&work_mask_, work_uncovered_, !mission_.controller.bc.share_work, targets_missing(), &blocked_,
                       blocked_uncovered_};
  if (work_uncovered_ == 0 && works_in_ >= 0 && cell_mask_owner_ == works_in_ && cell_work_[works_in_].remaining > 0) {
    // Its share of a split cell is done before the next exchange: help with the rest.
    in.area = SearchArea{&cell_mask_, cell_work_[works_in_].remaining, false, targets_missing(), &blocked_,
                         blocked_uncovered_};
  }
  in.max_speed = mission_.max_speed();
  // A robot without a target keeps searching (it holds still once the field is covered).
  if (disabled_) {
    last_command_ = Vec2(0.0, 0.0);
    ControllerOutput still;  // its motors failed: it holds still
    still.command.mode = mode();
    return still;
  }
  ControllerOutput out = controller_->step(in, rng_);
  last_command_ = out.command.velocity;
  out.command.mode = mode();
  return out;
}

void AgentCore::set_live(const std::vector<RobotId>& live) {
  const auto n = static_cast<std::size_t>(mission_.robots.count);
  std::size_t listed_dead = 0;
  for (RobotId r : live) listed_dead += r < n && dead_[r] ? 1 : 0;
  if (listed_dead == 0 && live.size() + dead_count_ == n) return;  // nobody new is missing or back
  std::vector<bool> alive(n, false);
  for (RobotId r : live) {
    if (r < n) alive[r] = true;
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (alive[j] && dead_[j]) revive(static_cast<RobotId>(j));
    if (alive[j] || dead_[j]) continue;
    dead_[j] = true;
    if (last_) dead_since_[j] = last_->step;
    ++dead_count_;
    if (!retired_[j]) retire(static_cast<RobotId>(j));
  }
}

void AgentCore::revive(RobotId j) {
  // Every agent reads the same live list at this step: all revive it here.
  dead_[j] = false;
  --dead_count_;
  retired_[j] = false;
  past_deaths_[j].emplace_back(dead_since_[j].value_or(0), last_ ? last_->step : 0);
  dead_since_[j].reset();
  // Its position comes with its first delta; it gets work at the next exchange.
}

std::optional<Step> AgentCore::dead_at(RobotId j, Step step) const {
  if (j >= dead_since_.size()) return std::nullopt;
  if (dead_since_[j] && step >= *dead_since_[j]) return dead_since_[j];
  for (const auto& [from, back] : past_deaths_[j]) {
    if (step >= from && step < back) return from;
  }
  return std::nullopt;
}

ReplicaSnapshot AgentCore::snapshot(RobotId joiner) const {
  if (own_cell_.empty()) throw std::logic_error("agent: snapshot() before partition()");
  const auto n = static_cast<std::size_t>(mission_.robots.count);
  ReplicaSnapshot s;
  s.sender = self_;
  s.joiner = joiner;
  s.step = last_ ? last_->step : restored_step_;
  s.robots.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    RobotReplica& out = s.robots[r];
    out.counts = coverage_.snapshot(static_cast<RobotId>(r), s.step).counts;
    out.position = positions_[r];
    out.position_step = r == self_ ? s.step : position_steps_[r];
    if (r == self_) {
      if (own_hits_) out.hits = obstacle_map_.hits();
      out.hits_step = s.step;
    } else {
      if (const auto it = obstacle_map_.peer_hits().find(static_cast<int>(r)); it != obstacle_map_.peer_hits().end()) {
        out.hits = it->second;
      }
      out.hits_step = peer_hit_steps_[r];
    }
    out.retired = retired_[r];
    out.dead_since = dead_since_[r];
    out.past_deaths = past_deaths_[r];
    out.remaining = cell_work_[r].remaining;
    out.uncovered_sum = uncovered_sum_[r];
    out.works_in = r < assignment_.works_in.size() ? assignment_.works_in[r] : -1;
    out.target_of = r < trap_assignment_.target_of.size() ? trap_assignment_.target_of[r] : -1;
  }
  s.owner = owner_;
  s.sites = sites_;
  s.blocked = blocked_cells_;
  for (const auto& [id, report] : known_targets_) s.known_targets.push_back(report);
  for (const auto& [id, by_step] : shared_targets_) {
    for (const auto& [step, sighting] : by_step) s.sightings.push_back(sighting);
  }
  s.trapping = trapping_;
  return s;
}

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("agent: snapshot rejected: " + what);
}

}  // namespace

void AgentCore::restore(const ReplicaSnapshot& s) {
  if (last_ || !own_cell_.empty()) throw std::logic_error("agent: restore() on an agent that has run");
  const auto n = static_cast<std::size_t>(mission_.robots.count);
  const auto cells = static_cast<std::size_t>(grid_.cell_count());
  require(s.joiner == self_, "it is for robot " + std::to_string(s.joiner) + ", this is robot " + std::to_string(self_));
  require(s.robots.size() == n && s.sites.size() == n, "it holds " + std::to_string(s.robots.size()) + " robots and " +
                                                           std::to_string(s.sites.size()) + " sites, the mission has " +
                                                           std::to_string(n));
  require(s.owner.size() == cells, "it has " + std::to_string(s.owner.size()) + " cell owners, the grid " +
                                       std::to_string(cells) + " cells");
  for (RobotId o : s.owner) require(o < n, "cell owner " + std::to_string(o) + " out of range");
  for (CellIndex c : s.blocked) require(c < cells, "blocked cell " + std::to_string(c) + " out of range");
  require(std::is_sorted(s.blocked.begin(), s.blocked.end()), "blocked cells not increasing");
  for (const auto& site : s.sites) require(site.allFinite(), "a site is not finite");
  require(s.robots[self_].dead_since.has_value(), "robot " + std::to_string(self_) + " is not dead in it");
  restored_step_ = s.step;
  sites_ = s.sites;
  owner_ = s.owner;
  cell_polygon_ = bounded_voronoi_cells(sites_, mission_.field)[self_];
  own_cell_.assign(cells, 0);
  for (std::size_t c = 0; c < cells; ++c) own_cell_[c] = owner_[c] == self_ ? 1 : 0;
  positions_.assign(n, std::nullopt);
  position_steps_.assign(n, 0);
  assignment_.works_in.assign(n, -1);
  trap_assignment_.target_of.clear();
  if (s.trapping) trap_assignment_.target_of.assign(n, -1);
  for (std::size_t r = 0; r < n; ++r) {
    const RobotReplica& in = s.robots[r];
    const std::string who = "robot " + std::to_string(r) + ": ";
    for (const auto& [cell, count] : in.counts) require(cell < cells, who + "cell " + std::to_string(cell) + " out of range");
    coverage_.merge(CoverageDelta{static_cast<RobotId>(r), s.step, Vec2(0.0, 0.0), in.counts, {}, {}, false});
    require(!in.position || in.position->allFinite(), who + "position not finite");
    positions_[r] = in.position;
    position_steps_[r] = in.position_step;
    for (std::int64_t key : in.hits) require(obstacle_map_.valid_key(key), who + "obstacle hit key " + std::to_string(key) + " invalid");
    if (r != self_) obstacle_map_.set_peer_hits(static_cast<int>(r), in.hits);
    peer_hit_steps_[r] = r == self_ ? 0 : in.hits_step;
    retired_[r] = in.retired;
    dead_[r] = in.dead_since.has_value();
    dead_since_[r] = in.dead_since;
    past_deaths_[r] = in.past_deaths;
    dead_count_ += dead_[r] ? 1 : 0;
    require(in.works_in >= -1 && in.works_in < static_cast<int>(n), who + "works in robot " + std::to_string(in.works_in));
    assignment_.works_in[r] = in.works_in;
    if (s.trapping) trap_assignment_.target_of[r] = in.target_of;
  }
  // The obstacle map regroups the hits at the next exchange; until then the sender's
  // blocked cells hold.
  blocked_cells_ = s.blocked;
  for (CellIndex c : blocked_cells_) {
    blocked_[c] = 1;
    if (!coverage_.covered(c)) ++blocked_uncovered_;
  }
  count_work();
  for (std::size_t r = 0; r < n; ++r) {
    require(cell_work_[r].remaining == s.robots[r].remaining,
            "robot " + std::to_string(r) + "'s cell has " + std::to_string(s.robots[r].remaining) +
                " uncovered cells in it, but " + std::to_string(cell_work_[r].remaining) + " by its counters");
    uncovered_sum_[r] = s.robots[r].uncovered_sum;  // the sender's sums, to the last bit
  }
  for (const auto& report : s.known_targets) merge_target(report);
  for (const auto& sighting : s.sightings) merge_sighting(sighting);
  trapping_ = s.trapping;
  // A new incarnation draws new random numbers.
  rng_ = make_stream(mission_.seed, self_ | (static_cast<std::uint64_t>(past_deaths_[self_].size() + 1) << 32U));
  set_work_area(mission_.controller.bc.share_work ? assignment_.works_in[self_] : static_cast<int>(self_));
}

void AgentCore::check_sensor() {
  if (disabled_ || positions_.empty()) return;
  // The peers' positions of this very step (their deltas) against what the ring saw.
  const double reach = 0.8 * mission_.proximity_range();
  for (std::size_t j = 0; j < positions_.size(); ++j) {
    if (j == self_ || retired_[j] || !positions_[j] || position_steps_[j] != last_->step) continue;
    if ((*positions_[j] - pose_.position).norm() > reach) continue;
    const bool seen = std::any_of(last_->neighbours.begin(), last_->neighbours.end(),
                                  [&](const RangeBearing& n) { return n.id == static_cast<int>(j); });
    if (seen) continue;
    if (++unseen_peer_exchanges_ >= kBlindAfterExchanges) disabled_ = true;
    return;
  }
}

void AgentCore::retire(RobotId j) {
  retired_[j] = true;
  if (j < positions_.size()) positions_[j].reset();
  // Reassign now, as every agent does at this same step, so nobody waits for it.
  if (trapping_ && last_) reassign_targets();
  if (mission_.controller.bc.repartition_on_failure && !owner_.empty()) repartition_cells_of(j);
}

void AgentCore::repartition_cells_of(RobotId dead) {
  // Every agent holds the same sites and the same retired robots at this step: the same
  // new owners.
  if (!hand_over_cells(owner_, grid_, sites_, dead, retired_)) return;
  for (std::size_t c = 0; c < owner_.size(); ++c) own_cell_[c] = owner_[c] == self_ ? 1 : 0;
  count_work();
  cell_mask_owner_ = -2;  // rebuild the mask of the cell worked in
  set_work_area(works_in_ == static_cast<int>(dead) ? self_ : works_in_);
}

void AgentCore::reassign_targets() {
  // From what every agent holds alike after the last exchange: robot positions of the
  // deltas and the shared target positions. Robots are kept back for targets still to
  // find (they search, and roam once the field is covered).
  std::vector<KnownTarget> targets;
  for (const auto& [id, sightings] : shared_targets_) targets.push_back(KnownTarget{id, predicted_target(id, last_->step)});
  trap_assignment_ = assign_targets(positions_, targets, mission_.trapping.expected_targets);
}

void AgentCore::update_trapping(bool exchange_step) {
  const auto& spec = mission_.trapping;
  if (!spec.enabled || shared_targets_.empty()) return;
  const bool entering = !trapping_ && (spec.start_when_known || field_done());
  if (!entering && !(trapping_ && exchange_step)) return;
  trapping_ = true;
  reassign_targets();
}

bool AgentCore::targets_missing() const {
  return mission_.trapping.enabled &&
         static_cast<int>(shared_targets_.size()) < mission_.trapping.expected_targets;
}

int AgentCore::trap_target() const {
  if (!trapping_ || trap_assignment_.target_of.size() <= self_) return -1;
  return trap_assignment_.target_of[self_];
}

std::optional<TrapGoal> AgentCore::trap_goal() {
  const int target = trap_target();
  if (target < 0) return std::nullopt;
  TrapGoal goal;
  goal.target_id = target;
  goal.ring_radius = mission_.trapping.ring_radius;
  const auto seen = seen_now_.find(target);
  goal.target = seen != seen_now_.end() ? seen->second : predicted_target(target, last_->step);
  goal.target_velocity = target_velocity(target);
  if (seen == seen_now_.end()) {
    const TargetReport& last_seen = shared_targets_.at(target).rbegin()->second;
    const Step unseen_for = last_->step > last_seen.step ? last_->step - last_seen.step : 0;
    const double arrived = goal.ring_radius + mission_.sensing_range;
    const auto searching = searching_since_.find(target);
    const bool still_lost = searching != searching_since_.end() && searching->second == last_seen.step;
    if (still_lost || (unseen_for > kLostAfterSteps && (pose_.position - goal.target).norm() < arrived)) {
      searching_since_[target] = last_seen.step;
      // Wherever it went since, it is within its speed times those steps of where it was
      // seen (growing for as long as the prediction ran).
      const Step steps = std::min(unseen_for, kMaxPredictionSteps);
      goal.search_centre = last_seen.position;
      goal.search_radius = std::max(kMinSearchRadius, shared_velocity(target).norm() * static_cast<double>(steps));
    }
  }
  std::vector<bool> sensed(trap_assignment_.target_of.size(), false);
  for (const auto& n : last_->neighbours) {  // within R: the repulsion of Eq. 4 spaces them
    if (n.range <= mission_.sensing_range && n.id >= 0 && static_cast<std::size_t>(n.id) < sensed.size()) {
      sensed[n.id] = true;
    }
  }
  for (std::size_t j = 0; j < trap_assignment_.target_of.size(); ++j) {
    if (j == self_ || sensed[j] || trap_assignment_.target_of[j] != target || !positions_[j]) continue;
    // A mate's last exchanged position, moved along with the target since then.
    goal.unseen_mates.push_back(*positions_[j] - predicted_target(target, position_steps_[j]) + goal.target);
  }
  return goal;
}

}  // namespace swarm
