// swarm_bridge_sim: an example robot bridge, one process per robot as on robot computers,
// with its own model of a differential-drive robot and no swarm_world anywhere. It turns
// the agent's velocity into wheel speeds within the robot's limits, integrates them (with
// odometry noise), makes its neighbour readings from the true poses the other bridges
// report (a stand-in for range sensing), and holds the robot still when commands stop or
// the swarm is e-stopped. docs/robot-bridge.md is the contract it follows.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "common/angles.hpp"
#include "common/clock_seconds.hpp"
#include "common/exit_codes.hpp"
#include "common/rng.hpp"
#include "common/stop_on_signal.hpp"
#include "deploy/bridge/diff_drive.hpp"
#include "deploy/bridge/robot_bridge.hpp"
#include "idl/dds/dds_setup.hpp"
#include "idl/proto/mission_options.hpp"
#include "world/core/world_sim.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// Periods the bridge goes on reporting the end of the run before it exits (its agent
/// must read it).
constexpr int kEndPeriods = 20;
/// A peer whose true pose is older than this (s) is no longer listed as live; it is still
/// seen where it stopped (a dead robot stands on the field, and range sensing sees it).
constexpr double kPeerFreshS = 1.0;
/// With --await-truth-readers: seconds the bridge waits for them at most (the observer's
/// own discovery timeout), then it goes on anyway, with a warning.
constexpr double kAwaitTruthReadersS = 60.0;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_bridge_sim: a simulated differential-drive robot behind the robot seam (one per robot)"};
  swarm::MissionOptions mission_options;
  mission_options.add_to(app);
  int id = -1;
  swarm::dds::DdsSetup dds_setup;
  std::string log_level = "warn";
  int await_truth_readers = 0;
  app.add_option("--id", id, "this robot's id, 0 .. robots-1")->required()->check(CLI::Range(0, 999));
  app.add_option("--await-truth-readers", await_truth_readers,
                 "publish no sensing (so its agent neither starts nor moves the robot) until this many readers of "
                 "the robot's true pose are matched, its own included: swarm_launch --bridges gives robots + 1 (the "
                 "observer and every bridge), so that the observer's ground truth holds the robot's whole path")
      ->check(CLI::NonNegativeNumber);
  dds_setup.add_to(app);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("bridge" + std::to_string(id)));
  spdlog::set_level(spdlog::level::from_str(log_level));
  try {
    const swarm::MissionConfig mission = mission_options.load();
    if (!mission.clock.wall()) {
      spdlog::error("swarm_bridge_sim runs on the wall clock: give --clock wall (or clock {{ mode: WALL }})");
      return swarm::kExitBadInput;
    }
    if (id >= mission.robots.count) {
      spdlog::error("--id {} out of range: the mission has {} robots", id, mission.robots.count);
      return swarm::kExitBadInput;
    }
    swarm::dds::quiet_fastdds_log();
    dds_setup.apply();
    const auto robot = static_cast<swarm::RobotId>(id);
    const double period_s = mission.clock.period_s();
    // The robot stops when commands stop: as soon as a command is stale, and never later
    // than the periods the agent kept it clear of the others for.
    const double watchdog_s =
        std::min(mission.clock.stale_after_s, static_cast<double>(mission.clock.hold_periods(mission.link)) * period_s);
    swarm::bridge::RobotBridge bridge(mission, robot, watchdog_s);
    swarm::StopFlag loop;
    const swarm::StopOnSignal<swarm::StopFlag> stop_on_signal(loop);

    swarm::bridge::DiffDriveLimits limits;
    limits.wheel_base = std::max(0.02, 2.0 * mission.robots.body_radius);
    limits.max_wheel_speed = mission.max_speed() / period_s;  // m/s: the agent's top speed
    swarm::Pose2 truth{swarm::initial_positions(mission)[robot], 0.0};
    swarm::Pose2 odometry = truth;
    auto rng = swarm::make_stream(mission.seed, robot ^ 0x4252494447450000ULL);
    auto gauss = [&rng](double sigma) { return sigma > 0.0 ? std::normal_distribution<double>(0.0, sigma)(rng) : 0.0; };
    const auto& noise = mission.noise;

    swarm::Step step = 0;
    int end_periods = 0;
    auto next = Clock::now();
    // The truth writer is volatile: poses written before the observer matched never reach
    // it, and a robot that moved meanwhile leaves cells that its agent (and, by the
    // replicas, every agent) counts covered and the observer never sees: nobody goes back
    // to them (CI: a 2 x 3 block at robot 3's start stayed open until the timeout). So
    // its agent gets no sensing, and the robot stands, until its truth readers are there;
    // the others meanwhile see it standing (truth of step 0, before its first period).
    const auto await_deadline =
        next + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kAwaitTruthReadersS));
    while (!loop.requested && await_truth_readers > 0 && bridge.truth_readers() < await_truth_readers &&
           bridge.run_phase() == swarm::dds::Phase::kRunning) {
      if (Clock::now() > await_deadline) {
        spdlog::warn("bridge {}: {} of {} readers of its true pose matched after {:.0f} s: it goes on", id,
                     bridge.truth_readers(), await_truth_readers, kAwaitTruthReadersS);
        break;
      }
      bridge.publish_truth(0, truth, period_s);
      next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
      std::this_thread::sleep_until(next);
    }
    next = Clock::now();
    while (!loop.requested) {
      std::this_thread::sleep_until(next);
      next = std::max(next + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s)),
                      Clock::now());
      const swarm::dds::Phase phase = bridge.run_phase();
      ++step;
      // What the robot senses at this instant, the start of period `step`: its pose now
      // (the motion of the period before is in it, and applied_command_step names that
      // period's command), and the others where they are now. Between a peer's last two
      // reports it moved straight, and its periods run out of phase with this one's, so
      // that is exact. (Sensed at the end of this period instead, moved on at their last
      // velocity, a peer that stopped or turned meanwhile was sensed up to a step of its
      // motion from where it was, and robots touched now and then.)
      swarm::SensingFrame frame;
      frame.robot = robot;
      frame.step = step;
      frame.odometry = odometry;
      std::vector<swarm::RobotId> live{robot};
      const auto now = Clock::now();
      const double now_s = swarm::system_now_s();
      for (const auto& [peer, seen] : bridge.peer_truths()) {
        if (std::chrono::duration<double>(now - seen.came).count() <= kPeerFreshS) live.push_back(peer);
        const swarm::Vec2 d = seen.track.position_at(now_s, 2.0 * period_s) - truth.position;
        const double range = d.norm();
        if (range > mission.proximity_range()) continue;
        frame.neighbours.push_back(swarm::RangeBearing{
            static_cast<int>(peer), std::max(0.0, range + gauss(noise.range_sigma)),
            swarm::wrap_angle(std::atan2(d.y(), d.x()) - truth.heading + gauss(noise.bearing_sigma))});
      }
      std::sort(live.begin(), live.end());
      bridge.publish_sensing(frame, live, phase);
      // Then this period's motion, by the newest command.
      const swarm::Vec2 v = bridge.command_now() / period_s;  // m per period -> m/s
      const auto segments = swarm::bridge::turn_then_drive(v, truth.heading, limits, period_s);
      const swarm::Pose2 free_motion = swarm::bridge::integrate(truth, segments, limits.wheel_base);
      // The field's edge stops the robot (a wall), and its wheels with it.
      truth = free_motion;
      truth.position = truth.position.cwiseMax(swarm::Vec2(0.0, 0.0))
                           .cwiseMin(swarm::Vec2(mission.field.width, mission.field.height));
      // Odometry: the same wheels, each read with noise (odometry_sigma m per period).
      const double wheel_noise = noise.odometry_sigma / period_s;
      auto read = segments;
      for (auto& segment : read) {
        segment.wheels.left += gauss(wheel_noise);
        segment.wheels.right += gauss(wheel_noise);
      }
      odometry = swarm::bridge::integrate(odometry, read, limits.wheel_base);
      odometry.position += truth.position - free_motion.position;
      // The pose it reaches at the end of this period's motion, stamped with that time.
      bridge.publish_truth(step, truth, period_s);
      if (phase != swarm::dds::Phase::kRunning && ++end_periods >= kEndPeriods) break;
    }
    const auto& s = bridge.stats();
    spdlog::info(
        "bridge {}: {} periods, {} commands, watchdog held it {} periods ({} after a command's H periods), e-stop {} "
        "periods, {} rejected",
        id, step, s.commands_taken, s.watchdog_periods, s.overheld_periods, s.estop_periods, s.rejected_samples);
    if (loop.requested) return swarm::kExitInterrupted;
    swarm::dds::exit_without_teardown(swarm::kExitOk);
  } catch (const swarm::ScenarioError& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("bridge {}: {}", id, e.what());
    return swarm::kExitError;
  }
}
