// The coverage replica (a CRDT: merge by max per counter) and the concentration it gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "agent/core/coverage_replica.hpp"
#include "common/grid.hpp"

namespace swarm {
namespace {

std::vector<CoverageDelta> random_deltas(int robots, int cells, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<CoverageReplica> sources;
  for (int r = 0; r < robots; ++r) sources.emplace_back(robots, cells);
  std::vector<CoverageDelta> deltas;
  for (Step k = 0; k < 20; ++k) {
    for (int r = 0; r < robots; ++r) {
      for (int v = 0; v < 5; ++v) sources[r].add_visit(static_cast<RobotId>(r), static_cast<CellIndex>(rng() % cells));
      deltas.push_back(sources[r].take_delta(static_cast<RobotId>(r), k));
    }
  }
  return deltas;
}

TEST(CoverageReplica, TheConcentrationStartsAtA0AndHalvesAtEveryVisit) {
  CoverageReplica r(2, 3);
  EXPECT_EQ(r.concentration(1), 1.0);  // C / A0 = 1: Eq. 1
  EXPECT_TRUE(r.at_initial_concentration(1));
  r.add_visit(0, 1);
  r.add_visit(1, 1);
  r.add_visit(1, 1);
  EXPECT_EQ(r.concentration(1), 0.125);  // three visits, three halvings (Eq. 7)
  EXPECT_FALSE(r.at_initial_concentration(1));
  EXPECT_TRUE(r.covered(1));
  EXPECT_EQ(r.concentration(0), 1.0);
}

TEST(CoverageReplica, TheDigestFollowsTheStateWhateverPathLedThere) {
  // Visit by visit, and one full snapshot per robot merged into a fresh replica: the
  // same counters, the same (incrementally kept) digest; one more visit changes it.
  const int robots = 3, cells = 40;
  CoverageReplica visited(robots, cells);
  std::mt19937_64 rng(4);
  for (int i = 0; i < 200; ++i) {
    visited.add_visit(static_cast<RobotId>(rng() % robots), static_cast<CellIndex>(rng() % cells));
  }
  CoverageReplica merged(robots, cells);
  for (int r = robots - 1; r >= 0; --r) merged.merge(visited.snapshot(static_cast<RobotId>(r), 9));
  EXPECT_EQ(merged.digest(), visited.digest());
  merged.add_visit(1, 7);
  EXPECT_NE(merged.digest(), visited.digest());
  visited.add_visit(1, 7);
  EXPECT_EQ(merged.digest(), visited.digest());
  EXPECT_NE(CoverageReplica(robots, cells).digest(), visited.digest());
}

TEST(CoverageReplica, MergeIsIdempotentAndOrderIndependent) {
  const int robots = 4, cells = 50;
  const auto deltas = random_deltas(robots, cells, 3);
  CoverageReplica in_order(robots, cells);
  for (const auto& d : deltas) in_order.merge(d);

  auto shuffled = deltas;
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    CoverageReplica other(robots, cells);
    for (const auto& d : shuffled) other.merge(d);
    for (std::size_t i = 0; i < shuffled.size(); i += 3) {
      EXPECT_EQ(other.merge(shuffled[i]), 0) << "duplicate raised";
    }
    EXPECT_EQ(other.digest(), in_order.digest());
    for (int c = 0; c < cells; ++c) {
      EXPECT_EQ(other.visits(static_cast<CellIndex>(c)), in_order.visits(static_cast<CellIndex>(c)));
    }
  }
}

TEST(CoverageReplica, StaleDeltaRaisesNothingAndNewlyCoveredIsReported) {
  CoverageReplica source(2, 10), sink(2, 10);
  source.add_visit(1, 3);
  const auto first = source.take_delta(1, 0);
  source.add_visit(1, 3);
  source.add_visit(1, 7);
  const auto second = source.take_delta(1, 1);
  std::vector<CellIndex> fresh;
  EXPECT_EQ(sink.merge(second, &fresh), 2);
  EXPECT_EQ(fresh, (std::vector<CellIndex>{3, 7}));
  EXPECT_EQ(sink.merge(first), 0);  // counts are absolute: the older delta is dominated
  EXPECT_EQ(sink.visits(3), 2u);
  EXPECT_EQ(sink.covered_cells(), 2);
}

}  // namespace
}  // namespace swarm
