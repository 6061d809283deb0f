#pragma once
/// Runs a whole mission in one process without DDS: the same agent and world cores, in
/// the same lockstep order as the multi-process run, so both give the same summary.
#include <functional>

#include "common/mission.hpp"
#include "common/summary.hpp"

namespace swarm {

/// Called after every world step with (step, coverage %, live robots).
using ProgressFn = std::function<void(Step, double, int)>;

/// @throws std::invalid_argument / std::runtime_error on a bad mission.
RunSummary run_inproc(const MissionConfig& mission, const ProgressFn& progress = {});

}  // namespace swarm
