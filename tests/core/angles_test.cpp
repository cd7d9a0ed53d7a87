// The degree/radian factors against values computed independently: atan(1) = pi/4 rad is 45 deg.
#include "gnssray/core/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gnssray;

TEST(Angles, FactorsMatchAtan) {
  const double quarterPi = std::atan(1.0); // pi / 4, from the C library, not std::numbers
  // Tolerance: one or two ulps of the products (the factors are correctly rounded constants).
  EXPECT_NEAR(45.0 * kRadPerDeg, quarterPi, 2e-16);
  EXPECT_NEAR(quarterPi * kDegPerRad, 45.0, 2e-14);
  EXPECT_NEAR(kRadPerDeg * kDegPerRad, 1.0, 2e-16);
  EXPECT_DOUBLE_EQ(180.0 * kRadPerDeg, 4.0 * quarterPi);
}
