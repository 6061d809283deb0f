// Voronoi partition (agent/core/voronoi.cpp) against brute force and geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "agent/core/voronoi.hpp"
#include "common/grid.hpp"

namespace swarm {
namespace {

std::vector<Vec2> random_sites(int n, const FieldSpec& f, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, f.width), uy(0.0, f.height);
  std::vector<Vec2> s;
  for (int i = 0; i < n; ++i) s.emplace_back(ux(rng), uy(rng));
  return s;
}

int brute_nearest(const std::vector<Vec2>& sites, const Vec2& p) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(sites.size()); ++i) {
    if ((sites[i] - p).squaredNorm() < (sites[best] - p).squaredNorm()) best = i;
  }
  return best;
}

TEST(Voronoi, CellsContainExactlyTheirNearestPoints) {
  const FieldSpec field{50.0, 30.0};
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto sites = random_sites(12, field, seed);
    const auto cells = bounded_voronoi_cells(sites, field);
    ASSERT_EQ(cells.size(), sites.size());
    std::mt19937_64 rng(seed * 77);
    std::uniform_real_distribution<double> ux(0.0, field.width), uy(0.0, field.height);
    for (int k = 0; k < 2000; ++k) {
      const Vec2 p(ux(rng), uy(rng));
      const int nearest = brute_nearest(sites, p);
      // Skip points within 1e-6 m of a bisector, where both answers are right.
      double second = 1e300;
      for (int i = 0; i < static_cast<int>(sites.size()); ++i) {
        if (i != nearest) second = std::min(second, (sites[i] - p).norm());
      }
      if (second - (sites[nearest] - p).norm() < 1e-6) continue;
      EXPECT_TRUE(polygon_contains(cells[nearest].polygon, p)) << "seed " << seed << " point " << p.transpose();
      for (int i = 0; i < static_cast<int>(sites.size()); ++i) {
        if (i != nearest) {
          EXPECT_FALSE(polygon_contains(cells[i].polygon, p, -1e-9));
        }
      }
    }
  }
}

TEST(Voronoi, CellsTileTheField) {
  const FieldSpec field{300.0, 300.0};
  for (int n : {1, 2, 10, 30}) {
    const auto cells = bounded_voronoi_cells(random_sites(n, field, static_cast<unsigned>(n)), field);
    double area = 0.0;
    for (const auto& c : cells) area += c.area;
    EXPECT_NEAR(area, field.width * field.height, 1e-6 * field.width * field.height) << n << " sites";
  }
}

TEST(Voronoi, TwoSitesSplitAtTheBisector) {
  const FieldSpec field{10.0, 4.0};
  const auto cells = bounded_voronoi_cells({Vec2(2.0, 2.0), Vec2(6.0, 2.0)}, field);
  EXPECT_NEAR(cells[0].area, 4.0 * 4.0, 1e-9);  // x in [0, 4]
  EXPECT_NEAR(cells[1].area, 6.0 * 4.0, 1e-9);  // x in [4, 10]
}

TEST(Voronoi, GridCellsGoToTheNearestSiteWithLowestIdOnTies) {
  const FieldSpec field{4.0, 4.0};
  const Grid grid(field, 1.0);
  // Both sites are equally near every cell centre on the line x = 2 ... none here, but
  // the mirror pair below ties on every centre of column 1 and 2 symmetrically.
  const auto owner = nearest_site_of_cells(grid, {Vec2(1.0, 2.0), Vec2(3.0, 2.0)});
  for (int row = 0; row < grid.rows(); ++row) {
    EXPECT_EQ(owner[grid.index(0, row)], 0);
    EXPECT_EQ(owner[grid.index(1, row)], 0);
    EXPECT_EQ(owner[grid.index(2, row)], 1);
    EXPECT_EQ(owner[grid.index(3, row)], 1);
  }
  const auto tie = nearest_site_of_cells(grid, {Vec2(2.5, 2.0), Vec2(2.5, 2.0)});
  for (RobotId o : tie) {
    EXPECT_EQ(o, 0);
  }
}

TEST(Voronoi, GridCellsGetWhatTheScanOverAllSitesGives) {
  // The search from the cells' x must agree with nearest_site's scan on every cell:
  // random sites, sites on cell centres and on cell edges (ties), duplicates.
  const Grid grid(FieldSpec{37.0, 23.0}, 0.5);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(0.0, 37.0), y(0.0, 23.0);
  std::uniform_int_distribution<int> col(0, grid.cols() - 1), row(0, grid.rows() - 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Vec2> sites;
    for (int i = 0; i < 1 + trial * 5; ++i) {
      switch (i % 4) {
        case 0: sites.emplace_back(x(rng), y(rng)); break;
        case 1: sites.push_back(grid.centre(col(rng), row(rng))); break;
        case 2: sites.emplace_back(0.5 * col(rng), 0.5 * row(rng)); break;
        default: sites.push_back(sites[static_cast<std::size_t>(i / 2)]); break;
      }
    }
    const auto owner = nearest_site_of_cells(grid, sites);
    for (CellIndex c = 0; c < static_cast<CellIndex>(grid.cell_count()); ++c) {
      ASSERT_EQ(owner[c], *nearest_site(sites, grid.centre(c))) << "trial " << trial << ", cell " << c;
    }
  }
}

TEST(Voronoi, GridCellsFarFromClusteredSitesGetWhatTheScanGives) {
  // Every site in one corner: far cells see many sites nearly as near as each other, so
  // the blocks' pruning keeps most of them, and rounding decides between some.
  const Grid grid(FieldSpec{60.0, 45.0}, 1.131);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> corner(0.0, 2.0);
  std::vector<Vec2> sites;
  for (int i = 0; i < 40; ++i) sites.emplace_back(corner(rng), corner(rng));
  sites.push_back(sites[3]);                // a duplicate: the lower index keeps its cells
  sites.emplace_back(59.0, 44.0);           // and one far away
  const auto owner = nearest_site_of_cells(grid, sites);
  for (CellIndex c = 0; c < static_cast<CellIndex>(grid.cell_count()); ++c) {
    ASSERT_EQ(owner[c], *nearest_site(sites, grid.centre(c))) << "cell " << c;
  }
}

TEST(Voronoi, RejectsSitesOutsideTheField) {
  EXPECT_THROW(bounded_voronoi_cells({Vec2(-1.0, 1.0)}, FieldSpec{5.0, 5.0}), std::invalid_argument);
  EXPECT_THROW(bounded_voronoi_cells({Vec2(std::nan(""), 1.0)}, FieldSpec{5.0, 5.0}), std::invalid_argument);
}

TEST(ConvexHull, TheVerticesOfTheHullAndNoPointInsideOrOnAnEdge) {
  // A square, its centre and the middle of one edge: the four corners, counter-clockwise.
  const std::vector<Vec2> points{Vec2(2.0, 2.0), Vec2(0.0, 0.0), Vec2(4.0, 0.0), Vec2(2.0, 0.0), Vec2(4.0, 4.0),
                                 Vec2(0.0, 4.0)};
  std::vector<std::size_t> hull = convex_hull_vertices(points);
  ASSERT_EQ(hull.size(), 4u);
  std::vector<std::size_t> sorted = hull;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<std::size_t>{1, 2, 4, 5}));
  double area = 0.0;  // shoelace: positive for counter-clockwise
  for (std::size_t k = 0; k < hull.size(); ++k) {
    const Vec2& a = points[hull[k]];
    const Vec2& b = points[hull[(k + 1) % hull.size()]];
    area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_NEAR(0.5 * area, 16.0, 1e-12);
  EXPECT_EQ(convex_hull_vertices({Vec2(1.0, 1.0), Vec2(2.0, 2.0)}), (std::vector<std::size_t>{0, 1}));
}

}  // namespace
}  // namespace swarm
