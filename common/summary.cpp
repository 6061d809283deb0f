#include "common/summary.hpp"

#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace swarm {

std::string to_json(const RunSummary& s, int indent) {
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["controller"] = s.controller;
  j["robots"] = s.robots;
  j["seed"] = s.seed;
  j["free_cells"] = s.free_cells;
  j["covered_cells"] = s.covered_cells;
  j["coverage_pct"] = s.coverage_pct;
  j["steps_to_full_coverage"] = s.steps_to_full_coverage ? nlohmann::ordered_json(*s.steps_to_full_coverage) : nullptr;
  j["recovered_rate_pct"] = s.recovered_rate_pct;
  j["redundancy"] = s.redundancy;
  j["area_sensed_pct"] = s.area_sensed_pct;
  j["one_cell_per_step_ref"] = s.one_cell_per_step_ref;
  j["efficiency"] = s.efficiency ? nlohmann::ordered_json(*s.efficiency) : nullptr;
  nlohmann::ordered_json targets = nlohmann::ordered_json::object();
  for (const auto& t : s.targets_detected) {
    targets[std::to_string(t.target_id)] = {{"step", t.step}, {"robot", t.robot_id}};
  }
  j["targets_detected"] = targets;
  j["collisions"] = s.collisions;
  j["collisions_by_kind"] = {
      {"robot_robot", s.robot_collisions}, {"robot_target", s.target_collisions}, {"robot_obstacle", s.obstacle_collisions}};
  j["min_obstacle_clearance_m"] =
      s.min_obstacle_clearance ? nlohmann::ordered_json(*s.min_obstacle_clearance) : nullptr;
  j["time_to_trap"] = s.time_to_trap ? nlohmann::ordered_json(*s.time_to_trap) : nullptr;
  if (s.traps.empty()) {
    j["ring_radius_ratio"] = nullptr;
    j["angular_uniformity"] = nullptr;
    j["robots_per_target"] = nullptr;
  } else {
    nlohmann::ordered_json ratio, uniformity, robots;
    for (const auto& t : s.traps) {
      const std::string id = std::to_string(t.target_id);
      ratio[id] = t.ring_radius_ratio;
      uniformity[id] = t.angular_uniformity;
      robots[id] = {{"robots", t.robots}, {"on_ring", t.on_ring}};
    }
    j["ring_radius_ratio"] = ratio;
    j["angular_uniformity"] = uniformity;
    j["robots_per_target"] = robots;
  }
  // The run's takeover: the longest of its failures, once every one is taken over.
  std::optional<std::int64_t> takeover;
  bool all_taken_over = !s.failures.empty();
  nlohmann::ordered_json failures = nlohmann::ordered_json::array();
  for (const auto& f : s.failures) {
    failures.push_back({{"robot", f.robot},
                        {"step", f.step},
                        {"kind", f.kind},
                        {"uniformity_before", f.uniformity_before ? nlohmann::ordered_json(*f.uniformity_before) : nullptr},
                        {"respace_steps", f.respace_steps ? nlohmann::ordered_json(*f.respace_steps) : nullptr},
                        {"cells_left", f.cells_left},
                        {"takeover_steps", f.takeover_steps ? nlohmann::ordered_json(*f.takeover_steps) : nullptr}});
    all_taken_over = all_taken_over && f.takeover_steps.has_value();
    if (f.takeover_steps) takeover = std::max(takeover.value_or(0), *f.takeover_steps);
  }
  j["takeover_steps"] = all_taken_over ? nlohmann::ordered_json(*takeover) : nullptr;
  j["failures"] = failures;
  nlohmann::ordered_json rejoins = nlohmann::ordered_json::object();
  for (const auto& [robot, step] : s.rejoins) rejoins[std::to_string(robot)] = step;
  j["rejoins"] = rejoins;
  j["replica_checks"] = s.replica_checks;
  j["replica_splits"] = s.replica_splits;
  if (s.pose_error) {
    const PoseErrorSummary& e = *s.pose_error;
    j["pose_error"] = {{"start_p50_m", e.start_p50_m},       {"start_max_m", e.start_max_m},
                       {"start_heading_max_deg", e.start_heading_max_deg},
                       {"start_ranged_mean", e.start_ranged_mean},           {"run_p50_m", e.run_p50_m},
                       {"run_p95_m", e.run_p95_m},           {"run_max_m", e.run_max_m},
                       {"run_heading_p95_deg", e.run_heading_p95_deg},     {"samples", e.samples}};
  }
  j["steps"] = s.steps;
  j["silent_robot_steps"] = s.silent_robot_steps;
  j["live_robots"] = s.live_robots;
  j["full_coverage"] = s.full_coverage;
  j["rejected_samples"] = s.rejected_samples;
  j["driver"] = s.driver;
  if (!s.discovery.empty()) j["discovery"] = s.discovery;
  j["wall_s"] = s.wall_s;
  j["steps_per_s"] = s.steps_per_s;
  nlohmann::ordered_json lost = nlohmann::ordered_json::object(), latency = nlohmann::ordered_json::object();
  for (const auto& [robot, t] : s.liveliness_lost_at_s) lost[std::to_string(robot)] = t;
  for (const auto& [robot, t] : s.detection_latency_s) latency[std::to_string(robot)] = t;
  j["liveliness_lost_at_s"] = lost;
  j["detection_latency_s"] = latency;
  return j.dump(indent);
}

RunSummary summary_from_json(const std::string& text) {
  RunSummary s;
  try {
    const auto j = nlohmann::json::parse(text);
    j.at("scenario").get_to(s.scenario);
    j.at("controller").get_to(s.controller);
    j.at("robots").get_to(s.robots);
    j.at("seed").get_to(s.seed);
    j.at("free_cells").get_to(s.free_cells);
    j.at("covered_cells").get_to(s.covered_cells);
    j.at("coverage_pct").get_to(s.coverage_pct);
    if (!j.at("steps_to_full_coverage").is_null()) s.steps_to_full_coverage = j.at("steps_to_full_coverage").get<std::int64_t>();
    j.at("recovered_rate_pct").get_to(s.recovered_rate_pct);
    j.at("redundancy").get_to(s.redundancy);
    j.at("area_sensed_pct").get_to(s.area_sensed_pct);
    j.at("one_cell_per_step_ref").get_to(s.one_cell_per_step_ref);
    if (!j.at("efficiency").is_null()) s.efficiency = j.at("efficiency").get<double>();
    for (const auto& [id, t] : j.at("targets_detected").items()) {
      s.targets_detected.push_back(TargetDetection{std::stoi(id), t.at("step").get<std::int64_t>(), t.at("robot").get<int>()});
    }
    j.at("collisions").get_to(s.collisions);
    const auto& kinds = j.at("collisions_by_kind");
    kinds.at("robot_robot").get_to(s.robot_collisions);
    kinds.at("robot_target").get_to(s.target_collisions);
    kinds.at("robot_obstacle").get_to(s.obstacle_collisions);
    if (!j.at("min_obstacle_clearance_m").is_null()) s.min_obstacle_clearance = j.at("min_obstacle_clearance_m").get<double>();
    if (!j.at("time_to_trap").is_null()) s.time_to_trap = j.at("time_to_trap").get<std::int64_t>();
    if (!j.at("robots_per_target").is_null()) {
      for (const auto& [id, r] : j.at("robots_per_target").items()) {
        s.traps.push_back(TargetTrap{std::stoi(id), r.at("robots").get<int>(), r.at("on_ring").get<int>(),
                                     j.at("ring_radius_ratio").at(id).get<double>(),
                                     j.at("angular_uniformity").at(id).get<double>()});
      }
    }
    for (const auto& f : j.at("failures")) {
      RobotFailure rf;
      rf.robot = f.at("robot").get<int>();
      rf.step = f.at("step").get<std::int64_t>();
      rf.kind = f.at("kind").get<std::string>();
      if (!f.at("uniformity_before").is_null()) rf.uniformity_before = f.at("uniformity_before").get<double>();
      if (!f.at("respace_steps").is_null()) rf.respace_steps = f.at("respace_steps").get<std::int64_t>();
      rf.cells_left = f.at("cells_left").get<int>();
      if (!f.at("takeover_steps").is_null()) rf.takeover_steps = f.at("takeover_steps").get<std::int64_t>();
      s.failures.push_back(rf);
    }
    if (j.contains("replica_checks")) j.at("replica_checks").get_to(s.replica_checks);
    if (j.contains("replica_splits")) j.at("replica_splits").get_to(s.replica_splits);
    if (j.contains("pose_error")) {
      const auto& e = j.at("pose_error");
      PoseErrorSummary p;
      e.at("start_p50_m").get_to(p.start_p50_m);
      e.at("start_max_m").get_to(p.start_max_m);
      e.at("start_heading_max_deg").get_to(p.start_heading_max_deg);
      e.at("start_ranged_mean").get_to(p.start_ranged_mean);
      e.at("run_p50_m").get_to(p.run_p50_m);
      e.at("run_p95_m").get_to(p.run_p95_m);
      e.at("run_max_m").get_to(p.run_max_m);
      e.at("run_heading_p95_deg").get_to(p.run_heading_p95_deg);
      e.at("samples").get_to(p.samples);
      s.pose_error = p;
    }
    if (j.contains("rejoins")) {
      for (const auto& [robot, step] : j.at("rejoins").items()) s.rejoins[std::stoi(robot)] = step.get<std::int64_t>();
    }
    j.at("steps").get_to(s.steps);
    j.at("silent_robot_steps").get_to(s.silent_robot_steps);
    j.at("live_robots").get_to(s.live_robots);
    j.at("full_coverage").get_to(s.full_coverage);
    j.at("rejected_samples").get_to(s.rejected_samples);
    j.at("driver").get_to(s.driver);
    s.discovery = j.value("discovery", std::string());
    j.at("wall_s").get_to(s.wall_s);
    j.at("steps_per_s").get_to(s.steps_per_s);
    for (const auto& [robot, t] : j.at("liveliness_lost_at_s").items()) s.liveliness_lost_at_s[std::stoi(robot)] = t.get<double>();
    for (const auto& [robot, t] : j.at("detection_latency_s").items()) s.detection_latency_s[std::stoi(robot)] = t.get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("summary JSON: ") + e.what());
  }
  return s;
}

std::string to_table(const RunSummary& s) {
  std::ostringstream out;
  auto row = [&out](const char* name, const std::string& value) {
    out << "  " << std::left << std::setw(24) << name << value << '\n';
  };
  auto num = [](double v, int digits) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(digits) << v;
    return o.str();
  };
  row("scenario", s.scenario);
  row("controller", s.controller);
  row("robots", std::to_string(s.robots));
  row("seed", std::to_string(s.seed));
  row("steps_to_full_coverage", s.steps_to_full_coverage ? std::to_string(*s.steps_to_full_coverage) : "-");
  row("coverage_pct", num(s.coverage_pct, 2));
  row("covered_cells", std::to_string(s.covered_cells) + " / " + std::to_string(s.free_cells));
  row("recovered_rate_pct", num(s.recovered_rate_pct, 3));
  row("redundancy", num(s.redundancy, 4));
  row("area_sensed_pct", num(s.area_sensed_pct, 3));
  row("one_cell_per_step_ref", std::to_string(s.one_cell_per_step_ref));
  row("efficiency", s.efficiency ? num(*s.efficiency, 4) : "-");
  row("collisions", std::to_string(s.collisions) + " (robot-robot " + std::to_string(s.robot_collisions) +
                        ", robot-target " + std::to_string(s.target_collisions) + ", robot-obstacle " +
                        std::to_string(s.obstacle_collisions) + ")");
  if (s.min_obstacle_clearance) row("min_obstacle_clearance_m", num(*s.min_obstacle_clearance, 3));
  if (!s.traps.empty()) {
    row("time_to_trap", s.time_to_trap ? std::to_string(*s.time_to_trap) : "-");
    for (const auto& t : s.traps) {
      const std::string name = "target " + std::to_string(t.target_id);
      row(name.c_str(), std::to_string(t.on_ring) + " / " + std::to_string(t.robots) + " on the ring, ring_radius_ratio " +
                            num(t.ring_radius_ratio, 3) + ", angular_uniformity " + num(t.angular_uniformity, 3));
    }
  }
  for (const auto& f : s.failures) {
    const std::string name = "failure of robot " + std::to_string(f.robot);
    std::string text = f.kind + " at step " + std::to_string(f.step);
    if (f.uniformity_before) text += ", uniformity before " + num(*f.uniformity_before, 3);
    if (f.uniformity_before) text += ", re-spaced after " + (f.respace_steps ? std::to_string(*f.respace_steps) + " steps" : std::string("-"));
    text += ", " + std::to_string(f.cells_left) + " cells of its own left, taken over after " +
            (f.takeover_steps ? std::to_string(*f.takeover_steps) + " steps" : std::string("-"));
    row(name.c_str(), text);
  }
  for (const auto& [robot, step] : s.rejoins) {
    const std::string name = "restart of robot " + std::to_string(robot);
    row(name.c_str(), "back at step " + std::to_string(step) + " with a peer's snapshot");
  }
  row("silent_robot_steps", std::to_string(s.silent_robot_steps));
  row("rejected_samples", std::to_string(s.rejected_samples));
  row("replica_splits", std::to_string(s.replica_splits) + " of " + std::to_string(s.replica_checks) +
                            " exchanges (agents' coverage digests differed)");
  row("live_robots", std::to_string(s.live_robots));
  if (s.pose_error) {
    const PoseErrorSummary& e = *s.pose_error;
    row("start_frame_error_m", "p50 " + num(e.start_p50_m, 3) + ", max " + num(e.start_max_m, 3) + " (heading max " +
                                   num(e.start_heading_max_deg, 2) + " deg; " + num(e.start_ranged_mean, 1) +
                                   " robots ranged per robot)");
    row("pose_error_m", "p50 " + num(e.run_p50_m, 3) + ", p95 " + num(e.run_p95_m, 3) + ", max " + num(e.run_max_m, 3) +
                            " (heading p95 " + num(e.run_heading_p95_deg, 2) + " deg)");
  }
  for (const auto& [robot, t] : s.detection_latency_s) {
    const std::string name = "detection of robot " + std::to_string(robot);
    row(name.c_str(), num(t, 3) + " s after its SIGKILL (liveliness lease)");
  }
  if (!s.discovery.empty()) row("discovery", s.discovery);
  row("wall_s", num(s.wall_s, 2));
  row("steps_per_s", num(s.steps_per_s, 1));
  return out.str();
}

}  // namespace swarm
