#pragma once
/// Which robot owns which grid cell: the Voronoi partition among sites (the robots'
/// start positions) on the grid's cell centres, and its repair when a robot drops out.
/// Agents and world share this code, so they agree on every cell.
#include <optional>
#include <vector>

#include "common/grid.hpp"
#include "common/types.hpp"

namespace swarm {

/// The site nearest to `p` (ties: the lowest index), leaving out those marked in
/// `excluded` (if given); none if every site is left out.
std::optional<RobotId> nearest_site(const std::vector<Vec2>& sites, const Vec2& p,
                                    const std::vector<bool>* excluded = nullptr);

/// For each grid cell, the index of the site nearest to its centre (ties: lowest index).
/// @throws std::invalid_argument if there is no site.
std::vector<RobotId> nearest_site_of_cells(const Grid& grid, const std::vector<Vec2>& sites);

/// Hands every cell `owner` gives to `from` to its nearest site not `excluded`.
/// @returns whether any cell changed owner (none does when every site is excluded).
bool hand_over_cells(std::vector<RobotId>& owner, const Grid& grid, const std::vector<Vec2>& sites, RobotId from,
                     const std::vector<bool>& excluded);

}  // namespace swarm
