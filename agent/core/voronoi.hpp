#pragma once
/// Voronoi partition of the field among the robots' initial positions (paper step 2).
#include <vector>

#include "common/cell_owners.hpp"  // nearest_site_of_cells
#include "common/grid.hpp"
#include "common/mission.hpp"
#include "common/types.hpp"

namespace swarm {

/// A Voronoi cell clipped to the field: a convex polygon, counter-clockwise.
struct VoronoiCell {
  std::vector<Vec2> polygon;
  /// Area (m^2).
  double area = 0.0;
};

/// Bounded Voronoi cells of all sites (CGAL Delaunay triangulation, cells clipped to the
/// field). A site that duplicates an earlier one gets an empty cell.
/// @throws std::invalid_argument if a site lies outside the field or is not finite.
std::vector<VoronoiCell> bounded_voronoi_cells(const std::vector<Vec2>& sites, const FieldSpec& field);


/// The indices of the points that are vertices of their convex hull, counter-clockwise
/// (CGAL's convex_hull_2; collinear points on an edge are left out). Fewer than three
/// points: all of them.
std::vector<std::size_t> convex_hull_vertices(const std::vector<Vec2>& points);

/// True if p lies inside or on a convex counter-clockwise polygon (tolerance `eps`, m).
bool polygon_contains(const std::vector<Vec2>& polygon, const Vec2& p, double eps = 1e-9);

}  // namespace swarm
