// The area-sensed ground truth (world/core/area_sensing.hpp) against analytic areas.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "world/core/area_sensing.hpp"

namespace swarm {
namespace {

constexpr double kR = 0.8;
const double kL = kR * std::numbers::sqrt2;

TEST(AreaSensing, OneSegmentSensesItsCapsule) {
  const FieldSpec field{40.0, 40.0};
  AreaSensing area(field, 0.02, kR);
  area.sweep({10.0, 20.0}, {30.0, 20.0});
  const double capsule = 2.0 * kR * 20.0 + std::numbers::pi * kR * kR;
  EXPECT_NEAR(area.sensed_pct(), 100.0 * capsule / (40.0 * 40.0), 0.02);
}

TEST(AreaSensing, LanesTwoRApartTileTheField) {
  const FieldSpec field{20.0, 20.0};
  AreaSensing area(field, kL / 8.0, kR);
  for (double y = kR; y < 20.0 + kR; y += 2.0 * kR) area.sweep({0.0, y}, {20.0, y});
  EXPECT_DOUBLE_EQ(area.sensed_pct(), 100.0);
}

TEST(AreaSensing, LanesWiderThanTwoRLeaveTheGaps) {
  const FieldSpec field{22.0, 22.0};
  AreaSensing area(field, 0.01, kR);
  const double spacing = 2.5 * kR;  // 0.5 R unsensed between lanes
  for (double y = spacing / 2.0; y < 22.0; y += spacing) area.sweep({0.0, y}, {22.0, y});
  // 11 lanes of 2R: 17.6 m of 22 m sensed.
  EXPECT_NEAR(area.sensed_pct(), 100.0 * 11.0 * 2.0 * kR / 22.0, 0.1);
}

TEST(AreaSensing, EveryCellCentreVisitedSensesTheWholeField) {
  const int cells = 20;
  const FieldSpec field{cells * kL, cells * kL};
  AreaSensing area(field, kL / 8.0, kR);
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      const Vec2 c((i + 0.5) * kL, (j + 0.5) * kL);
      area.sweep(c, c);
    }
  }
  EXPECT_DOUBLE_EQ(area.sensed_pct(), 100.0);
}

TEST(AreaSensing, SweepingBetweenRowsReachesEveryCentreButSensesOneOverSqrt2) {
  // A robot driven along the line between two cell rows has both rows' centres within R
  // (the cell-centre metric counts them all) yet senses only a 2R strip of each 2L.
  const int cells = 20;
  const FieldSpec field{cells * kL, cells * kL};
  AreaSensing area(field, 0.005, kR);
  for (int pair = 0; pair < cells / 2; ++pair) {
    const double y = (2 * pair + 1) * kL;
    area.sweep({0.0, y}, {cells * kL, y});
  }
  EXPECT_NEAR(area.sensed_pct(), 100.0 / std::numbers::sqrt2, 0.5);
}

TEST(AreaSensing, RejectsNonPositiveSpacingOrRadius) {
  const FieldSpec field{10.0, 10.0};
  EXPECT_THROW(AreaSensing(field, 0.0, kR), std::invalid_argument);
  EXPECT_THROW(AreaSensing(field, 0.1, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace swarm
