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

bool ChainParams::IsPassive(int joint) const {
  return std::find(passive.begin(), passive.end(), joint) != passive.end();
}

std::vector<int> ChainParams::active() const {
  std::vector<int> a;
  for (int j = 1; j <= links; ++j)
    if (!IsPassive(j)) a.push_back(j);
  return a;
}

ChainParams ChainFromLinks(const std::vector<LinkParams>& links, std::vector<int> passive) {
  const int n = static_cast<int>(links.size());
  if (n < 2 || n > kMaxLinks) {
    std::ostringstream s;
    s << "model field 'links' must list 2 to " << kMaxLinks << " links, got " << n;
    throw std::invalid_argument(s.str());
  }
  std::vector<double> own(n);  // each link's inertia about its centre of mass
  for (int k = 0; k < n; ++k) {
    const std::string at = "links[" + std::to_string(k) + "].";
    const LinkParams& l = links[k];
    RequirePositive(l.m, (at + "m").c_str());
    RequirePositive(l.l, (at + "L").c_str());
    RequireFinite(l.lc, (at + "Lc").c_str());
    RequireFinite(l.i, (at + "I").c_str());
    if (l.i < 0) throw std::invalid_argument("model field '" + at + "I' must be >= 0");
    own[k] = l.about == InertiaAbout::kJoint ? l.i - l.m * l.lc * l.lc : l.i;
    if (own[k] < -1e-12 * std::max(1.0, l.i)) {
      std::ostringstream s;
      s << "model field '" << at << "I' about the joint must be at least m Lc^2 = " << l.m * l.lc * l.lc
        << " (the inertia about the centre of mass cannot be negative), got " << l.i;
      throw std::invalid_argument(s.str());
    }
    own[k] = std::max(0.0, own[k]);
    // M is positive definite for every q iff no link can turn without moving mass: each needs
    // inertia about its centre of mass or a centre of mass off its joint.
    if (own[k] <= 0 && l.lc == 0)
      throw std::invalid_argument("model field '" + at + "I': link " + std::to_string(k + 1) +
                                  " has no inertia about its centre of mass and Lc = 0, so the mass matrix is "
                                  "singular (not positive definite); give I > 0 or Lc != 0");
  }
  std::sort(passive.begin(), passive.end());
  for (size_t i = 0; i < passive.size(); ++i) {
    if (passive[i] < 1 || passive[i] > n)
      throw std::invalid_argument("model field 'passive' names joint " + std::to_string(passive[i]) +
                                  ", which does not exist; joints are numbered 1.." + std::to_string(n));
    if (i > 0 && passive[i] == passive[i - 1])
      throw std::invalid_argument("model field 'passive' names joint " + std::to_string(passive[i]) + " twice");
  }
  if (passive.empty()) throw std::invalid_argument("model field 'passive' must name at least one joint (1-based)");
  if (static_cast<int>(passive.size()) == n)
    throw std::invalid_argument("model field 'passive' names every joint; at least one must be active");
  ChainParams p;
  p.links = n;
  p.passive = std::move(passive);
  for (int k = 0; k < n; ++k) {
    double outboard = 0;  // m_{k+1} + ... + m_n
    for (int l = k + 1; l < n; ++l) outboard += links[l].m;
    p.length_m[k] = links[k].l;
    p.mu[k][k] = own[k] + links[k].m * links[k].lc * links[k].lc + links[k].l * links[k].l * outboard;
    for (int i = 0; i < k; ++i)
      p.mu[i][k] = p.mu[k][i] = links[i].l * (links[k].m * links[k].lc + links[k].l * outboard);
  }
  return p;
}

ChainParams ChainFromLumped(const ModelParams& m) {
  ValidateModel(m);
  ChainParams p;
  p.links = 2;
  p.mu[0][0] = m.a1;
  p.mu[1][1] = m.a2;
  p.mu[0][1] = p.mu[1][0] = m.a3;
  p.length_m[0] = m.l1;
  p.length_m[1] = m.l2;
  p.passive = {2};
  return p;
}

ModelParams LumpedFromChain(const ChainParams& p) {
  if (p.links != 2)
    throw std::invalid_argument("LumpedFromChain: the lumped (a1, a2, a3) form is for two links, got " +
                                std::to_string(p.links));
  return {p.mu[0][0], p.mu[1][1], p.mu[1][0], p.length_m[0], p.length_m[1]};
}

double PassiveFirstReachableQ1(const ChainParams& p, double q1_start, double q2_start, double q2_end, double* slope) {
  if (p.links != 2 || p.passive != std::vector<int>{1})
    throw std::invalid_argument("PassiveFirstReachableQ1: needs two links with joint 1 passive");
  const double a1 = p.mu[0][0], a2 = p.mu[1][1], a3 = p.mu[1][0];
  const auto g = [&](double q2) { return (a2 + a3 * std::cos(q2)) / (a1 + a2 + 2 * a3 * std::cos(q2)); };
  constexpr int kIntervals = 4096;  // even
  const double h = (q2_end - q2_start) / kIntervals;
  double sum = g(q2_start) + g(q2_end);
  for (int k = 1; k < kIntervals; ++k) sum += (k % 2 ? 4.0 : 2.0) * g(q2_start + k * h);
  if (slope) *slope = -g(q2_end);
  return q1_start - sum * h / 3;
}

std::array<Angles, 2> TwoLinkInverseKinematics(const ChainParams& p, Tip tip) {
  return PendubotModel(LumpedFromChain(p)).InverseKinematics(tip);
}

}  // namespace pendubench
