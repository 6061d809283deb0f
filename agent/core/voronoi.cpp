// The only translation unit that includes CGAL (it costs ~8 s and 700 MB to compile).
#include "agent/core/voronoi.hpp"

#include <CGAL/Convex_hull_traits_adapter_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/property_map.h>

#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace swarm {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::size_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;

/// Keeps the part of `poly` on the side of the bisector of (site, other) nearer to site.
std::vector<Vec2> clip_by_bisector(const std::vector<Vec2>& poly, const Vec2& site, const Vec2& other) {
  const Vec2 normal = other - site;
  const double offset = normal.dot(0.5 * (site + other));
  auto side = [&](const Vec2& p) { return normal.dot(p) - offset; };  // <= 0: keep
  std::vector<Vec2> out;
  out.reserve(poly.size() + 1);
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[(i + 1) % poly.size()];
    const double sa = side(a);
    const double sb = side(b);
    if (sa <= 0.0) out.push_back(a);
    if ((sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0)) out.push_back(a + (b - a) * (sa / (sa - sb)));
  }
  return out;
}

double polygon_area(const std::vector<Vec2>& poly) {
  double twice = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[(i + 1) % poly.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

void check_sites(const std::vector<Vec2>& sites, const FieldSpec& field) {
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const Vec2& s = sites[i];
    if (!std::isfinite(s.x()) || !std::isfinite(s.y()) || s.x() < 0.0 || s.y() < 0.0 || s.x() > field.width ||
        s.y() > field.height) {
      throw std::invalid_argument("voronoi: site " + std::to_string(i) + " lies outside the field");
    }
  }
}

}  // namespace

std::vector<VoronoiCell> bounded_voronoi_cells(const std::vector<Vec2>& sites, const FieldSpec& field) {
  check_sites(sites, field);
  std::vector<std::pair<Kernel::Point_2, std::size_t>> points;
  points.reserve(sites.size());
  for (std::size_t i = 0; i < sites.size(); ++i) points.emplace_back(Kernel::Point_2(sites[i].x(), sites[i].y()), i);
  Delaunay dt;
  dt.insert(points.begin(), points.end());

  const std::vector<Vec2> box{{0.0, 0.0}, {field.width, 0.0}, {field.width, field.height}, {0.0, field.height}};
  std::vector<VoronoiCell> cells(sites.size());
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    const std::size_t i = v->info();
    std::vector<Vec2> poly = box;
    if (dt.number_of_vertices() > 1) {
      auto circ = dt.incident_vertices(v);
      const auto done = circ;
      do {
        if (!dt.is_infinite(circ)) {
          poly = clip_by_bisector(poly, sites[i], sites[circ->info()]);
        }
      } while (++circ != done);
    }
    cells[i].polygon = std::move(poly);
    cells[i].area = polygon_area(cells[i].polygon);
  }
  return cells;
}


bool polygon_contains(const std::vector<Vec2>& polygon, const Vec2& p, double eps) {
  if (polygon.size() < 3) return false;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % polygon.size()];
    const Vec2 e = b - a;
    const double cross = e.x() * (p.y() - a.y()) - e.y() * (p.x() - a.x());
    if (cross < -eps * e.norm()) return false;
  }
  return true;
}

std::vector<std::size_t> convex_hull_vertices(const std::vector<Vec2>& points) {
  std::vector<std::size_t> indices(points.size());
  std::iota(indices.begin(), indices.end(), std::size_t{0});
  if (points.size() < 3) return indices;
  std::vector<Kernel::Point_2> p;
  p.reserve(points.size());
  for (const auto& v : points) p.emplace_back(v.x(), v.y());
  using Traits = CGAL::Convex_hull_traits_adapter_2<Kernel, CGAL::Pointer_property_map<Kernel::Point_2>::type>;
  std::vector<std::size_t> out;
  CGAL::convex_hull_2(indices.begin(), indices.end(), std::back_inserter(out), Traits(CGAL::make_property_map(p)));
  return out;
}

}  // namespace swarm
