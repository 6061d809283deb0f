// swarm_observe: the passive referee of a mission without a simulator. It reads the true
// poses the robots' bridges report (swarm/truth, as motion capture on a test field would),
// computes the ground-truth metrics of docs/spec.md with world/core's Referee once per
// period, publishes the run's ticks (their phase ends the run for the bridges and so the
// agents), and writes the summary.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <thread>

#include "common/clock_seconds.hpp"
#include "common/discovery_timing.hpp"
#include "common/exit_codes.hpp"
#include "common/progress_ticker.hpp"
#include "common/stop_on_signal.hpp"
#include "common/summary.hpp"
#include "idl/dds/dds_node.hpp"
#include "idl/dds/dds_setup.hpp"
#include "idl/proto/mission_options.hpp"
#include "swarmPubSubTypes.h"
#include "world/core/referee.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// The end of the run is told for this long (s) before the observer exits.
constexpr double kEndNoticeS = 1.0;
/// A true pose this far (m) outside the field is a bad sample, not a robot.
constexpr double kFieldMargin = 1.0;
/// Contacts are checked this many periods behind the clock: the robots' reports of an
/// instant have come by then.
constexpr double kContactLagPeriods = 3.0;

/// Checks that the e-stop holds: a robot that still moves two periods after it came (one
/// for the bridges to take it, one for this observer's sampling) breaks it.
class EStopWatch {
 public:
  /// Takes the e-stop samples that came in before period `k`.
  template <typename Received>
  void take(const std::vector<Received>& samples, swarm::Step k) {
    for (const auto& received : samples) {
      const bool stop = received.sample.stop();
      if (stop && !on_) since_ = k;
      if (stop != on_) spdlog::info("observe: e-stop {} at step {}", stop ? "on" : "off", k);
      on_ = stop;
    }
  }
  /// Counts the robots of `latest` that moved since the last period while the e-stop held.
  void check(const std::vector<std::optional<swarm::Vec2>>& latest, swarm::Step k) {
    if (on_ && k >= since_ + 2 && !previous_.empty()) {
      for (std::size_t i = 0; i < latest.size(); ++i) {
        if (latest[i] && previous_[i] && (*latest[i] - *previous_[i]).norm() > 1e-9) {
          ++moves_;
          spdlog::error("observe: robot {} moved during the e-stop (step {})", i, k);
        }
      }
    }
    previous_ = latest;
  }
  std::int64_t moves() const { return moves_; }

 private:
  bool on_ = false;
  swarm::Step since_ = 0;
  std::int64_t moves_ = 0;
  std::vector<std::optional<swarm::Vec2>> previous_;
};

/// Up to 8 centres of free cells nobody has covered yet, " (x, y)" each: what a stalled
/// run is waiting for.
std::string open_cells(const swarm::Referee& referee, const swarm::MissionConfig& mission) {
  std::string open;
  const swarm::Grid grid(mission.field, mission.grid_length());
  int listed = 0;
  for (swarm::CellIndex c = 0; c < static_cast<swarm::CellIndex>(grid.cell_count()) && listed < 8; ++c) {
    if (!referee.coverage().free(c) || referee.coverage().visits(c) > 0) continue;
    const swarm::Vec2 p = grid.centre(c);
    open += " (" + std::to_string(p.x()).substr(0, 5) + ", " + std::to_string(p.y()).substr(0, 5) + ")";
    ++listed;
  }
  return open;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_observe: ground truth of a mission from the true poses the robot bridges report"};
  swarm::MissionOptions mission_options;
  mission_options.add_to(app);
  swarm::dds::DdsSetup dds_setup;
  std::string summary_json, log_level = "warn";
  double discovery_timeout_s = 60.0;
  dds_setup.add_to(app);
  app.add_option("--summary-json", summary_json, "write the run summary as JSON to this file");
  swarm::ProgressLineOptions progress;
  progress.add_to(app);
  app.add_option("--discovery-timeout", discovery_timeout_s,
                 "seconds to wait for every robot's first pose and every agent's start")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("observe"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  try {
    const swarm::MissionConfig mission = mission_options.load();
    if (!mission.clock.wall()) {
      spdlog::error("swarm_observe referees wall-clock missions: give --clock wall (or clock {{ mode: WALL }})");
      return swarm::kExitBadInput;
    }
    swarm::Referee referee(mission);
    swarm::dds::quiet_fastdds_log();
    dds_setup.apply();
    swarm::dds::Waker waker;
    swarm::dds::Inbox<swarm_dds::RobotTruth> truths(waker);
    // The agents' leases, as their peers see them: when each robot was found gone.
    swarm::dds::LivelinessWatch leases(mission.robots.count, &waker);
    swarm::dds::Participant participant(mission.lockstep.domain_id, swarm::kObserverParticipantName,
                                        swarm::dds::observer_participant_id(),
                                        swarm::mission_participants(mission.robots.count, true));
    auto* truth_reader = participant.reader(participant.topic<swarm_dds::RobotTruthPubSubType>(swarm::dds::kTruthTopic),
                                            "truth_reader", &truths);
    // The e-stop, to check that it holds (EStopWatch).
    swarm::dds::Inbox<swarm_dds::EStop> estops(waker);
    participant.reader(participant.topic<swarm_dds::EStopPubSubType>(swarm::dds::kEStopTopic), "estop_reader", &estops);
    participant.reader(participant.topic<swarm_dds::RobotStatePubSubType>(swarm::dds::kRobotStateTopic),
                       swarm::dds::alive_reader_profile(mission.robots.count), &leases);
    EStopWatch estop;
    auto* tick_writer =
        participant.writer(participant.topic<swarm_dds::TickPubSubType>(swarm::dds::kTickTopic), "world_writer");
    swarm::StopFlag loop;
    const swarm::StopOnSignal<swarm::StopFlag> stop_on_signal(loop);

    const int n = mission.robots.count;
    std::vector<std::optional<swarm::Vec2>> latest(static_cast<std::size_t>(n));
    // What each robot reported since the last period, in order, and the step of its last report.
    std::vector<std::vector<swarm::TimedPosition>> reported(static_cast<std::size_t>(n));
    std::vector<std::optional<std::uint32_t>> last_step(static_cast<std::size_t>(n));
    std::int64_t rejected = 0;
    auto drain = [&] {
      for (const auto& received : truths.drain()) {
        const auto& t = received.sample;
        const bool inside = std::isfinite(t.x()) && std::isfinite(t.y()) && t.x() >= -kFieldMargin &&
                            t.y() >= -kFieldMargin && t.x() <= mission.field.width + kFieldMargin &&
                            t.y() <= mission.field.height + kFieldMargin;
        if (t.robot_id() >= n || !inside) {
          ++rejected;
          spdlog::warn("observe: rejected a true pose of robot {} at ({}, {})", t.robot_id(), t.x(), t.y());
          continue;
        }
        // A restarted bridge counts its periods anew: its first report restarts the order.
        auto& step = last_step[t.robot_id()];
        if (step && t.step() <= *step && t.step() > 1) continue;  // a duplicate or out of order
        step = t.step();
        latest[t.robot_id()] = swarm::Vec2(t.x(), t.y());
        reported[t.robot_id()].push_back(swarm::TimedPosition{received.source_time_s, *latest[t.robot_id()]});
      }
    };
    auto publish = [&](swarm::Step k, swarm::dds::Phase phase) {
      swarm_dds::Tick tick;
      tick.step(static_cast<std::uint32_t>(k));
      tick.phase(static_cast<std::uint8_t>(phase));
      tick.coverage_pct(100.0 * referee.coverage().covered_cells() / std::max(1, referee.coverage().free_cells()));
      std::vector<std::uint16_t> live;
      for (int i = 0; i < n; ++i) {
        if (latest[static_cast<std::size_t>(i)]) live.push_back(static_cast<std::uint16_t>(i));
      }
      tick.live_robots(live);
      if (!tick_writer->write(&tick)) spdlog::error("observe: tick write failed");
    };
    // The run starts once every robot reported where it is and every agent announced its
    // start, which it does on its first sensing frame: then every agent hears its robot,
    // and a failure scheduled at a step (swarm_launch --kill-bridge) comes after that.
    auto not_ready = [&] {
      std::vector<std::string> missing;
      for (int i = 0; i < n; ++i) {
        if (!latest[static_cast<std::size_t>(i)]) missing.push_back("robot " + std::to_string(i) + "'s pose");
        if (!leases.announced_step(i)) missing.push_back("agent " + std::to_string(i) + "'s start");
      }
      return missing;
    };
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(discovery_timeout_s));
    while (!loop.requested && !not_ready().empty()) {
      if (Clock::now() > deadline) {
        const auto missing = not_ready();
        std::string list;
        for (std::size_t i = 0; i < missing.size() && i < 8; ++i) list += (i ? ", " : "") + missing[i];
        spdlog::error(
            "observe: not every robot and agent was there within {} s ({} truth writers matched); missing: {}{}",
            discovery_timeout_s, swarm::dds::matched_writers(truth_reader), list, missing.size() > 8 ? ", ..." : "");
        return swarm::kExitError;
      }
      const auto seen = waker.generation();
      drain();
      waker.wait_after(seen, deadline);
    }
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(mission.clock.period_s()));
    const auto t_start = Clock::now();
    swarm::Step k = 0;
    swarm::ProgressLineGate progress_gate = progress.gate();
    auto next = t_start;
    while (!loop.requested && !referee.done()) {
      std::this_thread::sleep_until(next);
      next = std::max(next + period, Clock::now());
      drain();
      estop.take(estops.drain(), k);
      estop.check(latest, k);
      for (const swarm::Contact& c :
           referee.observe(k, reported, swarm::system_now_s() - kContactLagPeriods * mission.clock.period_s())) {
        spdlog::warn(
            "observe: robots {} and {} touch {:.3f} m apart (centres) at ({:.2f}, {:.2f}) and ({:.2f}, {:.2f}), "
            "step {}",
            c.a, c.b, c.distance, c.a_at.x(), c.a_at.y(), c.b_at.x(), c.b_at.y(), k);
      }
      for (auto& r : reported) r.clear();
      publish(k, swarm::dds::Phase::kRunning);
      if (progress.lines && progress_gate.due(k)) {
        std::cout << "progress " << k << ' '
                  << 100.0 * referee.coverage().covered_cells() / std::max(1, referee.coverage().free_cells()) << ' '
                  << n << '\n'
                  << std::flush;
      }
      ++k;
      if (k % (10 * static_cast<swarm::Step>(mission.clock.rate_hz)) == 0) {
        // Every 10 s: where the field is still open.
        spdlog::info("observe: step {}: {} of {} cells covered; uncovered cell centres:{}", k,
                     referee.coverage().covered_cells(), referee.coverage().free_cells(), open_cells(referee, mission));
      }
    }
    const auto t_end = Clock::now();
    const auto phase = loop.requested ? swarm::dds::Phase::kAborted : swarm::dds::Phase::kFinished;
    const auto notice_end = Clock::now() + std::chrono::duration<double>(kEndNoticeS);
    while (Clock::now() < notice_end) {
      publish(k, phase);
      std::this_thread::sleep_for(period);
    }
    spdlog::info("observe: robot moves during an e-stop: {}", estop.moves());
    const swarm::Contact& closest = referee.contacts().closest();
    spdlog::info(
        "observe: closest approach of two robots: {:.3f} m (centres; they touch under {:.3f} m): robots {} "
        "and {} at ({:.2f}, {:.2f}) and ({:.2f}, {:.2f}), {:.2f} s before the end",
        closest.distance, 2.0 * mission.robots.body_radius, closest.a, closest.b, closest.a_at.x(), closest.a_at.y(),
        closest.b_at.x(), closest.b_at.y(), swarm::system_now_s() - closest.t_s);
    swarm::RunSummary s = referee.summary();
    s.driver = "bridges";
    s.discovery = swarm::dds::describe(swarm::dds::network());
    s.liveliness_lost_at_s = leases.lost_at_s();
    s.rejected_samples = rejected + static_cast<std::int64_t>(swarm::dds::undecodable_payloads().load());
    s.wall_s = std::chrono::duration<double>(t_end - t_start).count();
    s.steps_per_s = s.wall_s > 0.0 ? static_cast<double>(s.steps) / s.wall_s : 0.0;
    if (progress.lines) std::cout << swarm::kSummaryLinePrefix << swarm::to_json(s, -1) << '\n' << std::flush;
    if (!summary_json.empty()) {
      std::ofstream out(summary_json);
      out << swarm::to_json(s) << '\n';
      if (!out) {
        spdlog::error("observe: cannot write the summary to {}", summary_json);
        return swarm::kExitError;
      }
    } else if (!progress.lines) {
      std::cout << swarm::to_table(s) << std::flush;
    }
    if (loop.requested) return swarm::kExitInterrupted;
    swarm::dds::exit_without_teardown(swarm::kExitOk);
  } catch (const swarm::ScenarioError& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("observe: {}", e.what());
    return swarm::kExitError;
  }
}
