#include "core/model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pendubench {
namespace {

void RequireFinite(double v, const char* name) {
  if (!std::isfinite(v)) {
    std::ostringstream s;
    s << "model field '" << name << "' must be a finite number, got " << v;
    throw std::invalid_argument(s.str());
  }
}

void RequirePositive(double v, const char* name) {
  RequireFinite(v, name);
  if (!(v > 0)) {
    std::ostringstream s;
    s << "model field '" << name << "' must be > 0, got " << v;
    throw std::invalid_argument(s.str());
  }
}

}  // namespace

void ValidateModel(const ModelParams& p) {
  RequireFinite(p.a1, "a1");
  RequirePositive(p.a2, "a2");
  RequireFinite(p.a3, "a3");
  RequirePositive(p.l1, "l1");
  RequirePositive(p.l2, "l2");
  if (!(p.a1 * p.a2 > p.a3 * p.a3)) {
    std::ostringstream s;
    s << "model fields 'a1', 'a2', 'a3' must satisfy a1 a2 > a3^2 (inertia matrix positive definite "
         "for every q2), got a1 a2 = "
      << p.a1 * p.a2 << " and a3^2 = " << p.a3 * p.a3;
    throw std::invalid_argument(s.str());
  }
}

ModelParams FromPhysical(const LinkParams& link1, const LinkParams& link2) {
  const LinkParams* links[2] = {&link1, &link2};
  const char* names[2][4] = {{"link1.m", "link1.L", "link1.Lc", "link1.I"},
                             {"link2.m", "link2.L", "link2.Lc", "link2.I"}};
  for (int k = 0; k < 2; ++k) {
    RequirePositive(links[k]->m, names[k][0]);
    RequirePositive(links[k]->l, names[k][1]);
    RequireFinite(links[k]->lc, names[k][2]);
    RequireFinite(links[k]->i, names[k][3]);
    if (links[k]->i < 0) throw std::invalid_argument(std::string("model field '") + names[k][3] + "' must be >= 0");
  }
  auto own = [](const LinkParams& l) {  // the link's inertia about its own joint
    return l.about == InertiaAbout::kJoint ? l.i : l.i + l.m * l.lc * l.lc;
  };
  ModelParams p;
  p.a1 = own(link1) + link2.m * link1.l * link1.l;
  p.a2 = own(link2);
  p.a3 = link2.m * link1.l * link2.lc;
  p.l1 = link1.l;
  p.l2 = link2.l;
  ValidateModel(p);
  return p;
}

PendubotModel::PendubotModel(const ModelParams& p) : p_(p) { ValidateModel(p_); }

Tip PendubotModel::ForwardKinematics(double q1, double q2) const {
  return {p_.l1 * std::sin(q1) + p_.l2 * std::sin(q1 + q2), p_.l1 * std::cos(q1) + p_.l2 * std::cos(q1 + q2)};
}

std::array<Angles, 2> PendubotModel::InverseKinematics(Tip tip) const {
  const double r2 = tip.x * tip.x + tip.y * tip.y;
  const double c2 = (r2 - p_.l1 * p_.l1 - p_.l2 * p_.l2) / (2 * p_.l1 * p_.l2);
  if (!std::isfinite(c2) || c2 > 1 + 1e-12 || c2 < -1 - 1e-12) {
    std::ostringstream s;
    s << "tip (" << tip.x << ", " << tip.y << ") is unreachable: its distance " << std::sqrt(r2)
      << " m from joint 1 must lie in [" << std::abs(p_.l1 - p_.l2) << ", " << p_.l1 + p_.l2 << "] m";
    throw std::invalid_argument(s.str());
  }
  const double q2 = std::acos(std::clamp(c2, -1.0, 1.0));
  std::array<Angles, 2> out;
  for (int k = 0; k < 2; ++k) {
    const double q2k = k == 0 ? q2 : -q2;
    // x = sin(q1) (L1 + L2 c2) + cos(q1) L2 s2, y = cos(q1) (L1 + L2 c2) - sin(q1) L2 s2.
    const double alpha = p_.l1 + p_.l2 * std::cos(q2k), beta = p_.l2 * std::sin(q2k);
    out[k] = {std::atan2(tip.x, tip.y) - std::atan2(beta, alpha), q2k};
    out[k].q1 = std::remainder(out[k].q1, 2 * M_PI);
  }
  return out;
}

}  // namespace pendubench
