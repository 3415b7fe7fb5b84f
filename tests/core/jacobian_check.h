// The residual and constraint Jacobians of a problem against central differences at theta, column
// by column (step 1e-6 relative, tolerance 1e-6 relative).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/problem.h"

namespace pendubench::testing {

inline void ExpectJacobiansMatchCentralDifferences(const SteeringProblem& p, const std::vector<double>& theta,
                                                   const std::string& label) {
  const int n = p.num_parameters();
  std::vector<double> r(4), jac(4 * n), c(4), cjac(4 * n);
  ASSERT_TRUE(p.Jacobian(theta, r, jac)) << label;
  ASSERT_TRUE(p.ConstraintJacobian(theta, c, cjac, nullptr)) << label;
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(theta[j]));
    std::vector<double> tp = theta, tm = theta, rp(4), rm(4), cp(4), cm(4);
    tp[j] += h;
    tm[j] -= h;
    ASSERT_TRUE(p.Residuals(tp, rp) && p.Residuals(tm, rm)) << label;
    ASSERT_TRUE(p.Constraints(tp, cp, nullptr) && p.Constraints(tm, cm, nullptr)) << label;
    for (int i = 0; i < 4; ++i) {
      const double fd = (rp[i] - rm[i]) / (2 * h), fdc = (cp[i] - cm[i]) / (2 * h);
      EXPECT_NEAR(jac[i * n + j], fd, 1e-6 * std::max(1.0, std::abs(fd))) << label << " r" << i << " d" << j;
      EXPECT_NEAR(cjac[i * n + j], fdc, 1e-6 * std::max(1.0, std::abs(fdc))) << label << " c" << i << " d" << j;
    }
  }
}

}  // namespace pendubench::testing
