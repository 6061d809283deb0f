#include "idl/proto/scenario_loader.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <vector>

#include "common/controller_names.hpp"
#include "common/obstacle_geometry.hpp"
#include "common/rng.hpp"
#include "idl/proto/text_format_errors.hpp"
#include "scenario.pb.h"

namespace swarm {
namespace {

namespace pb = google::protobuf;

/// Where scenario text came from: the file, or a command-line option merged over it.
struct TextSource {
  /// The file's path, or the option as typed ("--set '...'", "--kill 3@500").
  std::string name;
  bool is_file = false;
  /// This source's text parsed alone, and where its fields are (lines of the file).
  scenario::Scenario msg;
  pb::TextFormat::ParseInfoTree tree;
};

/// Names fields by their path ("robots.position[3].x") and by where their value came
/// from: the file and line, or the command-line option that set it.
class Validator {
 public:
  /// @param sources the file first, then the options in the order they were merged
  /// @param note appended to errors of fields from the file (names the options applied)
  Validator(const std::vector<std::unique_ptr<TextSource>>& sources, std::string note)
      : sources_(sources), note_(std::move(note)) {}

  /// One step of a path: a field name and the index for repeated fields (-1 otherwise).
  struct Step {
    std::string field;
    int index = -1;
  };

  [[noreturn]] void fail(const std::vector<Step>& path, const std::string& what) const {
    std::vector<Step> local = path;
    const TextSource& from = origin(local);
    std::string name;
    for (const auto& s : local) {
      name += (name.empty() ? "" : ".") + s.field + (s.index >= 0 ? "[" + std::to_string(s.index) + "]" : "");
    }
    if (!from.is_file) throw ScenarioError(from.name + ": field '" + name + "': " + what);
    throw ScenarioError(from.name + ":" + line_of(from, local) + ": field '" + name + "': " + what + note_);
  }

  void range(const std::vector<Step>& path, double value, double lo, double hi, bool lo_open = false) const {
    const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
    if (!ok) {
      std::ostringstream o;
      o << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "], got " << value;
      fail(path, o.str());
    }
  }

 private:
  /// The source that set the field at `path` of the merged scenario (the last one that
  /// has it; the file when none does), with `path` made local to it: merging appends
  /// repeated elements, so element i of the merged list is element i - (elements of the
  /// sources before) of one source.
  const TextSource& origin(std::vector<Step>& path) const {
    struct Candidate {
      const TextSource* source;
      const pb::Message* msg;
    };
    std::vector<Candidate> at;
    for (const auto& s : sources_) at.push_back({s.get(), &s->msg});
    for (auto& step : path) {
      const pb::FieldDescriptor* f = at.front().msg->GetDescriptor()->FindFieldByName(step.field);
      if (!f) break;
      const bool message = f->type() == pb::FieldDescriptor::TYPE_MESSAGE;
      std::vector<Candidate> next;
      if (f->is_repeated()) {
        int index = step.index;
        for (const auto& c : at) {
          const int n = c.msg->GetReflection()->FieldSize(*c.msg, f);
          if (index >= 0 && index < n) {
            step.index = index;
            next.push_back({c.source, message ? &c.msg->GetReflection()->GetRepeatedMessage(*c.msg, f, index) : c.msg});
            break;
          }
          index -= n;
        }
      } else {
        for (const auto& c : at) {
          if (!c.msg->GetReflection()->HasField(*c.msg, f)) continue;
          next.push_back({c.source, message ? &c.msg->GetReflection()->GetMessage(*c.msg, f) : c.msg});
        }
      }
      if (next.empty()) break;  // a default value: the nearest source that has its parent
      at = std::move(next);
      if (!message) break;
    }
    return *at.back().source;
  }

  /// The line of the field at `path` (local to the file) in the file, or its nearest
  /// parent's; "?" when the file has neither.
  static std::string line_of(const TextSource& file, const std::vector<Step>& path) {
    const pb::Message* msg = &file.msg;
    const pb::TextFormat::ParseInfoTree* tree = &file.tree;
    int line = -1;
    for (std::size_t i = 0; i < path.size() && msg && tree; ++i) {
      const pb::FieldDescriptor* f = msg->GetDescriptor()->FindFieldByName(path[i].field);
      if (!f) break;
      const auto loc = tree->GetLocation(f, path[i].index);
      if (loc.line >= 0) line = loc.line;
      if (f->type() != pb::FieldDescriptor::TYPE_MESSAGE) break;
      const pb::Reflection* r = msg->GetReflection();
      if (f->is_repeated()) {
        if (path[i].index < 0 || path[i].index >= r->FieldSize(*msg, f)) break;
        msg = &r->GetRepeatedMessage(*msg, f, path[i].index);
      } else {
        msg = &r->GetMessage(*msg, f);
      }
      tree = tree->GetTreeForNested(f, path[i].index);
    }
    return line >= 0 ? std::to_string(line + 1) : "?";
  }

  const std::vector<std::unique_ptr<TextSource>>& sources_;
  std::string note_;
};

/// The motion of a target or an obstacle (`item`: its path, e.g. {"target", 2}); both
/// messages carry velocity, waypoint and speed. Moving things must be slower than the
/// robots, and their waypoints inside the field.
template <typename Message>
MotionSpec motion_of(const Message& t, const Validator::Step& item, const MissionConfig& m, const Validator& v) {
  MotionSpec motion;
  if (t.has_velocity() && t.waypoint_size() > 0) v.fail({item, {"velocity"}}, "give a velocity or waypoints, not both");
  const double vmax = m.max_speed();
  if (t.has_velocity()) {
    motion.velocity = Vec2(t.velocity().x(), t.velocity().y());
    v.range({item, {"velocity"}, {"x"}}, t.velocity().x(), -vmax, vmax);
    v.range({item, {"velocity"}, {"y"}}, t.velocity().y(), -vmax, vmax);
    if (motion.velocity.norm() >= vmax) v.fail({item, {"velocity"}}, "must be slower than the robots");
  }
  for (int k = 0; k < t.waypoint_size(); ++k) {
    v.range({item, {"waypoint", k}, {"x"}}, t.waypoint(k).x(), 0.0, m.field.width);
    v.range({item, {"waypoint", k}, {"y"}}, t.waypoint(k).y(), 0.0, m.field.height);
    motion.waypoints.emplace_back(t.waypoint(k).x(), t.waypoint(k).y());
  }
  motion.speed = t.speed();
  v.range({item, {"speed"}}, t.speed(), 0.0, vmax);
  if (t.speed() >= vmax && t.speed() > 0.0) v.fail({item, {"speed"}}, "must be slower than the robots");
  return motion;
}

/// An obstacle of the scenario: exactly one shape, inside the field, valid geometry.
ObstacleSpec obstacle_of(const scenario::Obstacle& o, int i, const MissionConfig& m, const Validator& v) {
  const Validator::Step item{"obstacle", i};
  ObstacleSpec spec;
  spec.id = o.id();
  v.range({item, {"id"}}, o.id(), 0, 65535);
  if (o.has_circle() == o.has_polygon()) v.fail({item}, "give exactly one of circle or polygon");
  auto inside = [&](std::vector<Validator::Step> path, const scenario::Point& p) {
    path.push_back({"x"});
    v.range(path, p.x(), 0.0, m.field.width);
    path.back() = {"y"};
    v.range(path, p.y(), 0.0, m.field.height);
  };
  if (o.has_circle()) {
    inside({item, {"circle"}, {"centre"}}, o.circle().centre());
    v.range({item, {"circle"}, {"radius"}}, o.circle().radius(), 0.0, 0.5 * std::min(m.field.width, m.field.height),
            true);
    spec.centre = Vec2(o.circle().centre().x(), o.circle().centre().y());
    spec.radius = o.circle().radius();
  } else {
    for (int k = 0; k < o.polygon().vertex_size(); ++k) {
      inside({item, {"polygon"}, {"vertex", k}}, o.polygon().vertex(k));
      spec.vertices.emplace_back(o.polygon().vertex(k).x(), o.polygon().vertex(k).y());
    }
    try {
      spec.centre = Shape::polygon(spec.vertices).centre;
    } catch (const std::invalid_argument& e) {
      v.fail({item, {"polygon"}}, e.what());
    }
  }
  spec.motion = motion_of(o, item, m, v);
  return spec;
}

/// robots { }: count, start positions, body, speed and proximity range.
void read_robots(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  const auto& r = s.robots();
  m.robots.count = r.count();
  if (!r.has_count() && r.position_size() > 0) m.robots.count = r.position_size();
  v.range({{"robots"}, {"count"}}, m.robots.count, 1, 1000);
  if (r.position_size() > 0 && r.position_size() != m.robots.count) {
    v.fail({{"robots"}, {"count"}}, "is " + std::to_string(m.robots.count) + " but " +
                                        std::to_string(r.position_size()) + " positions are listed");
  }
  for (int i = 0; i < r.position_size(); ++i) {
    v.range({{"robots"}, {"position", i}, {"x"}}, r.position(i).x(), 0.0, m.field.width);
    v.range({{"robots"}, {"position", i}, {"y"}}, r.position(i).y(), 0.0, m.field.height);
    m.robots.positions.emplace_back(r.position(i).x(), r.position(i).y());
  }
  m.robots.placement_margin = r.placement_margin();
  v.range({{"robots"}, {"placement_margin"}}, m.robots.placement_margin, 0.0,
          0.5 * std::min(m.field.width, m.field.height) * 0.999);
  m.robots.body_radius = r.body_radius();
  v.range({{"robots"}, {"body_radius"}}, m.robots.body_radius, 0.0, 0.5 * m.sensing_range);
  m.robots.max_speed = r.max_speed();
  v.range({{"robots"}, {"max_speed"}}, m.robots.max_speed, 0.0, 100.0 * m.grid_length());
  m.robots.proximity_range = r.proximity_range();
  v.range({{"robots"}, {"proximity_range"}}, m.robots.proximity_range, 0.0, std::min(m.field.width, m.field.height));
  if (m.robots.proximity_range > 0.0 && m.robots.proximity_range < m.sensing_range) {
    v.fail({{"robots"}, {"proximity_range"}},
           "is below sensing_range (" + std::to_string(m.sensing_range) + "); use 0 for auto");
  }
}

/// controller { bc { } }: Algorithm 1's parameters and BC's extras.
void read_bc(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  using P = std::vector<Validator::Step>;
  const auto& c = s.controller();
  const auto& bc = c.bc();
  const P bcp{{"controller"}, {"bc"}};
  auto at = [&bcp](const char* f) {
    P p = bcp;
    p.push_back({f});
    return p;
  };
  m.controller.bc.a = bc.a();
  v.range(at("a"), bc.a(), 0.0, 10.0);
  m.controller.bc.b = bc.b();
  v.range(at("b"), bc.b(), 0.0, 100.0 * m.grid_length());
  m.controller.bc.turn_sigma_rad = bc.turn_sigma_rad();
  v.range(at("turn_sigma_rad"), bc.turn_sigma_rad(), 0.0, M_PI, true);
  m.controller.bc.straight_tolerance_rad = bc.straight_tolerance_rad();
  v.range(at("straight_tolerance_rad"), bc.straight_tolerance_rad(), 0.0, M_PI / 2);
  m.controller.bc.stuck_fraction = bc.stuck_fraction();
  v.range(at("stuck_fraction"), bc.stuck_fraction(), 0.0, 1.0);
  m.controller.bc.frontier_bias = bc.frontier_bias();
  m.controller.bc.share_work = bc.share_work();
  m.controller.bc.help_min_work_per_travel = bc.help_min_work_per_travel();
  v.range(at("help_min_work_per_travel"), bc.help_min_work_per_travel(), 1.0, 1000.0);
  m.controller.bc.sweep_lanes = bc.sweep_lanes();
  m.controller.bc.repartition_on_failure = bc.repartition_on_failure();
}

/// controller { grn apf sacodm msac rdpso }: each baseline's own parameters.
void read_baselines(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  const auto& c = s.controller();
  const auto& grn = c.grn();
  auto at_grn = [](const char* field) { return std::vector<Validator::Step>{{"controller"}, {"grn"}, {field}}; };
  m.controller.grn.theta = grn.theta();
  v.range(at_grn("theta"), grn.theta(), 0.0, 1.0, true);
  if (grn.theta() >= 1.0) v.fail(at_grn("theta"), "must be below 1");
  m.controller.grn.c = grn.c();
  v.range(at_grn("c"), grn.c(), 0.0, 1.0);
  m.controller.grn.b = grn.b();
  v.range(at_grn("b"), grn.b(), 0.0, 100.0);
  m.controller.grn.r = grn.r();
  v.range(at_grn("r"), grn.r(), 0.0, 100.0);
  m.controller.grn.neighbour_range = grn.neighbour_range();
  v.range(at_grn("neighbour_range"), grn.neighbour_range(), 0.0, 100.0);
  const auto& apf = c.apf();
  auto at_apf = [](const char* field) { return std::vector<Validator::Step>{{"controller"}, {"apf"}, {field}}; };
  m.controller.apf = ApfParams{apf.obstacle_gain(), apf.obstacle_range(), apf.robot_gain(),  apf.robot_range(),
                               apf.stuck_steps(),   apf.stuck_progress(), apf.escape_steps()};
  v.range(at_apf("obstacle_gain"), apf.obstacle_gain(), 0.0, 100.0);
  v.range(at_apf("obstacle_range"), apf.obstacle_range(), 0.0, 100.0);
  v.range(at_apf("robot_gain"), apf.robot_gain(), 0.0, 100.0);
  v.range(at_apf("robot_range"), apf.robot_range(), 0.0, 100.0);
  v.range(at_apf("stuck_steps"), apf.stuck_steps(), 1, 1000000);
  v.range(at_apf("stuck_progress"), apf.stuck_progress(), 0.0, 1.0);
  v.range(at_apf("escape_steps"), apf.escape_steps(), 0, 1000000);
  const auto& aco = c.sacodm();
  auto at_aco = [](const char* field) { return std::vector<Validator::Step>{{"controller"}, {"sacodm"}, {field}}; };
  m.controller.sacodm =
      AcoParams{aco.ants(), aco.iterations(), aco.alpha(), aco.beta(), aco.evaporation(), aco.deposit()};
  v.range(at_aco("ants"), aco.ants(), 1, 10000);
  v.range(at_aco("iterations"), aco.iterations(), 1, 10000);
  v.range(at_aco("alpha"), aco.alpha(), 0.0, 100.0);
  v.range(at_aco("beta"), aco.beta(), 0.0, 100.0);
  v.range(at_aco("evaporation"), aco.evaporation(), 0.0, 1.0);
  v.range(at_aco("deposit"), aco.deposit(), 0.0, 1e6, true);
  const auto& scout = c.msac();
  auto at_scout = [](const char* field) { return std::vector<Validator::Step>{{"controller"}, {"msac"}, {field}}; };
  m.controller.msac = ScoutParams{scout.ants(), scout.window(), scout.max_rounds()};
  v.range(at_scout("ants"), scout.ants(), 1, 10000);
  v.range(at_scout("window"), scout.window(), 1, 1000);
  v.range(at_scout("max_rounds"), scout.max_rounds(), 1, 1000000);
  const auto& pso = c.rdpso();
  auto at_pso = [](const char* field) { return std::vector<Validator::Step>{{"controller"}, {"rdpso"}, {field}}; };
  m.controller.rdpso = RdpsoParams{pso.alpha(),
                                   pso.cognitive(),
                                   pso.social(),
                                   pso.obstacle(),
                                   pso.swarms(),
                                   pso.initial_per_swarm(),
                                   pso.min_per_swarm(),
                                   pso.max_per_swarm(),
                                   pso.stagnancy_max(),
                                   pso.fitness_window(),
                                   pso.tumble_probability()};
  v.range(at_pso("alpha"), pso.alpha(), 0.0, 1.0, true);
  if (pso.alpha() >= 1.0) v.fail(at_pso("alpha"), "must be below 1");
  v.range(at_pso("cognitive"), pso.cognitive(), 0.0, 100.0);
  v.range(at_pso("social"), pso.social(), 0.0, 100.0);
  v.range(at_pso("obstacle"), pso.obstacle(), 0.0, 100.0);
  v.range(at_pso("swarms"), pso.swarms(), 1, 10000);
  v.range(at_pso("initial_per_swarm"), pso.initial_per_swarm(), 1, 10000);
  v.range(at_pso("min_per_swarm"), pso.min_per_swarm(), 1, pso.initial_per_swarm());
  v.range(at_pso("max_per_swarm"), pso.max_per_swarm(), pso.initial_per_swarm(), 10000);
  v.range(at_pso("stagnancy_max"), pso.stagnancy_max(), 1, 1000000);
  v.range(at_pso("fitness_window"), pso.fitness_window(), 0, 1000);
  v.range(at_pso("tumble_probability"), pso.tumble_probability(), 0.0, 1.0);
}

/// controller { }: the name (a registered one), partition, assignment, parameters.
void read_controller(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  const auto& c = s.controller();
  m.controller.name = c.name();
  m.controller.partition = c.partition() == scenario::Controller::NONE       ? SearchPartition::kNone
                           : c.partition() == scenario::Controller::BALANCED ? SearchPartition::kBalanced
                                                                             : SearchPartition::kVoronoi;
  m.controller.assignment =
      c.assignment() == scenario::Controller::NEAREST ? TargetAssignment::kNearest : TargetAssignment::kShares;
  const auto names = known_controller_names();
  if (std::find(names.begin(), names.end(), m.controller.name) == names.end()) {
    v.fail({{"controller"}, {"name"}},
           "unknown controller '" + m.controller.name + "' (known: " + known_controller_list() + ")");
  }
  read_bc(s, v, m);
  read_baselines(s, v, m);
}

/// target { }, obstacle { } and obstacle_sensing { }.
void read_targets_and_obstacles(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  std::set<int> ids;
  for (int i = 0; i < s.target_size(); ++i) {
    const auto& t = s.target(i);
    if (!ids.insert(t.id()).second) v.fail({{"target", i}, {"id"}}, "duplicate target id " + std::to_string(t.id()));
    v.range({{"target", i}, {"id"}}, t.id(), 0, 65535);
    v.range({{"target", i}, {"position"}, {"x"}}, t.position().x(), 0.0, m.field.width);
    v.range({{"target", i}, {"position"}, {"y"}}, t.position().y(), 0.0, m.field.height);
    v.range({{"target", i}, {"body_radius"}}, t.body_radius(), 0.0, 0.25 * std::min(m.field.width, m.field.height));
    m.targets.push_back(TargetSpec{t.id(), Vec2(t.position().x(), t.position().y()), t.body_radius(),
                                   motion_of(t, Validator::Step{"target", i}, m, v)});
  }

  std::set<int> obstacle_ids;
  for (int i = 0; i < s.obstacle_size(); ++i) {
    m.obstacles.push_back(obstacle_of(s.obstacle(i), i, m, v));
    if (!obstacle_ids.insert(s.obstacle(i).id()).second) {
      v.fail({{"obstacle", i}, {"id"}}, "duplicate obstacle id " + std::to_string(s.obstacle(i).id()));
    }
  }
  m.obstacle_sensing.rays = s.obstacle_sensing().rays();
  v.range({{"obstacle_sensing"}, {"rays"}}, s.obstacle_sensing().rays(), 1, 3600);
  m.obstacle_sensing.range_noise = s.obstacle_sensing().range_noise();
  v.range({{"obstacle_sensing"}, {"range_noise"}}, s.obstacle_sensing().range_noise(), 0.0, m.sensing_range);
  m.obstacle_sensing.range = s.obstacle_sensing().range();
  v.range({{"obstacle_sensing"}, {"range"}}, s.obstacle_sensing().range(), 0.0, 100.0 * m.sensing_range);
}

/// failure { }, restart { } and random_failures { }.
void read_failures(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  std::set<int> failing;
  for (int i = 0; i < s.failure_size(); ++i) {
    const auto& f = s.failure(i);
    v.range({{"failure", i}, {"robot"}}, f.robot(), 0, m.robots.count - 1);
    v.range({{"failure", i}, {"step"}}, f.step(), 1, 1e7);
    if (!failing.insert(f.robot()).second) v.fail({{"failure", i}, {"robot"}}, "robot fails twice");
    if (f.kind() == scenario::Failure::STOP) v.range({{"failure", i}, {"stop_steps"}}, f.stop_steps(), 1, 1e7);
    const auto kind = f.kind() == scenario::Failure::STOP     ? FailureSpec::Kind::kStop
                      : f.kind() == scenario::Failure::MOTORS ? FailureSpec::Kind::kMotors
                      : f.kind() == scenario::Failure::BLIND  ? FailureSpec::Kind::kBlind
                                                              : FailureSpec::Kind::kKill;
    m.failures.push_back(FailureSpec{f.robot(), f.step(), kind, f.stop_steps()});
  }
  std::set<int> restarting;
  for (int i = 0; i < s.restart_size(); ++i) {
    const auto& restart = s.restart(i);
    v.range({{"restart", i}, {"robot"}}, restart.robot(), 0, m.robots.count - 1);
    v.range({{"restart", i}, {"step"}}, restart.step(), 1, 1e7);
    if (!restarting.insert(restart.robot()).second) v.fail({{"restart", i}, {"robot"}}, "robot restarts twice");
    const auto kill = std::find_if(m.failures.begin(), m.failures.end(), [&](const FailureSpec& f) {
      return f.robot == restart.robot() && f.kind == FailureSpec::Kind::kKill;
    });
    if (kill == m.failures.end()) {
      v.fail({{"restart", i}, {"robot"}},
             "robot " + std::to_string(restart.robot()) + " has no KILL failure to come back from");
    } else if (restart.step() <= kill->step) {
      v.fail({{"restart", i}, {"step"}}, "step " + std::to_string(restart.step()) + " is not after robot " +
                                             std::to_string(restart.robot()) + "'s kill at step " +
                                             std::to_string(kill->step));
    }
    m.restarts.push_back(RestartSpec{restart.robot(), restart.step()});
  }
  const auto& rf = s.random_failures();
  v.range({{"random_failures"}, {"count"}}, rf.count(), 0, 100000);
  v.range({{"random_failures"}, {"first_step"}}, rf.first_step(), 1, 1e7);
  v.range({{"random_failures"}, {"last_step"}}, rf.last_step(), rf.first_step(), 1e7);
  m.random_failures = RandomFailuresSpec{rf.count(), rf.first_step(), rf.last_step()};
}

/// trapping { } (after the controller: NEAREST is checked against it), termination { } and lockstep { }.
void read_trapping_termination_lockstep(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  const auto& tr = s.trapping();
  m.trapping.enabled = tr.enabled();
  m.trapping.ring_radius = tr.ring_radius();
  v.range({{"trapping"}, {"ring_radius"}}, tr.ring_radius(), 0.0, m.sensing_range, true);
  m.trapping.start_when_known = tr.start_when_known();
  m.trapping.ring_tolerance = tr.ring_tolerance();
  v.range({{"trapping"}, {"ring_tolerance"}}, tr.ring_tolerance(), 0.0, 1.0, true);
  m.trapping.hold_steps = tr.hold_steps();
  m.trapping.expected_targets = tr.expected_targets();
  v.range({{"trapping"}, {"expected_targets"}}, tr.expected_targets(), 0, 65535);
  if (m.trapping.expected_targets > 0 && m.controller.assignment == TargetAssignment::kNearest) {
    v.fail({{"controller"}, {"assignment"}},
           "NEAREST keeps no robot back to search for the targets trapping.expected_targets still expects; use "
           "SHARES");
  }
  v.range({{"trapping"}, {"hold_steps"}}, tr.hold_steps(), 0, 1e7);

  const auto& term = s.termination();
  m.termination.stop_on_full_coverage = term.stop_on_full_coverage();
  m.termination.stop_when_all_detected = term.stop_when_all_detected();
  if (term.stop_when_all_detected() && s.target_size() == 0) {
    v.fail({{"termination"}, {"stop_when_all_detected"}}, "needs at least one target");
  }
  m.termination.require_full_coverage = term.require_full_coverage();
  m.termination.max_steps = term.max_steps();
  v.range({{"termination"}, {"max_steps"}}, term.max_steps(), 1, 1e7);

  const auto& ls = s.lockstep();
  m.lockstep.domain_id = ls.domain_id();
  v.range({{"lockstep"}, {"domain_id"}}, ls.domain_id(), 0, 232);
  m.lockstep.exchange_period = ls.exchange_period();
  v.range({{"lockstep"}, {"exchange_period"}}, ls.exchange_period(), 0, 1000);
  m.lockstep.command_timeout_ms = ls.command_timeout_ms();
  v.range({{"lockstep"}, {"command_timeout_ms"}}, ls.command_timeout_ms(), 10, 600000);
  m.lockstep.peer_timeout_ms = ls.peer_timeout_ms();
  v.range({{"lockstep"}, {"peer_timeout_ms"}}, ls.peer_timeout_ms(), 0, 600000);
}

/// clock { }, noise { } and link { }.
void read_clock_noise_link(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  const auto& clock = s.clock();
  m.clock.mode = clock.mode() == scenario::Clock::WALL ? ClockSpec::Mode::kWall : ClockSpec::Mode::kLockstep;
  m.clock.rate_hz = clock.rate_hz();
  v.range({{"clock"}, {"rate_hz"}}, clock.rate_hz(), 0.5, 1000.0);
  m.clock.stale_after_s = clock.stale_after_s();
  v.range({{"clock"}, {"stale_after_s"}}, clock.stale_after_s(), 0.0, 60.0, true);
  m.clock.startup_s = clock.startup_s();
  v.range({{"clock"}, {"startup_s"}}, clock.startup_s(), 0.0, 600.0);
  m.clock.robot_lost_after_s = clock.robot_lost_after_s();
  v.range({{"clock"}, {"robot_lost_after_s"}}, clock.robot_lost_after_s(), 0.0, 3600.0, true);
  const auto& noise = s.noise();
  m.noise = NoiseSpec{noise.odometry_sigma(), noise.heading_sigma(), noise.range_sigma(), noise.bearing_sigma()};
  v.range({{"noise"}, {"odometry_sigma"}}, noise.odometry_sigma(), 0.0, 10.0);
  v.range({{"noise"}, {"heading_sigma"}}, noise.heading_sigma(), 0.0, 3.2);
  v.range({{"noise"}, {"range_sigma"}}, noise.range_sigma(), 0.0, 10.0);
  v.range({{"noise"}, {"bearing_sigma"}}, noise.bearing_sigma(), 0.0, 3.2);
  m.link = LinkSpec{s.link().latency_ms(), s.link().loss_pct()};
  v.range({{"link"}, {"latency_ms"}}, s.link().latency_ms(), 0.0, 10000.0);
  v.range({{"link"}, {"loss_pct"}}, s.link().loss_pct(), 0.0, 100.0);
}

/// localization { }, and what goes with the clock and localization modes.
void read_localization_and_modes(const scenario::Scenario& s, const Validator& v, MissionConfig& m) {
  const auto& loc = s.localization();
  m.localization.mode = loc.mode() == scenario::Localization::RELATIVE ? LocalizationSpec::Mode::kRelative
                                                                       : LocalizationSpec::Mode::kMission;
  m.localization.range = loc.range();
  v.range({{"localization"}, {"range"}}, loc.range(), 0.0, 1e6);
  m.localization.coverage_sigmas = loc.coverage_sigmas();
  v.range({{"localization"}, {"coverage_sigmas"}}, loc.coverage_sigmas(), 0.0, 10.0);
  m.localization.coverage_margin = loc.coverage_margin();
  v.range({{"localization"}, {"coverage_margin"}}, loc.coverage_margin(), 0.0,
          (1.0 - kMinOwnVisitShare) * m.sensing_range);
  for (int k = 0; k < loc.marker_size(); ++k) {
    v.range({{"localization"}, {"marker", k}, {"x"}}, loc.marker(k).x(), 0.0, m.field.width);
    v.range({{"localization"}, {"marker", k}, {"y"}}, loc.marker(k).y(), 0.0, m.field.height);
    m.localization.markers.emplace_back(loc.marker(k).x(), loc.marker(k).y());
  }
  if (loc.marker_size() == 1)
    v.fail({{"localization"}, {"marker", 0}}, "one marker fixes no heading: give two or more");
  if (m.localization.relative()) {
    // A robot back from a restart or a stop takes a peer's snapshot, which holds no place
    // in the swarm's frame for it yet; a blind robot is found out by its peers' positions,
    // whose errors the check would take for blindness.
    for (int i = 0; i < s.failure_size(); ++i) {
      if (s.failure(i).kind() == scenario::Failure::STOP || s.failure(i).kind() == scenario::Failure::BLIND) {
        v.fail({{"failure", i}, {"kind"}}, "STOP and BLIND do not go with localization { mode: RELATIVE } yet");
      }
    }
    if (s.restart_size() > 0) v.fail({{"restart", 0}}, "restarts do not go with localization { mode: RELATIVE } yet");
  }
  if (m.localization.relative() && m.clock.wall()) {
    v.fail({{"localization"}, {"mode"}}, "RELATIVE runs in lockstep only for now (the start survey needs every robot)");
  }
  // Unset, the world relays the deltas in lockstep; on the wall clock there is no world.
  m.lockstep.coverage_relay = !m.clock.wall() && s.lockstep().coverage_relay();
  if (!m.clock.wall()) {
    // Lockstep runs are a pure function of scenario and seed: no simulated radio there,
    // and sensing noise (seeded) only where the agents must live with it.
    if (s.has_noise() && !m.localization.relative()) {
      v.fail({{"noise"}}, "applies to clock { mode: WALL } or localization { mode: RELATIVE } only");
    }
    if (s.has_link()) v.fail({{"link"}}, "applies to clock { mode: WALL } only");
  } else {
    if (s.lockstep().has_coverage_relay() && s.lockstep().coverage_relay()) {
      v.fail({{"lockstep"}, {"coverage_relay"}}, "is for lockstep runs: on the wall clock no world relays the deltas");
    }
    // In wall-clock mode a robot is taken over when its lease expires and rejoins when
    // it comes back, with no world to declare it dead or to admit it.
    for (int i = 0; i < s.failure_size(); ++i) {
      if (s.failure(i).kind() == scenario::Failure::STOP) {
        v.fail({{"failure", i}, {"kind"}},
               "STOP is a lockstep failure; in wall-clock mode stop the process (SIGSTOP) "
               "and it rejoins when its lease runs again");
      }
    }
    if (s.restart_size() > 0) {
      v.fail({{"restart", 0}},
             "restarts are scheduled in lockstep only; in wall-clock mode a new process of the robot "
             "rejoins by itself");
    }
  }
}

MissionConfig convert(const scenario::Scenario& s, const Validator& v) {
  MissionConfig m;
  m.name = s.has_name() ? s.name() : "unnamed";
  m.seed = s.seed();
  m.field.width = s.field().width();
  m.field.height = s.field().height();
  v.range({{"field"}, {"width"}}, m.field.width, 0.0, 1e5, true);
  v.range({{"field"}, {"height"}}, m.field.height, 0.0, 1e5, true);
  m.sensing_range = s.sensing_range();
  v.range({{"sensing_range"}}, m.sensing_range, 0.0, std::min(m.field.width, m.field.height), true);

  read_robots(s, v, m);
  read_controller(s, v, m);
  read_targets_and_obstacles(s, v, m);
  read_failures(s, v, m);
  read_trapping_termination_lockstep(s, v, m);
  read_clock_noise_link(s, v, m);
  read_localization_and_modes(s, v, m);
  return m;
}

}  // namespace

MissionConfig parse_scenario_with(const std::string& text, const std::string& source,
                                  const std::vector<ScenarioOverride>& overrides) {
  std::vector<std::unique_ptr<TextSource>> sources;
  auto parse_into = [&sources](const std::string& what, const std::string& name, bool is_file) {
    auto src = std::make_unique<TextSource>();
    src->name = name;
    src->is_file = is_file;
    pb::TextFormat::Parser parser;
    FirstParseError errors(name);
    parser.RecordErrorsTo(&errors);
    parser.WriteLocationsTo(&src->tree);
    if (!parser.ParseFromString(what, &src->msg)) {
      throw ScenarioError(errors.first().empty() ? name + ": cannot parse" + (is_file ? " scenario" : "")
                                                 : errors.first());
    }
    sources.push_back(std::move(src));
  };
  parse_into(text, source, true);
  scenario::Scenario msg = sources.front()->msg;
  std::string note;
  for (const ScenarioOverride& o : overrides) {
    parse_into(o.text, o.option, false);
    msg.MergeFrom(sources.back()->msg);
    note += (note.empty() ? " (after " : ", ") + o.option;
  }
  if (!note.empty()) note += ")";
  // Every check runs once all options are merged: a field is named by the option that set
  // it, or by its line in the file (the note then lists the options applied).
  Validator validator(sources, note);
  return convert(msg, validator);
}

MissionConfig parse_scenario(const std::string& text, const std::string& source,
                             const std::vector<std::string>& overrides) {
  return parse_scenario_with(text, source, set_overrides(overrides));
}

std::vector<ScenarioOverride> set_overrides(const std::vector<std::string>& snippets) {
  std::vector<ScenarioOverride> out;
  for (const auto& s : snippets) out.push_back(ScenarioOverride{s, "--set '" + s + "'"});
  return out;
}

MissionConfig load_scenario_file(const std::string& path, const std::vector<ScenarioOverride>& overrides) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": read error");
  return parse_scenario_with(text.str(), path, overrides);
}

namespace {
const char* const kDefaultScenario = R"pb(
  name: "default"
  seed: 1
  field { width: 40 height: 40 }
  sensing_range: 0.8
  robots { count: 8 }
  controller { name: "bc" }
  termination { max_steps: 20000 }
  lockstep { domain_id: 0 exchange_period: 10 }
)pb";
}  // namespace

std::string merged_scenario_bytes(const std::string& path, const std::vector<ScenarioOverride>& overrides) {
  std::string text = kDefaultScenario;
  std::string source = "<built-in default scenario>";
  if (!path.empty()) {
    std::ifstream in(path);
    if (!in) throw ScenarioError(path + ": cannot open scenario file");
    std::ostringstream file;
    file << in.rdbuf();
    text = file.str();
    source = path;
  }
  parse_scenario_with(text, source, overrides);  // every check, with its file and line
  scenario::Scenario merged;
  pb::TextFormat::ParseFromString(text, &merged);
  for (const ScenarioOverride& o : overrides) {
    scenario::Scenario part;
    pb::TextFormat::ParseFromString(o.text, &part);
    merged.MergeFrom(part);
  }
  std::string bytes;
  if (!merged.SerializeToString(&bytes)) throw ScenarioError(source + ": cannot serialize the scenario");
  return bytes;
}

MissionConfig parse_scenario_bytes(const std::string& bytes, const std::string& source) {
  scenario::Scenario msg;
  if (!msg.ParseFromString(bytes)) throw ScenarioError(source + ": not the bytes of a swarm.scenario.Scenario");
  // As text, so that every check names the field and its line in what is printed here.
  std::string text;
  pb::TextFormat::PrintToString(msg, &text);
  return parse_scenario_with(text, source, {});
}

MissionConfig default_scenario(const std::vector<std::string>& overrides) {
  return default_scenario_with(set_overrides(overrides));
}

MissionConfig default_scenario_with(const std::vector<ScenarioOverride>& overrides) {
  return parse_scenario_with(kDefaultScenario, "<built-in default scenario>", overrides);
}

void expand_random_failures(MissionConfig& mission) {
  auto& spec = mission.random_failures;
  if (spec.count == 0) return;
  std::vector<int> candidates;
  for (int r = 0; r < mission.robots.count; ++r) {
    const bool listed = std::any_of(mission.failures.begin(), mission.failures.end(),
                                    [r](const FailureSpec& f) { return f.robot == r; });
    if (!listed) candidates.push_back(r);
  }
  if (spec.count > static_cast<int>(candidates.size())) {
    throw ScenarioError("random_failures.count (--random-kills) " + std::to_string(spec.count) + ": only " +
                        std::to_string(candidates.size()) + " of the " + std::to_string(mission.robots.count) +
                        " robots have no failure scheduled");
  }
  RandomStream rng = make_stream(mission.seed, kFailureStream);
  std::shuffle(candidates.begin(), candidates.end(), rng);
  std::uniform_int_distribution<int> step(spec.first_step, spec.last_step);
  for (int k = 0; k < spec.count; ++k)
    mission.failures.push_back(
        FailureSpec{candidates[static_cast<std::size_t>(k)], step(rng), FailureSpec::Kind::kKill, 0});
  spec.count = 0;
}

void validate_mission(const MissionConfig& mission) {
  const auto names = known_controller_names();
  if (std::find(names.begin(), names.end(), mission.controller.name) == names.end()) {
    throw ScenarioError("--controller: unknown controller '" + mission.controller.name +
                        "' (known: " + known_controller_list() + ")");
  }
}

}  // namespace swarm
