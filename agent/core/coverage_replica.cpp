#include "agent/core/coverage_replica.hpp"

#include <algorithm>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>

#include "common/rng.hpp"

namespace swarm {

CoverageReplica::CoverageReplica(int robots, int cells)
    : cells_(cells), per_robot_(static_cast<std::size_t>(robots)), total_(static_cast<std::size_t>(cells), 0),
      dirty_(static_cast<std::size_t>(robots)) {
  if (robots <= 0 || cells <= 0) throw std::invalid_argument("coverage replica: robots and cells must be positive");
}

std::uint16_t* CoverageReplica::counters(RobotId robot) {
  auto& c = per_robot_.at(robot);
  if (!c) {
    c.reset(static_cast<std::uint16_t*>(std::calloc(static_cast<std::size_t>(cells_), sizeof(std::uint16_t))));
    if (!c) throw std::bad_alloc();
  }
  return c.get();
}

namespace {

/// One counter's share of the digest (the digest XORs those of all non-zero counters).
std::uint64_t digest_term(RobotId robot, CellIndex cell, std::uint16_t count) {
  return splitmix64((static_cast<std::uint64_t>(robot) << 48U) ^ (static_cast<std::uint64_t>(cell) << 16U) ^ count);
}

}  // namespace

void CoverageReplica::raise(RobotId robot, CellIndex cell, std::uint16_t count) {
  std::uint16_t* c = counters(robot);
  const std::uint16_t old = c[cell];
  if (count <= old) return;
  if (old != 0) digest_ ^= digest_term(robot, cell, old);
  digest_ ^= digest_term(robot, cell, count);
  if (total_[cell] == 0) ++covered_cells_;
  total_[cell] += static_cast<std::uint32_t>(count - old);
  c[cell] = count;
}

void CoverageReplica::add_visit(RobotId robot, CellIndex cell) {
  if (cell >= static_cast<CellIndex>(cells_)) throw std::out_of_range("coverage replica: cell out of range");
  std::uint16_t* c = counters(robot);
  if (c[cell] == std::numeric_limits<std::uint16_t>::max()) return;  // saturated
  dirty_[robot].push_back(cell);
  raise(robot, cell, static_cast<std::uint16_t>(c[cell] + 1));
}

int CoverageReplica::merge(const CoverageDelta& delta, std::vector<CellIndex>* newly_covered) {
  if (delta.robot >= per_robot_.size()) throw std::out_of_range("coverage replica: robot id out of range");
  int raised = 0;
  const std::uint16_t* own = delta.counts.empty() ? nullptr : counters(delta.robot);
  for (const auto& [cell, count] : delta.counts) {
    if (cell >= static_cast<CellIndex>(cells_)) throw std::out_of_range("coverage replica: cell out of range");
    if (count > own[cell]) {
      if (newly_covered && total_[cell] == 0) newly_covered->push_back(cell);
      raise(delta.robot, cell, count);
      ++raised;
    }
  }
  return raised;
}

CoverageDelta CoverageReplica::take_delta(RobotId robot, Step step) {
  CoverageDelta d{robot, step, Vec2(0.0, 0.0), {}, {}, {}};
  auto& dirty = dirty_.at(robot);
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  const std::uint16_t* c = counters(robot);
  d.counts.reserve(dirty.size());
  for (CellIndex cell : dirty) d.counts.emplace_back(cell, c[cell]);
  dirty.clear();
  return d;
}

CoverageDelta CoverageReplica::snapshot(RobotId robot, Step step) const {
  CoverageDelta d{robot, step, Vec2(0.0, 0.0), {}, {}, {}};
  const auto& c = per_robot_.at(robot);
  if (!c) return d;  // never counted a visit
  for (std::size_t cell = 0; cell < static_cast<std::size_t>(cells_); ++cell) {
    if (c[cell] > 0) d.counts.emplace_back(static_cast<CellIndex>(cell), c[cell]);
  }
  return d;
}

}  // namespace swarm
