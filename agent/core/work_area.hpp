#pragma once
/// Where one robot searches, apart from the rest of the agent: the Voronoi partition of
/// the start positions (a dead robot's cells handed over, with repartition_on_failure),
/// the cells the obstacle map holds blocked (they count as done), the uncovered cells of
/// every robot's Voronoi cell with the sum of their centres (what work sharing weighs),
/// and the area this robot works in now: its own cell, or its share of a cell it helps.
///
/// In lockstep every agent updates it from the same replica at the same steps, so all
/// hold the same partition and the same assignment (assign_help, work_sharing.hpp). The
/// replica is passed in where a count needs it; the area keeps no pointer to it.
#include <cstdint>
#include <optional>
#include <vector>

#include "agent/core/balanced_partition.hpp"
#include "agent/core/controller.hpp"
#include "agent/core/coverage_replica.hpp"
#include "agent/core/lanes.hpp"
#include "agent/core/sweep_plan.hpp"
#include "agent/core/work_sharing.hpp"
#include "common/grid.hpp"

namespace swarm {

class WorkArea {
 public:
  /// `robots` robots, of which this one is `self`; nothing partitioned yet.
  WorkArea(const Grid& grid, RobotId self, std::size_t robots);

  /// Sweeps its own region lane after lane from the end nearer its start (or, after a
  /// hand-over, its position), and, with a balanced partition, counts the lanes' trips
  /// and changes in the balance (docs/controllers.md). Call before partition().
  void sweep_by_lanes(const Lanes& lanes);
  /// The partition of `sites` (m, by robot id): each grid cell goes to the robot whose
  /// site is nearest (ties: the lower id), or with `balance` to its owner in the power
  /// diagram balanced by finishing time (balance_partition); this robot then works its
  /// own cell.
  void partition(const std::vector<Vec2>& sites, const CoverageReplica& coverage,
                 const BalanceCosts* balance = nullptr);
  /// The partition, blocked cells and assignment of a peer's snapshot (ReplicaSnapshot).
  /// Its work counts must come out as the snapshot's (check remaining()); the sums of the
  /// uncovered centres are then set to the sender's, to the last bit.
  void restore(const std::vector<RobotId>& owner, const std::vector<Vec2>& sites, const std::vector<CellIndex>& blocked,
               const std::vector<int>& works_in, const CoverageReplica& coverage);
  void set_uncovered_sum(RobotId j, const Vec2& sum) { uncovered_sum_[j] = sum; }
  bool partitioned() const { return !own_cell_.empty(); }

  /// A cell got its first visit: the counts go down unless it was blocked already.
  void note_covered(CellIndex c);
  /// Makes `cells` (increasing) the blocked cells, adjusting the counts.
  void set_blocked(const std::vector<CellIndex>& cells, const CoverageReplica& coverage);

  /// Hands robot `dead`'s cells to the live robot (not `retired`) with the nearest start,
  /// as every agent does at the same step; this robot goes back to its own cell if it
  /// worked in the dead one. After a balanced partition the dead robot's uncovered cells
  /// are balanced at the next rebalance() among the robots free to work, from their
  /// positions, each bringing its own remaining cells (balance_partition's base steps),
  /// so its neighbours share them by the rule of the start. No effect before partition().
  void hand_over(RobotId dead, const std::vector<bool>& retired, const std::vector<std::optional<Vec2>>& positions,
                 const CoverageReplica& coverage, bool share_work);
  /// The wall-clock rule from now on balances (balance_partition) instead of taking the
  /// nearest site. Call before assign_owners().
  void balance_by(const BalanceCosts& costs);
  /// The wall-clock rule (docs/coordination.md): every grid cell goes to the nearest
  /// site not `excluded` (robots not heard of, or out of the search), or with
  /// balance_by() to its owner in the balanced partition of those sites, whatever
  /// happened before, so agents that hold the same sites and the same excluded robots
  /// hold the same owners. This robot goes back to its own cell if the one it worked in lost its owner.
  /// Changes nothing if every site is excluded. Before partition(): no effect.
  void assign_owners(const std::vector<Vec2>& sites, const std::vector<bool>& excluded,
                     const std::vector<std::optional<Vec2>>& positions, const CoverageReplica& coverage,
                     bool share_work);
  /// Recomputes the work-sharing assignment (at exchange steps, when the replicas agree)
  /// and, with `share_work`, the area this robot works in.
  /// @param positions every robot's last known position (m), this one's included
  /// @param busy robots trapping or dead: they neither work nor help
  void rebalance(const std::vector<std::optional<Vec2>>& positions, const HelpCosts& costs,
                 const std::vector<bool>& busy, const CoverageReplica& coverage, bool share_work);

  /// Works in robot `owner`'s cell (-1: none): the whole own cell, or the share of a
  /// split cell (its uncovered cells nearest this robot among the robots the assignment
  /// puts there, by `positions`; ties: the lowest id).
  void work_in(int owner, const std::vector<std::optional<Vec2>>& positions, const CoverageReplica& coverage,
               bool share_work);

  /// What the controller searches: the cells of this robot's share, or, once its share
  /// of a split cell is done before the next exchange, the rest of that cell.
  SearchArea search_area(bool share_work, bool roam_when_done) const;

  const std::vector<RobotId>& owner() const { return owner_; }
  const std::vector<Vec2>& sites() const { return sites_; }
  const std::vector<std::uint8_t>& blocked() const { return blocked_; }
  const std::vector<CellIndex>& blocked_cells() const { return blocked_cells_; }
  /// Blocked cells not covered (they count as done).
  int blocked_uncovered() const { return blocked_uncovered_; }
  /// Uncovered cells of robot j's Voronoi cell, and the sum of their centres (m).
  int remaining(RobotId j) const { return cell_work_[j].remaining; }
  const Vec2& uncovered_sum(RobotId j) const { return uncovered_sum_[j]; }
  int own_uncovered() const { return own_uncovered_; }
  /// Owner id of the cell this robot works in now (itself, a robot it helps, or -1).
  int works_in() const { return works_in_; }
  /// The assignment of the last rebalance (per robot: the owner of the cell it works in).
  const HelpAssignment& assignment() const { return assignment_; }

 private:
  bool done(CellIndex c, const CoverageReplica& coverage) const { return coverage.covered(c) || blocked_[c] != 0; }
  /// A cell needs no visit any more (covered, or blocked): the counts go down.
  void count_newly_covered(CellIndex c);
  /// The reverse: a cell no longer blocked and not covered needs a visit again.
  void count_newly_open(CellIndex c);
  /// Uncovered cells per Voronoi cell and in the own cell, from the replica.
  void count_work(const CoverageReplica& coverage);
  /// After owner_ changed: the own cell, its sweep order from this robot's position (its
  /// start if unknown), the work counts; the mask of the cell worked in is rebuilt by the
  /// work_in() that must follow.
  void take_owners(const std::vector<std::optional<Vec2>>& positions, const CoverageReplica& coverage);
  /// The order of the own region's lanes, from the end of its uncovered cells nearer
  /// `from` (with sweep_by_lanes).
  void plan_sweep(const Vec2& from, const CoverageReplica& coverage);
  /// The cells handed over since the last exchange, balanced among the robots not
  /// `busy` from their `positions`, each bringing its other uncovered cells as base steps.
  void balance_handed_over(const std::vector<std::optional<Vec2>>& positions, const std::vector<bool>& busy,
                           const CoverageReplica& coverage, bool share_work);
  /// The problem of balancing `cells` among the robots at `starts` (per cell its lane
  /// as band, with sweep_by_lanes).
  BalanceProblem balance_problem(const std::vector<CellIndex>& cells,
                                 const std::vector<std::optional<Vec2>>& starts) const;
  /// The lane run of the own region swept now, or none (none planned, or none left).
  std::optional<LaneRun> sweep_run() const;
  Grid grid_;
  RobotId self_;
  std::size_t robots_;
  /// Voronoi owner of every grid cell, and the robots' start positions (the sites).
  std::vector<RobotId> owner_;
  std::vector<Vec2> sites_;
  std::vector<std::uint8_t> own_cell_;
  int own_uncovered_ = 0;
  std::vector<CellIndex> blocked_cells_;
  std::vector<std::uint8_t> blocked_;
  int blocked_uncovered_ = 0;
  /// Uncovered cells per Voronoi cell (by owner) and the sum of their centres.
  std::vector<CellWork> cell_work_;
  std::vector<Vec2> uncovered_sum_;
  HelpAssignment assignment_;
  /// The cell worked in (owner id, -1: none) and the mask and uncovered count of this
  /// robot's share of it.
  int works_in_ = -1;
  std::vector<std::uint8_t> work_mask_;
  /// The cells work_mask_ holds when it is a share of a cell; none when it is the own
  /// region's mask (a copy of own_cell_).
  std::optional<std::vector<CellIndex>> work_cells_;
  int work_uncovered_ = 0;
  /// The work area was split with other robots at the last rebalance.
  bool shared_last_ = false;
  /// The costs of the balanced partition, if it is one, and the cells handed over since
  /// the last exchange, to balance at the next.
  std::optional<BalanceCosts> balance_;
  std::vector<CellIndex> to_balance_;
  /// The lanes' rows; empty without sweep_by_lanes.
  LaneLayout layout_;
  /// The own region's lane runs in their sweep order (plan_lane_runs), per grid cell the
  /// run it lies in (-1: none), and the uncovered cells per run.
  std::vector<LaneRun> runs_;
  std::vector<int> run_of_cell_;
  std::vector<int> run_left_;
  /// This robot works its own region alone (the sweep order applies).
  bool sweeping_own_ = false;
  /// Mask of the whole Voronoi cell worked in (owner cell_mask_owner_).
  std::vector<std::uint8_t> cell_mask_;
  int cell_mask_owner_ = -2;
  /// The cells of cell_mask_owner_, in increasing order.
  std::vector<CellIndex> cells_of_mask_owner_;
};

}  // namespace swarm
