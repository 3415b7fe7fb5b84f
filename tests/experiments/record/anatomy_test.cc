// Failure anatomy on the paper's layout (w in [2, 10], A in [-10, 10], phi in [0, 2 pi]).
#include "experiments/record/anatomy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace pendubench {
namespace {

TEST(Anatomy, NamesWhereARunEnded) {
  const ControllerLayout layout = ControllerLayout::Paper(4);
  // (w, A1..A4, phi2..phi4)
  const std::vector<double> interior = {4.57, 3.81, 4.65, 3.84, 0.1, 4.16, 2.41, 5.71};
  EXPECT_EQ(EndedAt(layout, interior, false, false), "elsewhere");
  EXPECT_EQ(EndedAt(layout, interior, true, false), "");
  EXPECT_EQ(EndedAt(layout, interior, false, true), "error");
  std::vector<double> on_bound = interior;
  on_bound[6] = 0;         // phi3 on its lower bound
  on_bound[7] = 2 * M_PI;  // phi4 on its upper bound
  EXPECT_EQ(EndedAt(layout, on_bound, false, false), "bound:phi3+phi4");
  const std::vector<double> basin = {2.0, 0.2, -0.1, 0.05, 0.0, 1.0, 2.0, 3.0};
  EXPECT_EQ(EndedAt(layout, basin, false, false), "low_energy_basin");
  std::vector<double> slow_but_strong = basin;
  slow_but_strong[1] = 3.0;  // w on its bound, but an amplitude of 30% of its bound: not the basin
  EXPECT_EQ(EndedAt(layout, slow_but_strong, false, false), "bound:w");
  EXPECT_EQ(EndedAt(layout, std::vector<double>{4.0}, false, false), "");  // no point of this layout
}

}  // namespace
}  // namespace pendubench
