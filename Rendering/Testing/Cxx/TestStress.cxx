// SPDX-License-Identifier: BSD-3-Clause
// The stress classes of wsplatStress.h at test sizes: every class stays within its tolerance.
#include "wsplatStress.h"

#include <gtest/gtest.h>

#include <cstdio>

using namespace wsplat;

namespace
{
void Expect(const stress::Result& r)
{
  std::printf("%-10s worst %.3e (tolerance %.0e) over %d cases at %s; %d left out%s%s\n", r.Class.c_str(), r.Worst,
    r.Tolerance, r.Count, r.Case.c_str(), r.LeftOut, r.LeftOut ? ": " : "", r.LeftOutCases.c_str());
  EXPECT_LE(r.Worst, r.Tolerance) << r.Class << ": " << r.Case << " (" << r.Check << ")";
  EXPECT_GT(r.Count, 0);
  // The cases no screen of the harness resolves are few, and named.
  EXPECT_LE(r.LeftOut, r.Count / 4) << r.Class << ": " << r.LeftOutCases;
}
} // namespace

TEST(Stress, Directions) { Expect(stress::Directions(stress::Options())); }
TEST(Stress, Shapes) { Expect(stress::Shapes(stress::Options())); }
TEST(Stress, Values) { Expect(stress::Values(stress::Options())); }
TEST(Stress, Parameters) { Expect(stress::Parameters(stress::Options())); }
TEST(Stress, Linearity) { Expect(stress::Linearity(stress::Options())); }
TEST(Stress, Accumulation) { Expect(stress::Accumulation(stress::Options())); }
