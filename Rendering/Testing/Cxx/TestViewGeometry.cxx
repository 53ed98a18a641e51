// SPDX-License-Identifier: BSD-3-Clause
// Eq. (2) and the screen conventions, against the explicit formulas of the issue/paper.
#include "wsplatViewGeometry.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace wsplat;

TEST(ViewGeometry, RotationOfEquation2)
{
  for (double a : { -2.5, -0.3, 0.0, 0.7, 3.0 })
  {
    for (double b : { -1.5, -0.2, 0.0, 0.4, 1.5707963267948966 })
    {
      const glm::dmat3 R = RotationFromAngles(a, b);
      const glm::dvec3 et(-std::cos(a) * std::cos(b), -std::sin(a) * std::cos(b), -std::sin(b));
      const glm::dvec3 eu(std::cos(a) * std::sin(b), std::sin(a) * std::sin(b), -std::cos(b));
      const glm::dvec3 ev(-std::sin(a), std::cos(a), 0);
      for (int k = 0; k < 3; ++k)
      {
        EXPECT_DOUBLE_EQ(R[0][k], et[k]);
        EXPECT_DOUBLE_EQ(R[1][k], eu[k]);
        EXPECT_DOUBLE_EQ(R[2][k], ev[k]);
      }
      const glm::dmat3 I = glm::transpose(R) * R;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(I[c][r], r == c ? 1.0 : 0.0, 1e-15);
      EXPECT_NEAR(glm::determinant(R), -1.0, 1e-15);
    }
  }
}

TEST(ViewGeometry, AnglesRoundTrip)
{
  for (double a : { -3.0, -1.0, 0.0, 0.5, 2.9 })
  {
    for (double b : { -1.4, -0.5, 0.0, 0.9, 1.4 })
    {
      double a2, b2;
      AnglesFromDirection(RotationFromAngles(a, b)[0] * 3.0, a2, b2);
      const glm::dvec3 t1 = RotationFromAngles(a, b)[0], t2 = RotationFromAngles(a2, b2)[0];
      EXPECT_NEAR(glm::length(t1 - t2), 0.0, 1e-14);
      EXPECT_NEAR(b2, b, 1e-14);
    }
  }
  double a0 = 0, b0 = 0;
  EXPECT_THROW(AnglesFromDirection(glm::dvec3(0.0), a0, b0), std::invalid_argument);
}

TEST(ViewGeometry, VTKCameraConvention)
{
  const ScreenFrame f = FrameFromDirectionUp({ 0, 0, 2 }, { 0, 3, 0.5 });
  EXPECT_NEAR(glm::length(f.Direction - glm::dvec3(0, 0, 1)), 0, 1e-15);
  EXPECT_NEAR(glm::length(f.Y - glm::dvec3(0, 1, 0)), 0, 1e-15);
  // right = direction x up
  EXPECT_NEAR(glm::length(f.X - glm::dvec3(-1, 0, 0)), 0, 1e-15);
  EXPECT_THROW(FrameFromDirectionUp({ 0, 0, 1 }, { 0, 0, -2 }), std::invalid_argument);
  EXPECT_THROW(FrameFromDirectionUp({ 0, 0, 0 }, { 0, 1, 0 }), std::invalid_argument);
  const ScreenFrame g = FrameFromAngles(0.3, 0.2);
  EXPECT_NEAR(glm::dot(glm::cross(g.Direction, g.X), g.Y), -1.0, 1e-15); // left-handed, as eq. (2)
  EXPECT_NEAR(ScreenRotation(g), 0.0, 1e-14);
}
