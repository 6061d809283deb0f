#pragma once
/// The agent's coverage replica over time, for measuring how far replicas differ on the
/// wall clock and how fast a covered cell reaches every one of them (scripts/bench wall).
/// One JSON object per line, written whenever the replica gained cells:
///   {"robot": I, "t": S, "step": K, "covered": N, "cells": "HEX"}
/// and a last one with "end": true when the run ended (an agent killed has none).
/// t: s on the system clock (one clock for all agents of a host); cells: the covered
/// cells as a bit set, cell c in bit (c % 4) of hex digit c / 4.
#include <fstream>
#include <string>

#include "agent/core/coverage_replica.hpp"
#include "common/types.hpp"

namespace swarm {

class ReplicaTrace {
 public:
  /// @throws std::runtime_error if `path` cannot be written (naming it)
  ReplicaTrace(const std::string& path, RobotId robot);

  /// Writes a line if `replica` covers more cells than at the last line (cells are never
  /// uncovered, so a new count is a new set).
  void record(double t_s, Step step, const CoverageReplica& replica);
  /// The last line: the replica at the end of the run.
  void finish(double t_s, Step step, const CoverageReplica& replica);

 private:
  std::ofstream out_;
  std::string path_;
  void write(double t_s, Step step, const CoverageReplica& replica, bool end);

  RobotId robot_;
  int covered_ = -1;
};

}  // namespace swarm
