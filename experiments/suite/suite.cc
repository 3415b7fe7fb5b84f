#include "experiments/suite/suite.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/format.h"
#include "core/objective.h"
#include "core/problem.h"
#include "core/toml_view.h"
#include "experiments/io/files.h"
#include "optimizers/optimizer.h"

namespace pendubench {
namespace {

const char kIdCharset[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.";
const char kIdText[] = "letters, digits, '_', '-' or '.'";

std::string Id(const TomlView& v, std::string_view k) { return v.Id(k, kIdCharset, kIdText); }
std::string Choice(const TomlView& v, std::string_view k, const std::vector<std::string>& choices,
                   const std::string& fallback) {
  return v.OptChoice(k, choices).value_or(fallback);
}
using Range = std::pair<double, double>;
std::optional<Range> OptRange(const TomlView& v, std::string_view k) {
  return v.OptInterval(k, NumberRule::Finite(), /*allow_equal=*/true);
}

std::string OptionText(const toml::node& n) {
  if (n.is_string()) return std::string(n.as_string()->get());
  if (n.is_integer()) return std::to_string(n.as_integer()->get());
  if (n.is_floating_point()) return FormatNumber(n.as_floating_point()->get());
  if (n.is_boolean()) return n.as_boolean()->get() ? "true" : "false";
  return {};
}

double Draw(std::mt19937_64& rng, const Range& r) { return r.first + Uniform01(rng()) * (r.second - r.first); }

// Instances of one [[generators]] entry.
std::string FileSha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buf;
  buf << in.rdbuf();
  return Sha256Hex(buf.str());
}

// kind = "random_arm": arms drawn link by link, each instance a case of its own, parsed from the
// table a user's case file would hold (ParseCase), so it is validated as one.
std::vector<SuiteInstance> GenerateArms(const TomlView& g) {
  g.AllowOnly({"kind", "name", "instances", "seed", "group", "repetitions", "links", "mass", "length", "com", "inertia",
               "passive", "start", "move", "controller", "fitness", "integrator"});
  const std::string name = Id(g, "name");
  const int n = static_cast<int>(g.OptInteger("instances", 1, 100000).value_or(0));
  if (n == 0) g.Fail("instances", "missing; required: an integer >= 1");
  const uint64_t seed = static_cast<uint64_t>(g.OptInteger("seed", 0, INT64_MAX).value_or(1));
  const std::string group = g.OptString("group").value_or(name);
  std::pair<long, long> links{2, 6};
  if (const toml::node* l = g.Get("links")) {
    const toml::array* a = l->as_array();
    if (!a || a->size() != 2 || !a->get(0)->is_integer() || !a->get(1)->is_integer())
      g.Fail("links", "must be [least, most], integers with 2 <= least <= most <= " + std::to_string(kMaxLinks));
    links = {a->get(0)->as_integer()->get(), a->get(1)->as_integer()->get()};
    if (links.first < 2 || links.first > links.second || links.second > kMaxLinks)
      g.Fail("links", "must be [least, most], integers with 2 <= least <= most <= " + std::to_string(kMaxLinks));
  }
  const auto positive = [&](const char* k, Range fallback) {
    const Range r = OptRange(g, k).value_or(fallback);
    if (!(r.first > 0)) g.Fail(k, "must be [lo, hi] with 0 < lo <= hi");
    return r;
  };
  const Range mass = positive("mass", {0.3, 2.0}), length = positive("length", {0.4, 1.2});
  const Range com = positive("com", {0.3, 0.7}), inertia = positive("inertia", {0.04, 0.12});
  if (com.second > 1) g.Fail("com", "must lie in (0, 1]: the centre of mass as a fraction of the link's length");
  const std::string passive = Choice(g, "passive", {"one", "first", "last"}, "one");
  const Range start = OptRange(g, "start").value_or(Range{-0.5, 0.5});
  const Range move = OptRange(g, "move").value_or(Range{-0.6, 0.6});
  std::mt19937_64 rng(HashStrings({"generator", name, std::to_string(seed)}));
  std::vector<SuiteInstance> out;
  for (int k = 1; k <= n; ++k) {
    const int count =
        static_cast<int>(links.first + static_cast<long>(Uniform01(rng()) * (links.second - links.first + 1)));
    toml::array arm;
    std::vector<LinkParams> drawn;
    for (int j = 0; j < count; ++j) {
      LinkParams p;
      p.m = Draw(rng, mass);
      p.l = Draw(rng, length);
      p.lc = Draw(rng, com) * p.l;
      p.i = Draw(rng, inertia) * p.m * p.l * p.l;
      p.about = InertiaAbout::kCentreOfMass;
      drawn.push_back(p);
      arm.push_back(toml::table{{"m", p.m}, {"L", p.l}, {"Lc", p.lc}, {"I", p.i}, {"inertia_about", "com"}});
    }
    const int u = std::min(count, 1 + static_cast<int>(Uniform01(rng()) * count));
    const int pj = passive == "first" ? 1 : passive == "last" ? count : u;
    std::vector<double> q0(count), qd(count);
    for (int j = 0; j < count; ++j) {
      q0[j] = Draw(rng, start);
      qd[j] = q0[j] + Draw(rng, move);
    }
    if (count == 2 && pj == 1) {  // q1 follows q2 (UnreachableTarget): draw only reachable targets
      ChainParams chain = ChainFromLinks(drawn, {1});
      qd[0] = PassiveFirstReachableQ1(chain, q0[0], q0[1], qd[1]);
    }
    toml::array q0a, qda;
    for (int j = 0; j < count; ++j) {
      q0a.push_back(q0[j]);
      qda.push_back(qd[j]);
    }
    const std::string case_name = name + "#" + std::to_string(k);
    toml::table t{{"name", name},
                  {"title", std::to_string(count) + " links, joint " + std::to_string(pj) + " passive (random arm)"},
                  {"model", toml::table{{"passive", toml::array{pj}}, {"links", std::move(arm)}}},
                  {"start", toml::table{{"q", std::move(q0a)}}},
                  {"target", toml::table{{"q", std::move(qda)}}}};
    for (const char* section : {"controller", "fitness", "integrator"})
      if (const toml::node* v = g.Get(section)) {
        if (!v->is_table()) g.Fail(section, "must be a table, as in a case file");
        t.insert(section, *v->as_table());
      }
    std::string key = g.Key("");
    if (!key.empty() && key.back() == '.') key.pop_back();
    Case c;
    try {
      c = ParseCase(t, g.source(), key);
    } catch (const CaseError& e) {
      throw std::invalid_argument(std::string(e.what()) + " (in the generator's instance " + case_name + ")");
    }
    c.name = case_name;
    c.notes.push_back("ours: a random arm of the suite's random_arm generator '" + name + "', seed " +
                      std::to_string(seed) + ", instance " + std::to_string(k));
    SuiteInstance s{group, name, k, std::move(c), std::nullopt};
    s.arm_links = std::move(drawn);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<SuiteInstance> Generate(const TomlView& g, const std::vector<SuiteInstance>& listed,
                                    const std::string& suite_dir, std::map<std::string, std::string>* case_files) {
  const std::string kind = Choice(g, "kind", {"random_target", "random_start", "model_variation", "random_arm"}, "");
  if (kind.empty()) g.Fail("kind", "missing; allowed: random_target, random_start, model_variation, random_arm");
  if (kind == "random_arm") return GenerateArms(g);
  std::vector<std::string> allowed = {"kind", "name", "base", "instances", "seed", "group", "repetitions"};
  if (kind == "random_target") allowed.insert(allowed.end(), {"target", "q1", "q2", "radius", "direction", "elbow"});
  if (kind == "random_start") allowed.insert(allowed.end(), {"q1", "q2"});
  if (kind == "model_variation") allowed.insert(allowed.end(), {"relative"});
  g.AllowOnly(allowed);
  const std::string name = Id(g, "name");
  const auto base_name = g.OptString("base");
  if (!base_name) g.Fail("base", "missing; required: the name of a listed case or a case file");
  Case base;
  bool found = false;
  for (const SuiteInstance& s : listed)
    if (s.problem_case.name == *base_name) base = s.problem_case, found = true;
  if (!found) {
    const std::filesystem::path p = std::filesystem::path(suite_dir) / *base_name;
    if (!std::filesystem::is_regular_file(p))
      g.Fail("base", "\"" + *base_name + "\" is neither a listed case's name nor a case file (relative to the suite)");
    try {
      base = LoadCase(p.string());
      (*case_files)[*base_name] = FileSha256(p.string());  // keyed as written: cwd-independent
    } catch (const std::invalid_argument& e) {
      g.Fail("base", e.what());
    }
  }
  const int n = static_cast<int>(g.OptInteger("instances", 1, 100000).value_or(0));
  if (n == 0) g.Fail("instances", "missing; required: an integer >= 1");
  const uint64_t seed = static_cast<uint64_t>(g.OptInteger("seed", 0, INT64_MAX).value_or(1));
  const std::string group = g.OptString("group").value_or(name);
  std::mt19937_64 rng(HashStrings({"generator", name, std::to_string(seed)}));
  const double pi = M_PI;
  const int links = base.links();
  // q1's range for joint 1 and q2's for joints 2..n.
  auto draw_angles = [&](const Range& q1, const Range& q2, std::vector<double>* q) {
    for (size_t j = 0; j < q->size(); ++j) (*q)[j] = Draw(rng, j == 0 ? q1 : q2);
  };

  std::vector<SuiteInstance> out;
  if (kind == "random_target") {
    const std::string target = Choice(g, "target", {"angles", "tip"}, "angles");
    if (target == "angles") {
      for (const char* k : {"radius", "direction", "elbow"})
        if (g.Has(k)) g.Fail(k, "only allowed with target = \"tip\"");
    } else {
      if (links != 2)
        g.Fail("target", "\"tip\" needs a two-link base (a tip position leaves " + std::to_string(links - 2) +
                             " of \"" + *base_name + "\"'s " + std::to_string(links) +
                             " angles free); allowed here: \"angles\"");
      for (const char* k : {"q1", "q2"})
        if (g.Has(k)) g.Fail(k, "only allowed with target = \"angles\" (or kind = \"random_start\")");
    }
    const auto q1 = OptRange(g, "q1").value_or(Range{-pi, pi});
    const auto q2 = OptRange(g, "q2").value_or(Range{-pi, pi});
    const double l1 = base.model.length_m[0], l2 = base.model.length_m[1];
    const double r_min = std::abs(l1 - l2), r_max = l1 + l2;
    const auto radius =
        target == "tip"
            ? OptRange(g, "radius").value_or(Range{r_min + 0.05 * (r_max - r_min), r_max - 0.05 * (r_max - r_min)})
            : Range{r_min, r_max};
    if (radius.first < r_min || radius.second > r_max)
      g.Fail("radius", "must lie inside the reachable annulus [" + FormatNumber(r_min) + ", " + FormatNumber(r_max) +
                           "] m of the base model");
    const auto direction = OptRange(g, "direction").value_or(Range{-pi, pi});
    const std::string elbow = Choice(g, "elbow", {"positive", "negative", "random"}, "random");
    for (int k = 1; k <= n; ++k) {
      Case c = base;
      if (target == "angles") {
        draw_angles(q1, q2, &c.target_q);
        // Two links with joint 1 passive reach one q1 per q2 from rest (UnreachableTarget): draw q2 only.
        if (links == 2 && c.model.passive == std::vector<int>{1} && c.start_dq == std::vector<double>{0, 0})
          c.target_q[0] = PassiveFirstReachableQ1(c.model, c.start_q[0], c.start_q[1], c.target_q[1]);
      } else {
        const double r = Draw(rng, radius), a = Draw(rng, direction);
        const double u = Uniform01(rng());
        const auto branches = TwoLinkInverseKinematics(base.model, Tip{r * std::sin(a), r * std::cos(a)});
        const int b = elbow == "positive" ? 0 : elbow == "negative" ? 1 : (u < 0.5 ? 0 : 1);
        c.target_q = {branches[b].q1, branches[b].q2};
      }
      out.push_back({group, name, k, std::move(c), std::nullopt});
    }
  } else if (kind == "random_start") {
    const auto q1 = OptRange(g, "q1").value_or(Range{-pi, pi});
    const auto q2 = OptRange(g, "q2").value_or(Range{-pi, pi});
    for (int k = 1; k <= n; ++k) {
      Case c = base;
      draw_angles(q1, q2, &c.start_q);
      c.start_dq.assign(c.start_dq.size(), 0.0);
      out.push_back({group, name, k, std::move(c), std::nullopt});
    }
  } else {
    // The lumped coefficients (a1, a2, a3) = (mu_11, mu_22, mu_21) of a two-link arm; a longer chain's
    // coefficients come from its links' data, which a relative variation of mu would not respect.
    if (links != 2)
      g.Fail("kind", "\"model_variation\" varies the lumped (a1, a2, a3) of a two-link base; \"" + *base_name +
                         "\" has " + std::to_string(links) + " links (allowed: random_target, random_start)");
    const double rel =
        g.OptNumber("relative", {"a number in (0, 1)", [](double v) { return v > 0 && v < 1; }}).value_or(0.1);
    const ModelParams a = LumpedFromChain(base.model);
    for (int k = 1; k <= n; ++k) {
      Case c = base;
      bool ok = false;
      ModelParams v = a;
      for (int attempt = 0; attempt < 1000 && !ok; ++attempt) {
        v.a1 = a.a1 * (1 + rel * (2 * Uniform01(rng()) - 1));
        v.a2 = a.a2 * (1 + rel * (2 * Uniform01(rng()) - 1));
        v.a3 = a.a3 * (1 + rel * (2 * Uniform01(rng()) - 1));
        ok = v.a2 > 0 && v.a1 * v.a2 > v.a3 * v.a3;
      }
      if (!ok) g.Fail("relative", "no variation with a1 a2 > a3^2 found in 1000 draws; use a smaller value");
      c.model.mu[0][0] = v.a1;
      c.model.mu[1][1] = v.a2;
      c.model.mu[0][1] = c.model.mu[1][0] = v.a3;
      out.push_back({group, name, k, std::move(c), std::nullopt});
    }
  }
  for (SuiteInstance& s : out) {
    if (const std::string why = UnreachableTarget(s.problem_case); !why.empty())
      g.Fail(kind == "random_target" ? "target" : "kind", "instance " + std::to_string(s.instance) + ": " + why);
    s.problem_case.name = name + "#" + std::to_string(s.instance);
    s.problem_case.source = base.source + " (" + kind + " " + name + "#" + std::to_string(s.instance) + ")";
    s.problem_case.notes.push_back("ours: generated by the suite's " + kind + " generator '" + name + "', seed " +
                                   std::to_string(seed) + ", instance " + std::to_string(s.instance));
  }
  return out;
}

}  // namespace

std::string Sha256Hex(const std::string& bytes) {
  static const uint32_t k[64] = {
      0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
      0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
      0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
      0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
      0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
      0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
      0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
      0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
  uint32_t h[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::string m = bytes;
  const uint64_t bits = static_cast<uint64_t>(bytes.size()) * 8;
  m.push_back(static_cast<char>(0x80));
  while (m.size() % 64 != 56) m.push_back(0);
  for (int i = 7; i >= 0; --i) m.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
  auto rotr = [](uint32_t x, int n) { return (x >> n) | (x << (32 - n)); };
  for (size_t off = 0; off < m.size(); off += 64) {
    uint32_t w[64];
    for (int i = 0; i < 16; ++i)
      w[i] = (uint32_t(uint8_t(m[off + 4 * i])) << 24) | (uint32_t(uint8_t(m[off + 4 * i + 1])) << 16) |
             (uint32_t(uint8_t(m[off + 4 * i + 2])) << 8) | uint32_t(uint8_t(m[off + 4 * i + 3]));
    for (int i = 16; i < 64; ++i) {
      const uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], hh = h[7];
    for (int i = 0; i < 64; ++i) {
      const uint32_t t1 = hh + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + k[i] + w[i];
      const uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      hh = g, g = f, f = e, e = d + t1, d = c, c = b, b = a, a = t1 + t2;
    }
    h[0] += a, h[1] += b, h[2] += c, h[3] += d, h[4] += e, h[5] += f, h[6] += g, h[7] += hh;
  }
  char out[65];
  for (int i = 0; i < 8; ++i) std::snprintf(out + 8 * i, 9, "%08x", h[i]);
  return std::string(out, 64);
}

namespace {

// Set-up errors of the run contract, found before any run: every variant's CheckSetup on every
// instance's problem with the suite's budget (e.g. multiple shooting on a grid with too few steps).
// An automatic fidelity is checked at its base rung, the fewest steps it can take: loading a suite
// does not calibrate (core/fidelity.h), its runs do.
void CheckSetups(const Suite& s, const TomlView& root) {
  for (const SuiteInstance& inst : s.instances) {
    FidelityChoice base;
    base.steps = inst.problem_case.integrator.resolved_steps();
    base.automatic = inst.problem_case.integrator.steps == 0;
    const SteeringProblem problem(inst.problem_case, BestSimdPath(), base);
    for (size_t i = 0; i < s.variants.size(); ++i) {
      if (!s.variants[i].RunsOn(inst)) continue;
      const Budget budget{s.MaxCost(s.variants[i], static_cast<int>(problem.bounds().lower.size())), s.max_wall_s, 0};
      try {
        MakeOptimizer(s.variants[i].optimizer, s.variants[i].options)->CheckSetup(problem, budget);
      } catch (const std::invalid_argument& e) {
        root.Fail("optimizers",
                  "'" + s.variants[i].label + "' cannot run on '" + inst.problem_case.name + "': " + e.what());
      }
    }
  }
}

}  // namespace

bool OptimizerVariant::RunsOn(const SuiteInstance& instance) const {
  return cases.empty() || std::find(cases.begin(), cases.end(), instance.family) != cases.end();
}

Suite LoadSuite(const std::string& path) {
  std::string bytes;
  const toml::table table = ParseTomlFile(path, "suite", &bytes);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const TomlView root(table, "", path);
  root.AllowOnly({"name", "description", "repetitions", "seeds", "threads", "output", "eps0", "budget", "statistics",
                  "cases", "generators", "optimizers"});
  Suite s;
  s.path = path;
  s.sha256 = Sha256Hex(bytes);
  s.name = Id(root, "name");
  s.description = root.OptString("description").value_or("");
  s.repetitions = static_cast<int>(root.OptInteger("repetitions", 1, 1000000).value_or(1));
  s.numbered_seeds = Choice(root, "seeds", {"hashed", "numbered"}, "hashed") == "numbered";
  s.threads = static_cast<int>(root.OptInteger("threads", 1, 1024).value_or(1));
  s.output = root.OptString("output").value_or("results/" + s.name);
  if (s.output.empty()) root.Fail("output", "must be a non-empty folder path");
  s.eps0 = root.OptNumber("eps0", NumberRule::Positive());

  const auto budget = root.OptTable("budget");
  if (!budget) root.Fail("budget", "missing; required: [budget] with max_cost (rollouts) and/or max_wall_s");
  budget->AllowOnly({"max_cost", "max_cost_per_parameter", "max_wall_s"});
  s.max_cost = budget->OptInteger("max_cost", 0, INT64_MAX).value_or(0);
  s.max_cost_per_parameter = budget->OptInteger("max_cost_per_parameter", 0, INT64_MAX / 1000).value_or(0);
  if (s.max_cost > 0 && s.max_cost_per_parameter > 0)
    budget->Fail("max_cost_per_parameter", "give max_cost or max_cost_per_parameter, not both");
  s.max_wall_s = budget
                     ->OptNumber("max_wall_s", {"a finite number >= 0 (seconds; 0: none)",
                                                [](double v) { return std::isfinite(v) && v >= 0; }})
                     .value_or(0);
  if (s.max_cost == 0 && s.max_cost_per_parameter == 0 && s.max_wall_s == 0)
    budget->Fail("max_cost",
                 "give max_cost > 0 (or max_cost_per_parameter > 0) and/or max_wall_s > 0 (a run must stop)");

  // Cases, then generators (which may name a listed case as their base).
  std::set<std::string> names;
  for (const TomlView& c : root.Tables("cases")) {
    c.AllowOnly({"file", "inline", "group"});
    Case loaded;
    if (c.Has("file") == c.Has("inline")) c.Fail("file", "give exactly one of file = \"...\" and inline = { ... }");
    try {
      if (c.Has("file")) {
        const std::string file = (std::filesystem::path(dir) / *c.OptString("file")).string();
        loaded = LoadCase(file);
        s.case_files[*c.OptString("file")] = FileSha256(file);
      } else {
        const toml::table* t = c.Get("inline")->as_table();
        if (!t) c.Fail("inline", "must be a table (a case, as in a case file)");
        loaded = ParseCase(*t, path, c.Key("inline"));
      }
    } catch (const CaseError& e) {
      if (c.Has("inline")) throw std::invalid_argument(e.what());
      c.Fail("file", e.what());
    }
    if (!names.insert(loaded.name).second)
      c.Fail("file", "case name \"" + loaded.name + "\" appears twice in the suite");
    const std::string group = c.OptString("group").value_or(loaded.name);
    const std::string family = loaded.name;
    s.instances.push_back({group, family, 0, std::move(loaded), std::nullopt});
  }
  const std::vector<SuiteInstance> listed = s.instances;
  for (const TomlView& g : root.Tables("generators")) {
    const auto repetitions = g.OptInteger("repetitions", 1, 1000000);
    for (SuiteInstance& inst : Generate(g, listed, dir, &s.case_files)) {
      if (repetitions) inst.repetitions = static_cast<int>(*repetitions);
      if (!names.insert(inst.problem_case.name).second)
        g.Fail("name", "instance name \"" + inst.problem_case.name + "\" appears twice in the suite");
      s.instances.push_back(std::move(inst));
    }
  }
  if (s.instances.empty()) root.Fail("cases", "the suite has no case: give [[cases]] and/or [[generators]]");
  if (s.eps0)
    for (SuiteInstance& inst : s.instances) inst.problem_case.eps0 = *s.eps0;

  std::set<std::string> labels;
  for (const TomlView& o : root.Tables("optimizers")) {
    o.AllowOnly({"label", "name", "options", "start", "repetitions", "max_cost", "cases", "polish"});
    OptimizerVariant v;
    v.optimizer = o.OptString("name").value_or("");
    if (v.optimizer.empty()) o.Fail("name", "missing; required: a registered optimizer (see `pendubench optimizers`)");
    v.label = o.Has("label") ? Id(o, "label") : v.optimizer;
    if (!labels.insert(v.label).second) o.Fail("label", "\"" + v.label + "\" appears twice; labels must be unique");
    // Every method that takes a start gets the run's seeded uniform point (DrawUniformStart), as
    // `solve --seed` does; "random" is the one value, accepted so that older suite files load.
    Choice(o, "start", {"random"}, "random");
    if (const auto r = o.OptInteger("repetitions", 1, 1000000)) v.repetitions = static_cast<int>(*r);
    if (const auto m = o.OptInteger("max_cost", 1, INT64_MAX)) v.max_cost = static_cast<long>(*m);
    if (o.Has("polish")) {
      const toml::node* n = o.Get("polish");
      if (!n->is_boolean()) o.Fail("polish", "must be true or false (the reference polish, core/polish.h)");
      v.polish = n->as_boolean()->get();
    }
    if (const toml::node* n = o.Get("cases")) {
      const toml::array* a = n->as_array();
      std::set<std::string> families;
      for (const SuiteInstance& inst : s.instances) families.insert(inst.family);
      const std::string allowed = "a non-empty array of the suite's case and generator names (" +
                                  Join(std::vector<std::string>(families.begin(), families.end())) + ")";
      if (!a || a->empty()) o.Fail("cases", "must be " + allowed);
      for (size_t i = 0; i < a->size(); ++i) {
        const auto name = a->get(i)->value<std::string>();
        if (!name || !families.count(*name))
          o.Fail("cases", "element " + std::to_string(i) + " is not one of the suite's names; allowed: " + allowed);
        v.cases.push_back(*name);
      }
    }
    if (const auto opts = o.OptTable("options")) {
      for (const auto& [key, node] : opts->raw()) {
        const std::string text = OptionText(node);
        if (text.empty() && !node.is_string())
          opts->Fail(std::string(key.str()), "must be a string, number or boolean");
        v.options[std::string(key.str())] = text;
      }
    }
    try {
      v.serial_only = FindOptimizer(v.optimizer).serial_only;
      v.seed_independent = FindOptimizer(v.optimizer).seed_independent;
    } catch (const OptionError& e) {
      o.Fail("name", e.what());
    }
    try {
      MakeOptimizer(v.optimizer, v.options);
    } catch (const std::invalid_argument& e) {
      o.Fail("options", e.what());
    }
    s.variants.push_back(std::move(v));
  }
  if (s.variants.empty()) root.Fail("optimizers", "the suite has no optimizer: give [[optimizers]] entries");
  long long runs = 0;  // at most 1e5 instances x 1e6 repetitions per variant: no overflow
  for (const OptimizerVariant& v : s.variants)
    for (const SuiteInstance& inst : s.instances)
      if (v.RunsOn(inst)) runs += s.RepetitionsOf(v, inst);
  if (runs > kMaxSuiteRuns)
    root.Fail("repetitions", "the suite expands to " + std::to_string(runs) + " runs (" +
                                 std::to_string(s.instances.size()) + " instances, " +
                                 std::to_string(s.variants.size()) + " optimizers, " + std::to_string(s.repetitions) +
                                 " repetitions); allowed: at most " + std::to_string(kMaxSuiteRuns));
  CheckSetups(s, root);

  double eps_min = 1e300;
  for (const SuiteInstance& inst : s.instances) eps_min = std::min(eps_min, inst.problem_case.eps0);
  const auto st = root.OptTable("statistics");
  if (st) {
    st->AllowOnly({"targets", "bootstrap"});
    s.bootstrap = static_cast<int>(st->OptInteger("bootstrap", 1000, 10000000).value_or(1000));
    if (const toml::node* n = st->Get("targets")) {
      const toml::array* a = n->as_array();
      if (!a || a->empty()) st->Fail("targets", "must be a non-empty array of numbers > 0, strictly decreasing");
      for (size_t i = 0; i < a->size(); ++i) {
        const auto v = a->get(i)->value<double>();
        if (!v || !std::isfinite(*v) || *v <= 0 || (!s.targets.empty() && *v >= s.targets.back()))
          st->Fail("targets", "must be a non-empty array of numbers > 0, strictly decreasing; element " +
                                  std::to_string(i) + " is not");
        s.targets.push_back(*v);
      }
    }
  }
  if (s.targets.empty()) {  // one per decade from 1e2 down to the smallest eps0
    for (int e = 2; std::pow(10.0, e) > eps_min * (1 + 1e-9); --e) s.targets.push_back(std::pow(10.0, e));
    s.targets.push_back(eps_min);
  }
  s.file_variants = static_cast<int>(s.variants.size());
  return s;
}

}  // namespace pendubench
