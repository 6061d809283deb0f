#pragma once
/// An agent's replica of the swarm's coverage map: a grow-only counter per (robot, cell),
/// merged by max, so merging is idempotent, commutative and associative: duplicates,
/// late samples and any delivery order converge to the same map.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "common/messages.hpp"
#include "common/types.hpp"

namespace swarm {

class CoverageReplica {
 public:
  /// @param robots number of robots (ids 0 .. robots-1); @param cells number of grid cells.
  CoverageReplica(int robots, int cells);

  /// Records `robot`'s own new visit of `cell` (local observation).
  void add_visit(RobotId robot, CellIndex cell);
  /// Merges a peer's delta (max per counter).
  /// @returns the number of counters it raised (0 for a duplicate or stale delta).
  /// @param newly_covered if given, receives the cells that were uncovered before.
  int merge(const CoverageDelta& delta, std::vector<CellIndex>* newly_covered = nullptr);
  /// The counters of `robot` raised since the last call, as a delta stamped with `step`.
  CoverageDelta take_delta(RobotId robot, Step step);
  /// Full state of one robot's counters (for snapshots).
  CoverageDelta snapshot(RobotId robot, Step step) const;

  /// Visits of `cell` summed over robots.
  std::uint32_t visits(CellIndex cell) const { return total_[cell]; }
  /// The nutrient concentration C of `cell` in units of its initial value A0: Eq. 1 sets
  /// C = A0 everywhere, and Algorithm 1's line 3 (Eq. 7) halves it on every visit, so
  /// C / A0 = 2^-visits. Algorithm 1 only ever asks whether C is still A0
  /// (at_initial_concentration), so A0's own value is no parameter.
  double concentration(CellIndex cell) const {
    return std::ldexp(1.0, -static_cast<int>(std::min(total_[cell], 2000U)));
  }
  /// C = A0: nobody has covered the cell yet (Algorithm 1, lines 5, 9 and 10).
  bool at_initial_concentration(CellIndex cell) const { return total_[cell] == 0; }
  bool covered(CellIndex cell) const { return !at_initial_concentration(cell); }
  int covered_cells() const { return covered_cells_; }
  int cell_count() const { return static_cast<int>(total_.size()); }
  int robots() const { return static_cast<int>(per_robot_.size()); }
  /// 64-bit digest of all counters (replicas holding the same state have equal digests),
  /// kept up to date as counters rise.
  std::uint64_t digest() const { return digest_; }

 private:
  /// One robot's counters, a count per cell, from calloc: the pages of cells it never
  /// visited are never touched, where zeroing them would cost each agent of a 100-robot
  /// mission 14 MB of page faults and memset at its first exchange.
  struct FreeCounts {
    void operator()(std::uint16_t* p) const { std::free(p); }
  };
  using Counts = std::unique_ptr<std::uint16_t[], FreeCounts>;

  void raise(RobotId robot, CellIndex cell, std::uint16_t count);
  /// `robot`'s counters, allocated (zeroed) on first use.
  /// @throws std::bad_alloc when they cannot be allocated
  std::uint16_t* counters(RobotId robot);

  int cells_;
  std::vector<Counts> per_robot_;  ///< null until first used
  std::vector<std::uint32_t> total_;
  std::vector<std::vector<CellIndex>> dirty_;
  int covered_cells_ = 0;
  std::uint64_t digest_ = 0x243F6A8885A308D3ULL;
};

}  // namespace swarm
