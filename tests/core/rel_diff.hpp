// ‖a − b‖ / ‖b‖ for the core tests' comparisons of impulses and velocities.
#pragma once

#include <petscvec.h>

#include <gtest/gtest.h>

namespace delassus::coretest {

inline double RelDiff(Vec a, Vec b) {
  Vec d;
  PetscReal nd, nb;
  EXPECT_EQ(VecDuplicate(a, &d), 0);
  EXPECT_EQ(VecWAXPY(d, -1.0, b, a), 0);
  EXPECT_EQ(VecNorm(d, NORM_2, &nd), 0);
  EXPECT_EQ(VecNorm(b, NORM_2, &nb), 0);
  VecDestroy(&d);
  return nd / nb;
}

} // namespace delassus::coretest
