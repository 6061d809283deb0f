#include "agent/core/agent_core.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include "agent/core/controller_kit.hpp"

namespace swarm {
namespace {

/// In missions with moving obstacles, own obstacle hits not seen again for this many
/// steps are dropped (ObstacleMap::set_hit_lifetime): long enough that a robot going
/// round a static obstacle keeps the hits of its far side.
constexpr Step kMovingObstacleHitLifetime = 150;
/// RELATIVE: range sigmas added to the clearances kept from robots and targets.
constexpr double kClearanceNoiseSigmas = 3.0;
/// Noisy readings: the gains of the alpha-beta filter over the targets a robot senses
/// (chosen on E5's seeds 1-12 in RELATIVE mode, low noise: lower gains lag the slow
/// target's turns and leave its ring robots off the ring).
constexpr double kTargetSmoothingAlpha = 0.5;
constexpr double kTargetSmoothingBeta = 0.2;
/// Wall clock: commands counted on their way at most (the latency of a few periods).
constexpr std::size_t kMaxInFlight = 8;
/// Balanced partition on lanes: the weight of the squared y distance in the power of a
/// cell (BalanceCosts::y_distance_weight), below 1 for regions a little taller than
/// wide. 0.8 re-covered 0.1 % of the field less than 1 at 20 and 30 robots on E1's
/// tuning seeds 1-30, with as many steps within noise (0.6: fewer still, more steps).
constexpr double kBalancedYDistanceWeight = 0.8;

}  // namespace

AgentCore::AgentCore(const MissionConfig& mission, RobotId self)
    : mission_(mission),
      self_(self),
      grid_(mission.field, mission.grid_length()),
      exchange_period_(std::max(1, mission.exchange_period())),
      controller_(make_controller(mission.controller, grid_)),
      localization_(std::make_unique<MissionFrameLocalization>()),
      rng_(make_stream(mission.seed, self)),
      targets_(self, mission.field),
      members_(static_cast<std::size_t>(mission.robots.count)),
      work_(grid_, self, static_cast<std::size_t>(mission.robots.count)),
      lanes_(grid_, mission.controller.bc.sweep_lanes, mission.sensing_range),
      sweep_(grid_, lanes_, mission.own_visit_range(0.0), mission.sensing_range),
      coverage_(mission.robots.count, grid_.cell_count()),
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
  target_clearance_ = 2.0 * body + target_body;
  obstacle_clearance_ = 2.0 * body;  // a body and a body's margin
  if (self >= mission.robots.count) {
    throw std::invalid_argument("agent: robot id " + std::to_string(self) +
                                " out of range (robots: " + std::to_string(mission.robots.count) + ")");
  }
  peer_hit_steps_.assign(static_cast<std::size_t>(mission.robots.count), 0);
  wall_ = mission.clock.wall();
  if (mission.localization.relative()) {
    // Noisy ranges: the gap read may be 3 sigma longer than it is.
    const double margin = kClearanceNoiseSigmas * mission.noise.range_sigma;
    robot_clearance_ += margin;
    target_clearance_ += margin;
    auto relative = std::make_unique<RelativeLocalization>(mission.markers(), mission.noise);
    relative_ = relative.get();
    localization_ = std::move(relative);
  }
  if (mission.noise.range_sigma > 0.0 || mission.noise.bearing_sigma > 0.0) {
    targets_.smooth(kTargetSmoothingAlpha, kTargetSmoothingBeta);
  }
  sites_.assign(static_cast<std::size_t>(mission.robots.count), Vec2(0.0, 0.0));
  site_known_.assign(static_cast<std::size_t>(mission.robots.count), false);
}

bool AgentCore::exchange_now() const {
  if (!last_) return false;
  if (wall_) return (frames_ - 1) % exchange_period_ == 0;
  return exchange_due(last_->step);
}

void AgentCore::record_visits(const std::vector<CellIndex>& cells) {
  for (CellIndex c : cells) {
    const bool was_uncovered = !coverage_.covered(c);
    coverage_.add_visit(self_, c);
    if (was_uncovered) work_.note_covered(c);
  }
}

void AgentCore::observe(const SensingFrame& sensing) {
  if (sensing.robot != self_) throw std::invalid_argument("agent: sensing for another robot");
  if (last_ && (wall_ ? sensing.step <= last_->step : sensing.step != last_->step + 1)) {
    throw std::invalid_argument("agent: sensing step " + std::to_string(sensing.step) + " after " +
                                std::to_string(last_->step));
  }
  if (relative_ && !relative_->placed()) {
    // The first frame: where it lies waits for the swarm's frame (partition()).
    last_ = sensing;
    ++frames_;
    return;
  }
  const double sigma_before = relative_ ? relative_->position_sigma() : 0.0;
  const Pose2 pose = localization_->own_pose(sensing);
  // The path between the two estimates is as unsure as the less sure of them.
  if (relative_) sweep_.set_radius(mission_.own_visit_range(std::max(sigma_before, relative_->position_sigma())));
  if (last_) {
    health_.observe_motion(last_command_, pose_.position, pose.position);
  }
  // On the wall clock a frame may be lost: across the gap the robot's path is unknown, and
  // a straight line could pass cells it never sensed, so only its new place counts.
  if (!last_) {
    record_visits(sweep_.place(pose.position));
  } else if (sensing.step != last_->step + 1) {
    record_visits(sweep_.jump(pose.position));
  } else {
    record_visits(sweep_.move(pose_.position, pose.position));
  }
  pose_ = pose;
  last_ = sensing;
  ++frames_;
  sense_surroundings(sensing);
}

void AgentCore::sense_surroundings(const SensingFrame& sensing) {
  // Free rays only matter while the robot holds hits (they drop those of obstacles that
  // moved away); an open field costs nothing.
  if (!sensing.obstacles.empty() || own_hits_) {
    obstacle_map_.observe(pose_, sensing.obstacles, sensing.step);
    own_hits_ = true;
  }
  auto in_mission_axes = [this](const std::vector<RangeBearing>& readings) {
    const auto offsets = localization_->offsets(readings, pose_);
    std::vector<TargetOffset> out;
    out.reserve(offsets.size());
    for (std::size_t i = 0; i < offsets.size(); ++i) out.push_back(TargetOffset{readings[i].id, offsets[i]});
    return out;
  };
  const auto bodies = in_mission_axes(sensing.target_bodies);
  targets_.observe(sensing.step, pose_.position, in_mission_axes(sensing.targets), bodies);
}

PeerState AgentCore::state() const {
  PeerState s{self_, last_ ? last_->step : 0, pose_, mode()};
  if (relative_ && !relative_->placed() && last_) {
    s.survey_robots = last_->ranged_robots;
    s.survey_markers = last_->markers;
  }
  return s;
}

std::vector<PeerState> AgentCore::place_in_agreed_frame(const std::vector<PeerState>& initial_states) {
  std::vector<FrameSurvey> surveys;
  for (const auto& st : initial_states) surveys.push_back(FrameSurvey{st.robot, st.survey_robots, st.survey_markers});
  const AgreedFrame frame =
      agree_frame(surveys, mission_.markers(), FrameNoise{mission_.noise.range_sigma, mission_.noise.bearing_sigma});
  std::vector<PeerState> placed = initial_states;
  for (auto& st : placed) st.pose = frame.field_poses.at(st.robot);
  relative_->set_start(frame.field_poses.at(self_), last_->odometry);
  sweep_.set_radius(mission_.own_visit_range(relative_->position_sigma()));
  pose_ = frame.field_poses.at(self_);
  record_visits(sweep_.place(pose_.position));
  sense_surroundings(*last_);
  return placed;
}

void AgentCore::partition(const std::vector<PeerState>& given_states) {
  const auto n = static_cast<std::size_t>(mission_.robots.count);
  if (relative_ && !last_) throw std::logic_error("agent: partition() before the first observe()");
  // RELATIVE: the starts are where the swarm's frame puts them, not what the robots read.
  const std::vector<PeerState> initial_states =
      relative_ && !relative_->placed() ? place_in_agreed_frame(given_states) : given_states;
  std::vector<Vec2> sites(n);
  std::vector<bool> seen(n, false);
  for (const auto& s : initial_states) {
    if (s.robot >= n) throw std::invalid_argument("agent: initial state of unknown robot " + std::to_string(s.robot));
    sites[s.robot] = s.pose.position;
    seen[s.robot] = true;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!seen[i] && (!wall_ || i == self_)) {
      throw std::invalid_argument("agent: no initial state of robot " + std::to_string(i));
    }
  }
  positions_.assign(n, std::nullopt);
  position_steps_.assign(n, 0);
  for (const auto& st : initial_states) positions_[st.robot] = st.pose.position;
  const bool balanced = mission_.controller.partition == SearchPartition::kBalanced;
  BalanceCosts costs;
  if (balanced) {
    costs.speed = mission_.max_speed();
    costs.cells_per_step = sweep_cells_per_step();
    if (lanes_.enabled()) {
      costs.sweep_time = SweepTime::kLanes;
      costs.y_distance_weight = kBalancedYDistanceWeight;
    }
    work_.sweep_by_lanes(lanes_);
  }
  if (!wall_) {
    cell_polygon_ = bounded_voronoi_cells(sites, mission_.field)[self_];
    work_.partition(sites, coverage_, balanced ? &costs : nullptr);
    return;
  }
  if (balanced) work_.balance_by(costs);
  for (std::size_t i = 0; i < n; ++i) {
    if (!seen[i]) continue;
    if (!mission_.field.contains(sites[i])) {
      throw std::invalid_argument("agent: robot " + std::to_string(i) + "'s start lies outside the field");
    }
    sites_[i] = sites[i];
    site_known_[i] = true;
  }
  work_.partition(sites, coverage_);  // every cell owned, then reassigned among the known
  assign_owners();
}

void AgentCore::take_in(const PeerState& state) {
  if (!wall_) throw std::logic_error("agent: take_in() is for the wall-clock mode");
  const auto n = static_cast<std::size_t>(mission_.robots.count);
  if (state.robot >= n) throw std::invalid_argument("agent: start of unknown robot " + std::to_string(state.robot));
  if (!state.pose.position.allFinite() || !mission_.field.contains(state.pose.position)) {
    throw std::invalid_argument("agent: robot " + std::to_string(state.robot) + "'s start lies outside the field");
  }
  if (site_known_[state.robot] && sites_[state.robot] == state.pose.position) return;
  sites_[state.robot] = state.pose.position;
  site_known_[state.robot] = true;
  if (!positions_[state.robot]) positions_[state.robot] = state.pose.position;
  if (work_.partitioned()) assign_owners();
}

void AgentCore::assign_owners() {
  const auto n = static_cast<std::size_t>(mission_.robots.count);
  std::vector<bool> excluded(n, false);
  const bool repartition = mission_.controller.bc.repartition_on_failure;
  for (std::size_t i = 0; i < n; ++i) {
    excluded[i] = !site_known_[i] || (repartition && members_.retired(static_cast<RobotId>(i)));
  }
  work_.assign_owners(sites_, excluded, positions_, coverage_, mission_.controller.bc.share_work);
  std::vector<Vec2> known;
  std::size_t own_index = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!site_known_[i]) continue;
    if (i == self_) own_index = known.size();
    known.push_back(sites_[i]);
  }
  if (site_known_[self_]) cell_polygon_ = bounded_voronoi_cells(known, mission_.field)[own_index];
}

double AgentCore::sweep_cells_per_step() const {
  // Along a lane of height h a step of L sweeps h / L cells' worth; cell to cell, one.
  return lanes_.enabled() ? lanes_.height() / mission_.grid_length() : 1.0;
}

void AgentCore::rebalance() {
  positions_[self_] = pose_.position;
  HelpCosts costs;
  costs.speed = mission_.max_speed();
  costs.min_work_per_travel = mission_.controller.bc.help_min_work_per_travel;
  costs.cells_per_step = sweep_cells_per_step();
  std::vector<bool> busy(static_cast<std::size_t>(mission_.robots.count), false);
  for (std::size_t j = 0; j < busy.size(); ++j) {
    busy[j] = (j < trap_assignment_.target_of.size() && trap_assignment_.target_of[j] >= 0) ||
              (j < members_.size() && members_.dead(static_cast<RobotId>(j)));
  }
  work_.rebalance(positions_, costs, busy, coverage_, mission_.controller.bc.share_work);
}

int AgentCore::merge(const CoverageDelta& delta) {
  newly_covered_.clear();
  const int raised = coverage_.merge(delta, &newly_covered_);
  for (const auto& sighting : delta.sightings) targets_.merge_sighting(sighting);
  for (CellIndex c : newly_covered_) work_.note_covered(c);
  if (delta.robot < peer_hit_steps_.size() && delta.robot != self_ && delta.step >= peer_hit_steps_[delta.robot]) {
    peer_hit_steps_[delta.robot] = delta.step;
    obstacle_map_.set_peer_hits(static_cast<int>(delta.robot), delta.hits);
  }
  if (relative_ && delta.robot != self_) {
    auto& e = peer_estimates_[delta.robot];
    if (delta.step >= e.step) e = PeerEstimate{delta.step, delta.position, delta.position_sigma};
  }
  if (delta.robot < positions_.size() && delta.step >= position_steps_[delta.robot]) {
    positions_[delta.robot] = delta.position;
    position_steps_[delta.robot] = delta.step;
  }
  if (delta.disabled && !members_.retired(delta.robot)) retire(delta.robot);
  return raised;
}

CoverageDelta AgentCore::take_delta(bool full_state) {
  CoverageDelta d = coverage_.take_delta(self_, last_ ? last_->step : 0);
  if (full_state) d.counts = coverage_.snapshot(self_, d.step).counts;
  d.position = pose_.position;
  if (relative_) d.position_sigma = relative_->position_sigma();
  d.disabled = health_.disabled();
  // The others learn it from this delta at this exchange step: retire now, as they do.
  if (health_.disabled() && !members_.retired(self_)) retire(self_);
  if (own_hits_) d.hits = obstacle_map_.hits();
  targets_.add_own_sightings(d);
  return d;
}

AgentMode AgentCore::mode() const {
  if (health_.disabled()) return AgentMode::kFailed;
  if (trap_target() >= 0) return AgentMode::kTrapping;
  if (field_done()) return AgentMode::kFinished;
  return targets_.leading() ? AgentMode::kLeading : AgentMode::kSearching;
}

ControllerOutput AgentCore::decide() {
  if (!last_ || !work_.partitioned()) throw std::logic_error("agent: decide() before observe() and partition()");
  ControllerInput in;
  in.step = last_->step;
  in.pose = pose_;
  if (wall_) {
    // Plan from where the commands still on their way will have taken the robot when this
    // one applies (a Smith predictor): without it a late command overshoots, and robots
    // circle the cells they aim for.
    // A robot that held still (0) took none of them: they were stale, or it was stopped.
    std::erase_if(in_flight_, [&](const auto& c) {
      return last_->applied_command_step == 0 || c.first <= last_->applied_command_step;
    });
    for (const auto& [step, velocity] : in_flight_) in.pose.position += velocity;
    in.pose.position =
        in.pose.position.cwiseMax(Vec2(0.0, 0.0)).cwiseMin(Vec2(mission_.field.width, mission_.field.height));
  }
  in.target_bodies = targets_.bodies();
  in.target_speed_limit = target_speed_limit_;
  in.obstacle_speed_limit = obstacle_speed_limit_;
  in.robot_clearance = robot_clearance_;
  in.target_clearance = target_clearance_;
  in.obstacle_offsets = localization_->offsets(last_->obstacles, pose_);
  in.obstacle_clearance = obstacle_clearance_;
  in.coverage = &coverage_;
  const bool exchange_step = exchange_now();
  // A blind sensor shows against a peer's position of this very step; on the wall clock
  // the robots' steps are their own counts, so no peer's is this one's.
  // RELATIVE: peers' positions carry their pose errors, which the check would take for blindness.
  if (exchange_step && !wall_ && !relative_) check_sensor();
  // After the exchange every agent holds the same hits: the same blocked cells.
  if (exchange_step && obstacle_map_.update()) work_.set_blocked(obstacle_map_.blocked_cells(), coverage_);
  if (exchange_step) rebalance();
  update_trapping(exchange_step);
  if (relative_ && exchange_step) {
    // After the shared state took this robot's position from its delta, as its peers did.
    correct_by_peers();
    in.pose = pose_;
  }
  in.trap = trap_goal();
  auto robot_offsets = localization_->offsets(last_->neighbours, pose_);
  // Wall clock: the others as seen from where this robot will be (its commands on the way).
  const Vec2 ahead = in.pose.position - pose_.position;
  const std::vector<Vec2> offsets_now = robot_offsets;
  for (auto& offset : robot_offsets) offset -= ahead;
  const int target = trap_target();
  for (std::size_t i = 0; i < robot_offsets.size(); ++i) {
    const RangeBearing& n = last_->neighbours[i];
    if (n.range <= mission_.sensing_range) in.neighbour_offsets.push_back(robot_offsets[i]);
    const bool mate = target >= 0 && static_cast<std::size_t>(n.id) < trap_assignment_.target_of.size() &&
                      trap_assignment_.target_of[n.id] == target;
    in.robots.push_back(SensedRobot{robot_offsets[i], mate});
  }
  in.area = work_.search_area(mission_.controller.bc.share_work, targets_missing());
  if (mission_.controller.partition == SearchPartition::kNone) {
    // Every uncovered cell, as once the own cell is done (cell_wanted).
    in.area.own_uncovered = 0;
    in.area.elsewhere_when_done = true;
  }
  in.max_speed = mission_.max_speed();
  in.self = self_;
  in.positions = &positions_;
  in.exchange = exchange_step;
  // A robot without a target keeps searching (it holds still once the field is covered).
  if (health_.disabled()) {
    last_command_ = Vec2(0.0, 0.0);
    ControllerOutput still;  // its motors failed: it holds still
    still.command.mode = mode();
    to_robot(still.command);
    return still;
  }
  ControllerOutput out = controller_->step(in, rng_);
  if (wall_) {
    // On the wall clock a command may be applied for several periods (a lost or late
    // sensing frame or command: the robot keeps its last one until its watchdog): keep
    // the half-gap to every neighbour over that many periods.
    const double periods = static_cast<double>(mission_.clock.hold_periods(mission_.link));
    std::vector<ClearancePlane> planes;
    add_half_gap_planes(planes, offsets_now, robot_clearance_);
    for (auto& plane : planes) plane.allowed -= ahead.dot(plane.toward);
    // Held H periods, a command would run into the field's edge and slide along it,
    // toward a neighbour maybe (two robots touched at a top corner in CI so).
    add_field_edge_planes(planes, in.pose.position, mission_.field);
    out.command.velocity = keep_clearance(Vec2(periods * out.command.velocity), planes) / periods;
  }
  last_command_ = out.command.velocity;
  if (wall_) {
    in_flight_.emplace_back(last_->step, out.command.velocity);
    // A robot that never reports what it applied must not grow this without bound.
    if (in_flight_.size() > kMaxInFlight) in_flight_.erase(in_flight_.begin());
  }
  out.command.mode = mode();
  to_robot(out.command);
  return out;
}

void AgentCore::correct_by_peers() {
  // In robot id order (the map's), whatever order the deltas came in, and only from the
  // deltas of this very step: the same pose on every driver.
  std::vector<PeerSighting> sightings;
  for (const auto& [robot, e] : peer_estimates_) {
    if (e.step != last_->step) continue;
    for (const auto& r : last_->ranged_robots) {
      if (r.id == robot) sightings.push_back(PeerSighting{e.position, e.sigma, r});
    }
  }
  if (!sightings.empty()) pose_ = relative_->correct(sightings);
  sweep_.set_radius(mission_.own_visit_range(relative_->position_sigma()));
}

void AgentCore::to_robot(VelocityCommand& command) const {
  command.velocity = localization_->to_robot_axes(command.velocity);
  if (relative_) {
    command.has_estimate = true;
    command.estimate = pose_;
  }
}

void AgentCore::hold() {
  last_command_ = Vec2(0.0, 0.0);
  in_flight_.clear();
}

void AgentCore::set_live(const std::vector<RobotId>& live) {
  // A robot back has its position with its first delta, and work at the next exchange.
  const std::vector<bool> retired_before = members_.retired();
  members_.set_live(live, last_ ? std::optional<Step>(last_->step) : std::nullopt, [this](RobotId j) { retire(j); });
  // Wall-clock mode: a robot back (its lease runs again) gets its cells back.
  if (wall_ && work_.partitioned() && members_.retired() != retired_before) assign_owners();
}

ReplicaSnapshot AgentCore::snapshot(RobotId joiner) const {
  if (!work_.partitioned()) throw std::logic_error("agent: snapshot() before partition()");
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
    out.retired = members_.retired(static_cast<RobotId>(r));
    out.dead_since = members_.dead_since(static_cast<RobotId>(r));
    out.past_deaths = members_.past_deaths(static_cast<RobotId>(r));
    out.remaining = work_.remaining(static_cast<RobotId>(r));
    out.uncovered_sum = work_.uncovered_sum(static_cast<RobotId>(r));
    out.works_in = r < work_.assignment().works_in.size() ? work_.assignment().works_in[r] : -1;
    out.target_of = r < trap_assignment_.target_of.size() ? trap_assignment_.target_of[r] : -1;
  }
  s.owner = work_.owner();
  s.sites = work_.sites();
  s.blocked = work_.blocked_cells();
  for (const auto& [id, report] : targets_.known()) s.known_targets.push_back(report);
  for (const auto& [id, by_step] : targets_.shared()) {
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
  if (last_ || work_.partitioned()) throw std::logic_error("agent: restore() on an agent that has run");
  const auto n = static_cast<std::size_t>(mission_.robots.count);
  const auto cells = static_cast<std::size_t>(grid_.cell_count());
  require(s.joiner == self_,
          "it is for robot " + std::to_string(s.joiner) + ", this is robot " + std::to_string(self_));
  require(s.robots.size() == n && s.sites.size() == n, "it holds " + std::to_string(s.robots.size()) + " robots and " +
                                                           std::to_string(s.sites.size()) + " sites, the mission has " +
                                                           std::to_string(n));
  require(s.owner.size() == cells,
          "it has " + std::to_string(s.owner.size()) + " cell owners, the grid " + std::to_string(cells) + " cells");
  for (RobotId o : s.owner) require(o < n, "cell owner " + std::to_string(o) + " out of range");
  for (CellIndex c : s.blocked) require(c < cells, "blocked cell " + std::to_string(c) + " out of range");
  require(std::is_sorted(s.blocked.begin(), s.blocked.end()), "blocked cells not increasing");
  for (const auto& site : s.sites) require(site.allFinite(), "a site is not finite");
  require(s.robots[self_].dead_since.has_value(), "robot " + std::to_string(self_) + " is not dead in it");
  restored_step_ = s.step;
  cell_polygon_ = bounded_voronoi_cells(s.sites, mission_.field)[self_];
  positions_.assign(n, std::nullopt);
  position_steps_.assign(n, 0);
  std::vector<int> works_in(n, -1);
  trap_assignment_.target_of.clear();
  if (s.trapping) trap_assignment_.target_of.assign(n, -1);
  for (std::size_t r = 0; r < n; ++r) {
    const RobotReplica& in = s.robots[r];
    const std::string who = "robot " + std::to_string(r) + ": ";
    for (const auto& [cell, count] : in.counts)
      require(cell < cells, who + "cell " + std::to_string(cell) + " out of range");
    coverage_.merge(CoverageDelta{static_cast<RobotId>(r), s.step, Vec2(0.0, 0.0), in.counts, {}, {}, false});
    require(!in.position || in.position->allFinite(), who + "position not finite");
    positions_[r] = in.position;
    position_steps_[r] = in.position_step;
    for (std::int64_t key : in.hits)
      require(obstacle_map_.valid_key(key), who + "obstacle hit key " + std::to_string(key) + " invalid");
    if (r != self_) obstacle_map_.set_peer_hits(static_cast<int>(r), in.hits);
    peer_hit_steps_[r] = r == self_ ? 0 : in.hits_step;
    members_.restore(static_cast<RobotId>(r), in.retired, in.dead_since, in.past_deaths);
    require(in.works_in >= -1 && in.works_in < static_cast<int>(n),
            who + "works in robot " + std::to_string(in.works_in));
    works_in[r] = in.works_in;
    if (s.trapping) trap_assignment_.target_of[r] = in.target_of;
  }
  work_.restore(s.owner, s.sites, s.blocked, works_in, coverage_);
  for (std::size_t r = 0; r < n; ++r) {
    const auto id = static_cast<RobotId>(r);
    require(work_.remaining(id) == s.robots[r].remaining,
            "robot " + std::to_string(r) + "'s cell has " + std::to_string(s.robots[r].remaining) +
                " uncovered cells in it, but " + std::to_string(work_.remaining(id)) + " by its counters");
    work_.set_uncovered_sum(id, s.robots[r].uncovered_sum);  // the sender's sums, to the last bit
  }
  for (const auto& report : s.known_targets) targets_.merge_report(report);
  for (const auto& sighting : s.sightings) targets_.merge_sighting(sighting);
  trapping_ = s.trapping;
  // A new incarnation draws new random numbers.
  rng_ =
      make_stream(mission_.seed, self_ | (static_cast<std::uint64_t>(members_.past_deaths(self_).size() + 1) << 32U));
  const bool share = mission_.controller.bc.share_work;
  work_.work_in(share ? works_in[self_] : static_cast<int>(self_), positions_, coverage_, share);
}

void AgentCore::check_sensor() {
  health_.check_sensor(self_, last_->step, pose_.position, positions_, position_steps_, members_.retired(),
                       last_->neighbours, 0.8 * mission_.proximity_range());
}

void AgentCore::retire(RobotId j) {
  members_.retire(j);
  if (j < positions_.size()) positions_[j].reset();
  // Reassign now, as every agent does at this same step, so nobody waits for it.
  if (trapping_ && last_) reassign_targets();
  if (wall_) {
    if (work_.partitioned()) assign_owners();
  } else if (mission_.controller.bc.repartition_on_failure) {
    work_.hand_over(j, members_.retired(), positions_, coverage_, mission_.controller.bc.share_work);
  }
}

void AgentCore::reassign_targets() {
  // From what every agent holds alike after the last exchange: robot positions of the
  // deltas and the shared target positions. Robots are kept back for targets still to
  // find (they search, and roam once the field is covered).
  std::vector<KnownTarget> targets;
  for (const auto& [id, sightings] : targets_.shared())
    targets.push_back(KnownTarget{id, targets_.predicted(id, last_->step)});
  trap_assignment_ = mission_.controller.assignment == TargetAssignment::kNearest
                         ? assign_nearest(positions_, targets)
                         : assign_targets(positions_, targets, mission_.trapping.expected_targets);
}

void AgentCore::update_trapping(bool exchange_step) {
  const auto& spec = mission_.trapping;
  if (!spec.enabled || targets_.shared().empty()) return;
  const bool entering = !trapping_ && (spec.start_when_known || field_done());
  if (!entering && !(trapping_ && exchange_step)) return;
  trapping_ = true;
  reassign_targets();
}

bool AgentCore::targets_missing() const {
  return static_cast<int>(targets_.shared().size()) < mission_.trapping.expected_targets;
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
  const auto seen = targets_.seen_now(target);
  goal.target = seen ? *seen : targets_.predicted(target, last_->step);
  goal.target_velocity = targets_.velocity(target);
  goal.frame_velocity = targets_.smoothed() ? targets_.shared_velocity(target) : goal.target_velocity;
  if (!seen) {
    const double arrived = goal.ring_radius + mission_.sensing_range;
    if (const auto search = targets_.search_if_lost(target, last_->step, pose_.position, goal.target, arrived)) {
      goal.search_centre = search->centre;
      goal.search_radius = search->radius;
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
    goal.unseen_mates.push_back(*positions_[j] - targets_.predicted(target, position_steps_[j]) + goal.target);
  }
  return goal;
}

}  // namespace swarm
