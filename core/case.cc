// Case files: TOML, validated once at load time so that nothing downstream has to second-guess a
// Case. Every error names the file and the dotted key, says what is wrong and what is allowed.
//
// Schema (experiments/cases/README.md has the same list with examples). Integers are accepted
// wherever a number is expected; a number is never accepted where an integer is expected. Unknown
// keys are errors at every level. Defaults marked "ours" are assumptions of this project, not the
// paper's.
//
//   name         string, required. Short id: letters, digits, '_' or '-'.
//   title        string, default "". One line for reports.
//   notes        array of strings, default []. Each starts with "ours:" or "paper:" so that every
//                assumption is labelled by who made it.
//   [model]      required. Exactly one of three forms:
//     a          [a1, a2, a3] kg m^2 (eq. 4), with
//     l1, l2     link lengths, m, > 0; required with `a` (used only by the kinematics).
//   or
//     [model.link1], [model.link2]   each with
//       m        kg, > 0
//       L        m, joint to joint, > 0
//       Lc       m, joint to centre of mass
//       I        kg m^2, >= 0
//       inertia_about  "com" | "joint", required: where I is taken about (Case A hinges on it).
//     The model must satisfy a2 > 0 and a1 a2 > a3^2 (M positive definite for every q2).
//   or
//     [[model.links]]  an n-link chain, n = 2..6, one table per link (base first) with m, L, Lc, I,
//                      inertia_about as above; with
//     passive    array of 1-based joint numbers (>= 1 passive, >= 1 active).
//   Every form loads into one representation, a chain (Case::model): the two-link forms are n = 2
//   with joint 2 passive. With n links start.q, start.dq and target.q take n angles, and the
//   controller has one series per active joint (names Aj_i, phij_i when there are several; the
//   first active joint's first phase fixed at 0 by default). disturbance and observer are for the
//   paper's arm only (two links, joint 2 passive); target.tip for two links only.
//   [start]      required.
//     q          [q1..qn] rad, required.
//     dq         [dq1..dqn] rad/s, default zeros.
//   [target]     required. Exactly one of
//     q          [q1d..qnd] rad, or (two links)
//     tip        [x, y] m, with
//     elbow      "up" (the branch with q2 >= 0) | "down" (q2 <= 0); required with `tip`.
//   [controller] default: the paper's layout with our bounds (ControllerLayout::Paper(4)).
//     harmonics  integer D in 1..kMaxHarmonics, default 4.
//     w          [lo, hi] rad/s, lo > 0, default [2, 10] (ours).
//     amplitude  [lo, hi] N m for every A_i, default [-10, 10] (ours).
//     phase      [lo, hi] rad for every phi_i, default [0, 2 pi].
//     fixed      inline table name = value for any of w, A1..AD, phi1..phiD, inside the w,
//                amplitude or phase bounds; default { phi1 = 0 }
//                (the paper). Given explicitly it replaces that default entirely: fixed = {}
//                frees phi1.
//     bounds     inline table name = [lo, hi]: per-parameter overrides of w/amplitude/phase for
//                free parameters.
//     phases     "bounded" (default) | "periodic" (ours): a phase enters u(t) only through sin, so
//                its box is artificial; each free phase's box [lo, hi] becomes [lo - p, hi + p] with
//                p = hi - lo, so a global method samples three windows (the same distribution modulo
//                the period when p = 2 pi) and a local method has a whole window of room on either side.
//     A free parameter's default starting point is the midpoint of its bounds.
//   [fitness]
//     beta       >= 0, one number for every joint or n numbers, default 0.001 each (eq. 19); for
//                two links also as beta1, beta2 (not with beta).
//     eps0       > 0, default 1e-10.
//   [integrator]
//     steps      integer in [0, 100000], fixed steps of the fast 8th-order scheme over [0, tf]; 0 or
//                absent: chosen by the project from the error against the reference (ChooseFidelity,
//                core/fidelity.h); set: an explicit override. steps x harmonics at most 200000 (memory).
//     rtol       0 < rtol <= 1e-12, default 1e-12 (the CVODES reference verifies results).
//     atol       > 0, default 1e-14.
//   [disturbance]
//     terms      array of tables, default []; d1(t) is their sum. Each term:
//       kind     "constant" | "step" | "sinusoid", required.
//       constant: value (N m, required), start (s, >= 0, default 0).
//       step:     value (N m, required), start (s, >= 0, required: the step time).
//       sinusoid: amplitude (N m, required), omega (rad/s, required), phase (rad, default 0),
//                 start (s, >= 0, default 0): amplitude sin(omega t + phase) for t >= start.
//   [observer]
//     gain       c > 0; absent: c = margin * a3 * max|q2'| over the nominal trajectory.
//     margin     > 1, default 2.0.
//     components 2 (default): both components of d_hat (eq. 21); 1: d_hat2 held at zero, as the
//                paper has it (d2 = 0), only d_hat1 estimated. Only d_hat1 enters the control.
//   [mismatch]   the paper's arm only: relative errors of the true model's a1, a2, a3 (each in
//                (-1, 1), default 0): the closed loop integrates the true arm, the controller and
//                the observer are the nominal one's.
//   [verification]
//     closed_loop  true | false (default): a run's verification (run contract, confirmed target
//                stop) is the CVODES closed loop at tf under the case's [disturbance], [observer] and
//                [mismatch] (by the verification pair), not the nominal reference; true
//                needs one of those sections.
//   [simulation]
//     horizon    s, > 0; absent: simulate to tf only. Goes to Case::horizon_s.
//   [paper]      what the paper printed; never used as an input to the optimisers.
//     solution   1 + 2 D numbers (w, A1..AD, phi1..phiD); must agree with the fixed parameters and
//                lie in the bounds of the free ones.
//     tf         s, > 0.
#include "core/case.h"

#include "core/format.h"

#include <cmath>
#include <functional>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

namespace pendubench {

double Disturbance::At(double t, double started_by_s) const {
  double d = 0;
  for (const DisturbanceTerm& term : terms) {
    if (started_by_s < term.start_s) continue;
    switch (term.kind) {
      case DisturbanceTerm::Kind::kConstant:
      case DisturbanceTerm::Kind::kStep: d += term.value; break;
      case DisturbanceTerm::Kind::kSinusoid:
        d += term.amplitude * std::sin(term.omega_rad_s * t + term.phase_rad);
        break;
    }
  }
  return d;
}

namespace {

const NumberRule kFinite = NumberRule::Finite();
const NumberRule kPositive = NumberRule::Positive();
const NumberRule kNonNegative = NumberRule::NonNegative();
std::string Describe(const toml::node& n) { return TomlView::Describe(n); }

// Runs `f`, turning the std::invalid_argument of the model and layout validators into a CaseError
// under `key`.
template <typename F>
auto Rethrow(const TomlView& t, const std::string& key, F&& f) {
  try {
    return f();
  } catch (const CaseError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    t.FailAt(key, e.what());
  }
}

// One link's physical data (the two-link [model.link1] / [model.link2] and each [[model.links]]).
LinkParams ParseLink(const TomlView& l) {
  l.AllowOnly({"m", "L", "Lc", "I", "inertia_about"});
  LinkParams link;
  link.m = l.Number("m", kPositive);
  link.l = l.Number("L", kPositive);
  link.lc = l.Number("Lc", kFinite);
  link.i = l.Number("I", kNonNegative);
  const auto about = l.OptChoice("inertia_about", {"com", "joint"});
  // Required: whether I is about the centre of mass or the joint changes a1 and a2 (Case A).
  if (!about) l.Fail("inertia_about", "missing; required: \"com\" (I about the centre of mass) or \"joint\"");
  link.about = *about == "joint" ? InertiaAbout::kJoint : InertiaAbout::kCentreOfMass;
  return link;
}

ModelParams ParseModel(const TomlView& root) {
  const TomlView m = root.RequiredTable("model", "either a = [a1, a2, a3], l1, l2 or [model.link1] and [model.link2]");
  m.AllowOnly({"a", "l1", "l2", "link1", "link2", "links", "passive"});
  if (m.Has("passive"))
    m.Fail("passive", "only allowed with [[model.links]] (the two-link forms have joint 2 passive)");
  const bool lumped = m.Has("a"), physical = m.Has("link1") || m.Has("link2");
  if (lumped && physical)
    m.FailAt(m.path(), "give either a = [a1, a2, a3] with l1, l2 or [model.link1] and [model.link2], not both");
  if (!lumped && !physical)
    m.FailAt(m.path(), "give either a = [a1, a2, a3] with l1, l2 or [model.link1] and [model.link2]; found neither");
  if (lumped) {
    ModelParams p;
    const auto a = m.Numbers("a", 3, "[a1, a2, a3] in kg m^2");
    p.a1 = a[0];
    p.a2 = a[1];
    p.a3 = a[2];
    // No default lengths: a silent 1 m would be an unlabelled assumption.
    p.l1 = m.Number("l1", kPositive);
    p.l2 = m.Number("l2", kPositive);
    Rethrow(m, m.path(), [&] { ValidateModel(p); });
    return p;
  }
  for (const char* k : {"l1", "l2"})
    if (m.Has(k)) m.Fail(k, "not allowed with [model.link1] and [model.link2]; the lengths are link1.L and link2.L");
  LinkParams links[2];
  const char* names[2] = {"link1", "link2"};
  for (int k = 0; k < 2; ++k) {
    const TomlView l = m.RequiredTable(names[k], "m, L, Lc, I and inertia_about (the physical form needs both links)");
    links[k] = ParseLink(l);
  }
  return Rethrow(m, m.path(), [&] { return FromPhysical(links[0], links[1]); });
}

ControllerLayout ParseController(const TomlView& root, const std::vector<int>& active = {1}) {
  const toml::table empty;
  const auto given = root.OptTable("controller");
  const TomlView c = given ? *given : TomlView(empty, root.Key("controller"), root.source());
  c.AllowOnly({"harmonics", "w", "amplitude", "phase", "fixed", "bounds", "phases"});
  const int d = static_cast<int>(
      c.OptInteger("harmonics", 1, kMaxHarmonics, "an integer from 1 to " + std::to_string(kMaxHarmonics)).value_or(4));

  auto interval = [&](std::string_view k, const NumberRule& lower, std::pair<double, double> fallback) {
    const toml::node* n = c.Get(k);
    return n ? c.IntervalAt(*n, c.Key(k), lower) : fallback;
  };
  const auto w = interval("w", kPositive, {2.0, 10.0});
  const auto amplitude = interval("amplitude", kFinite, {-10.0, 10.0});
  const auto phase = interval("phase", kFinite, {0.0, 2 * M_PI});

  std::vector<ParameterSpec> full;
  const std::vector<std::string> names = ControllerLayout::ParameterNames(d, active);
  for (size_t j = 0; j < names.size(); ++j) {
    const bool is_amplitude = j > 0 && ((j - 1) % (2 * d)) < static_cast<size_t>(d);
    const auto b = j == 0 ? w : is_amplitude ? amplitude : phase;
    full.push_back({names[j], true, 0, b.first, b.second});
  }
  auto find = [&](std::string_view name) -> ParameterSpec* {
    for (auto& p : full)
      if (p.name == name) return &p;
    return nullptr;
  };
  std::string names_allowed = "w, A1.." + std::string("A") + std::to_string(d) + ", phi1..phi" + std::to_string(d) +
                              " (harmonics = " + std::to_string(d) + ")";
  if (active.size() > 1) {
    names_allowed = "w";
    for (int j : active)
      names_allowed += ", A" + std::to_string(j) + "_1..A" + std::to_string(j) + "_" + std::to_string(d) + ", phi" +
                       std::to_string(j) + "_1..phi" + std::to_string(j) + "_" + std::to_string(d);
    names_allowed += " (harmonics = " + std::to_string(d) + ", active joints)";
  }

  // The paper fixes phi1 = 0; an explicit `fixed` replaces that default entirely.
  if (const auto fixed = c.OptTable("fixed")) {
    for (const auto& [k, v] : fixed->raw()) {
      ParameterSpec* p = find(k.str());
      if (!p) fixed->Fail(k.str(), "no such parameter; allowed: " + names_allowed);
      p->free = false;
      p->value = fixed->NumberAt(v, fixed->Key(k.str()), kFinite);
      // A fixed value obeys the same box as a free one: [controller] w, amplitude or phase.
      if (!(p->value >= p->lower && p->value <= p->upper))
        fixed->Fail(k.str(), "must lie in its bounds [" + FormatNumber(p->lower) + ", " + FormatNumber(p->upper) +
                                 "] (controller.w, amplitude or phase), got " + FormatNumber(p->value));
    }
  } else {
    ParameterSpec* phi1 = find(names[1 + d]);  // the first active joint's first phase
    phi1->free = false;
    phi1->value = 0.0;
    if (!(phi1->lower <= 0.0 && 0.0 <= phi1->upper))
      c.Fail("phase", "must contain 0, the default fixed " + phi1->name + " = 0 (the paper's), got [" +
                          FormatNumber(phi1->lower) + ", " + FormatNumber(phi1->upper) +
                          "]; or give controller.fixed explicitly");
  }
  if (const auto bounds = c.OptTable("bounds")) {
    for (const auto& [k, v] : bounds->raw()) {
      ParameterSpec* p = find(k.str());
      if (!p) bounds->Fail(k.str(), "no such parameter; allowed: " + names_allowed);
      if (!p->free) bounds->Fail(k.str(), "is fixed by controller.fixed; bounds apply only to free parameters");
      const auto b = bounds->IntervalAt(v, bounds->Key(k.str()), p->name == "w" ? kPositive : kFinite);
      p->lower = b.first;
      p->upper = b.second;
    }
  }
  if (c.OptChoice("phases", {"bounded", "periodic"}).value_or("bounded") == "periodic")
    for (size_t j = 1; j < full.size(); ++j) {
      const bool is_amplitude = ((j - 1) % (2 * d)) < static_cast<size_t>(d);
      ParameterSpec& p = full[j];
      if (is_amplitude || !p.free) continue;
      const double period = p.upper - p.lower;
      p.lower -= period;
      p.upper += period;
    }
  // A free parameter starts at the middle of its box (as ControllerLayout::Paper does).
  for (auto& p : full)
    if (p.free) p.value = 0.5 * (p.lower + p.upper);
  return Rethrow(c, c.path(), [&] { return ControllerLayout(std::move(full), active); });
}

Disturbance ParseDisturbance(const TomlView& root) {
  Disturbance dist;
  const auto t = root.OptTable("disturbance");
  if (!t) return dist;
  t->AllowOnly({"terms"});
  const toml::node* n = t->Get("terms");
  if (!n) return dist;
  const auto* terms = n->as_array();
  if (!terms) t->Fail("terms", "must be an array of tables { kind = ..., ... }, got " + Describe(*n));
  for (size_t i = 0; i < terms->size(); ++i) {
    const std::string key = t->Key("terms") + "[" + std::to_string(i) + "]";
    const toml::node& e = *terms->get(i);
    if (!e.is_table()) t->FailAt(key, "must be a table { kind = ..., ... }, got " + Describe(e));
    const TomlView term(*e.as_table(), key, root.source());
    const auto kind = term.OptChoice("kind", {"constant", "step", "sinusoid"});
    if (!kind) term.Fail("kind", "missing; required: \"constant\" | \"step\" | \"sinusoid\"");
    DisturbanceTerm d;
    if (*kind == "sinusoid") {
      term.AllowOnly({"kind", "amplitude", "omega", "phase", "start"});
      d.kind = DisturbanceTerm::Kind::kSinusoid;
      d.amplitude = term.Number("amplitude", kFinite);
      d.omega_rad_s = term.Number("omega", kFinite);
      d.phase_rad = term.Number("phase", kFinite, 0.0);
      d.start_s = term.Number("start", kNonNegative, 0.0);
    } else {
      term.AllowOnly({"kind", "value", "start"});
      d.value = term.Number("value", kFinite);
      if (*kind == "step") {
        d.kind = DisturbanceTerm::Kind::kStep;
        d.start_s = term.Number("start", kNonNegative);  // the step time: no default
      } else {
        d.kind = DisturbanceTerm::Kind::kConstant;
        d.start_s = term.Number("start", kNonNegative, 0.0);
      }
    }
    dist.terms.push_back(d);
  }
  return dist;
}

// ---- n-link chains: [[model.links]], model.passive, n-angle start and target ----

ChainParams ParseChainModel(const TomlView& root) {
  const TomlView m = root.RequiredTable("model", "[[model.links]] and passive");
  for (const char* k : {"a", "l1", "l2", "link1", "link2"})
    if (m.Has(k)) m.Fail(k, "not allowed with [[model.links]]; give every link as one [[model.links]] table");
  const toml::node* n = m.Get("links");
  const auto* arr = n->as_array();
  if (!arr || !arr->is_array_of_tables())
    m.Fail("links", "must be an array of tables ([[model.links]], one per link, base first), got " + Describe(*n));
  if (arr->size() < 2 || arr->size() > static_cast<size_t>(kMaxLinks))
    m.Fail("links", "must list 2 to " + std::to_string(kMaxLinks) + " links, got " + std::to_string(arr->size()));
  std::vector<LinkParams> links(arr->size());
  for (size_t k = 0; k < arr->size(); ++k) {
    const TomlView l(*arr->get(k)->as_table(), m.Key("links") + "[" + std::to_string(k) + "]", root.source());
    links[k] = ParseLink(l);
  }
  const toml::node* p = m.Get("passive");
  const std::string what = "an array of 1-based joint numbers from 1 to " + std::to_string(links.size()) +
                           " (at least one passive, at least one active)";
  if (!p) m.Fail("passive", "missing; required with [[model.links]]: " + what);
  const auto* pa = p->as_array();
  if (!pa) m.Fail("passive", "must be " + what + ", got " + Describe(*p));
  std::vector<int> passive;
  for (size_t i = 0; i < pa->size(); ++i) {
    const auto* v = pa->get(i)->as_integer();
    const std::string key = m.Key("passive") + "[" + std::to_string(i) + "]";
    if (!v) m.FailAt(key, "must be an integer joint number, got " + Describe(*pa->get(i)));
    if (v->get() < 1 || v->get() > static_cast<long long>(links.size()))
      m.FailAt(key, "joint " + std::to_string(v->get()) + " does not exist; joints are numbered 1.." +
                        std::to_string(links.size()));
    passive.push_back(static_cast<int>(v->get()));
  }
  return Rethrow(m, "model", [&] { return ChainFromLinks(links, passive); });
}

// start.q, start.dq and target.q with one angle per joint; for two links the target may be a tip
// position instead (inverse kinematics, one elbow branch). Sets c->start_q, start_dq, target_q.
void ParseStartTarget(const TomlView& root, Case* c) {
  const size_t n = c->model.links;
  const std::string q_shape = n == 2 ? "[q1, q2] in rad" : "[q1..q" + std::to_string(n) + "] in rad (one per joint)";
  const std::string dq_shape = n == 2 ? "[dq1, dq2] in rad/s" : "[dq1..dq" + std::to_string(n) + "] in rad/s";
  const TomlView s = root.RequiredTable("start", "q = " + q_shape + " and optionally dq = " + dq_shape);
  s.AllowOnly({"q", "dq"});
  c->start_q = s.Numbers("q", n, q_shape);
  c->start_dq = s.OptNumbers("dq", n, dq_shape).value_or(std::vector<double>(n, 0.0));

  const std::string qd_shape = n == 2 ? "[q1d, q2d] in rad" : q_shape;
  const TomlView t =
      root.RequiredTable("target", n == 2 ? "either q = [q1d, q2d] or tip = [x, y] with elbow" : "q = " + qd_shape);
  t.AllowOnly({"q", "tip", "elbow"});
  if (n != 2) {
    // n - 2 angles would be free: a tip position does not determine the arm.
    for (const char* k : {"tip", "elbow"})
      if (t.Has(k))
        t.Fail(k, "a tip target determines the angles of two links only (" + std::to_string(n) + " links leave " +
                      std::to_string(n - 2) + " free); give q = " + qd_shape);
  }
  const bool by_angles = t.Has("q"), by_tip = t.Has("tip");
  if (by_angles == by_tip)
    t.FailAt(t.path(), std::string("give either q = [q1d, q2d] (rad) or tip = [x, y] (m) with elbow; found ") +
                           (by_angles ? "both" : "neither"));
  if (by_angles) {
    if (t.Has("elbow")) t.Fail("elbow", "only allowed with tip; q gives the angles directly");
    c->target_q = t.Numbers("q", n, qd_shape);
    return;
  }
  const auto xy = t.Numbers("tip", 2, "[x, y] in m");
  const auto elbow = t.OptChoice("elbow", {"up", "down"});
  if (!elbow) t.Fail("elbow", "missing; required with tip: \"up\" (q2 >= 0) or \"down\" (q2 <= 0)");
  const auto branches = Rethrow(t, t.Key("tip"), [&] { return TwoLinkInverseKinematics(c->model, {xy[0], xy[1]}); });
  const Angles& q = branches[*elbow == "up" ? 0 : 1];
  c->target_q = {q.q1, q.q2};
}

// eq. 19's weights, one per joint: fitness.beta (one number for every joint, or n numbers), or for
// two links beta1 and beta2; default 1e-3 each.
std::vector<double> ParseBeta(const TomlView& root, size_t n) {
  std::vector<double> beta(n, 1e-3);
  const auto f = root.OptTable("fitness");
  if (!f) return beta;
  f->AllowOnly({"beta", "beta1", "beta2", "eps0"});
  const bool pair = f->Has("beta1") || f->Has("beta2");
  if (pair && n != 2)
    f->Fail(f->Has("beta1") ? "beta1" : "beta2",
            "belongs to two links; give beta = [b1..b" + std::to_string(n) + "] or one number");
  if (pair && f->Has("beta")) f->Fail("beta", "give either beta or beta1 and beta2, not both");
  if (pair) return {f->Number("beta1", kNonNegative, beta[0]), f->Number("beta2", kNonNegative, beta[1])};
  const toml::node* b = f->Get("beta");
  if (!b) return beta;
  if (b->is_array())
    return f->NumbersAt(*b, f->Key("beta"), n, "[b1..b" + std::to_string(n) + "], one per joint", kNonNegative);
  const double v = f->NumberAt(*b, f->Key("beta"), kNonNegative);
  return std::vector<double>(n, v);
}

}  // namespace

Case ParseCase(const toml::table& table, const std::string& source, const std::string& key) {
  const TomlView root(table, key, source);
  root.AllowOnly({"name", "title", "notes", "model", "start", "target", "controller", "fitness", "integrator",
                  "disturbance", "observer", "mismatch", "verification", "simulation", "paper"});
  Case c;
  c.source = key.empty() ? source : source + ": " + key;

  c.name = root.Id("name", "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-",
                   "letters, digits, '_' or '-'");
  c.title = root.OptString("title").value_or("");
  if (const toml::node* n = root.Get("notes")) {
    const auto* a = n->as_array();
    if (!a) root.Fail("notes", "must be an array of strings, got " + Describe(*n));
    for (size_t i = 0; i < a->size(); ++i) {
      const std::string note_key = root.Key("notes") + "[" + std::to_string(i) + "]";
      const toml::node& e = *a->get(i);
      if (!e.is_string()) root.FailAt(note_key, "must be a string, got " + Describe(e));
      const std::string s(e.as_string()->get());
      // Every assumption must say whose it is.
      if (s.rfind("ours:", 0) != 0 && s.rfind("paper:", 0) != 0)
        root.FailAt(note_key, "must start with \"ours:\" or \"paper:\", got \"" + s + "\"");
      c.notes.push_back(s);
    }
  }

  const auto model_table = root.OptTable("model");
  c.model = model_table && model_table->Has("links") ? ParseChainModel(root) : ChainFromLumped(ParseModel(root));
  ParseStartTarget(root, &c);
  c.layout = ParseController(root, c.model.active());
  c.beta = ParseBeta(root, c.model.links);
  if (const auto f = root.OptTable("fitness")) c.eps0 = f->Number("eps0", kPositive, c.eps0);
  if (const std::string why = UnreachableTarget(c); !why.empty()) root.Fail("target", why);
  if (!c.model.IsPaperArm())
    for (const char* k : {"disturbance", "observer", "mismatch"})
      if (root.Has(k))
        root.Fail(k,
                  "defined for the paper's arm only (two links, joint 2 passive: the observer of eqs. 20-22 "
                  "estimates the joint-1 disturbance from its dynamics); this model has " +
                      std::to_string(c.model.links) + " links");
  if (const auto t = root.OptTable("integrator")) {
    t->AllowOnly({"steps", "rtol", "atol"});
    c.integrator.steps =
        static_cast<int>(t->OptInteger("steps", 0, IntegratorSettings::kMaxSteps,
                                       "an integer >= 0 and <= " + std::to_string(IntegratorSettings::kMaxSteps) +
                                           " (0: chosen automatically, core/fidelity.h)")
                             .value_or(0));
    // The torque table holds (steps x stage nodes x 2 D) doubles: bound it so a case cannot exhaust memory.
    const long long table = static_cast<long long>(c.integrator.resolved_steps()) * c.layout.harmonics();
    if (table > IntegratorSettings::kMaxStepsTimesHarmonics)
      t->Fail("steps",
              "must satisfy steps x harmonics <= " + std::to_string(IntegratorSettings::kMaxStepsTimesHarmonics) +
                  ", got " + std::to_string(c.integrator.resolved_steps()) + " x " +
                  std::to_string(c.layout.harmonics()));
    const NumberRule rtol{
        "a number with 0 < rtol <= 1e-12 (the reference integrator verifies results and needs tight tolerances)",
        [](double v) { return v > 0 && v <= 1e-12; }};
    c.integrator.rtol = t->Number("rtol", rtol, c.integrator.rtol);
    c.integrator.atol = t->Number("atol", kPositive, c.integrator.atol);
  }
  c.disturbance = ParseDisturbance(root);
  if (const auto o = root.OptTable("observer")) {
    o->AllowOnly({"gain", "margin", "components"});
    c.observer.enabled = true;
    c.observer.gain = o->OptNumber("gain", kPositive);
    const NumberRule margin{"a finite number > 1 (the rule c > a3 max|q2'| needs a margin)",
                            [](double v) { return std::isfinite(v) && v > 1; }};
    c.observer.margin = o->Number("margin", margin, c.observer.margin);
    c.observer.estimate_d2 =
        o->OptInteger("components", 1, 2, "1 (d_hat2 held at zero) or 2 (both estimated, the default)").value_or(2) ==
        2;
  }
  if (const auto m = root.OptTable("mismatch")) {
    m->AllowOnly({"a1", "a2", "a3"});
    const NumberRule relative{"a finite number in (-1, 1) (a relative error of the true model's parameter)",
                              [](double v) { return std::isfinite(v) && v > -1 && v < 1; }};
    const char* names[3] = {"a1", "a2", "a3"};
    for (int k = 0; k < 3; ++k) c.mismatch[k] = m->Number(names[k], relative, 0.0);
    const ModelParams nominal = LumpedFromChain(c.model);
    ModelParams truth = nominal;
    truth.a1 *= 1 + c.mismatch[0];
    truth.a2 *= 1 + c.mismatch[1];
    truth.a3 *= 1 + c.mismatch[2];
    if (!(truth.a1 * truth.a2 > truth.a3 * truth.a3))
      m->Fail("a3", "the true model must keep a1 a2 > a3^2 (its inertia matrix positive definite)");
  }
  if (const auto v = root.OptTable("verification")) {
    v->AllowOnly({"closed_loop"});
    c.verify_closed_loop = v->OptBool("closed_loop").value_or(false);
    if (c.verify_closed_loop && c.disturbance.empty() && !c.observer.enabled && !c.has_mismatch())
      v->Fail("closed_loop",
              "true needs a [disturbance], [observer] or [mismatch] section: without one the closed loop is the "
              "nominal reference");
  }
  if (const auto s = root.OptTable("simulation")) {
    s->AllowOnly({"horizon"});
    c.horizon_s = s->Number("horizon", kPositive, 0.0);
  }
  if (const auto p = root.OptTable("paper")) {
    p->AllowOnly({"solution", "tf"});
    const int d = c.layout.harmonics();
    const std::string shape = c.layout.num_series() == 1
                                  ? "(w, A1..A" + std::to_string(d) + ", phi1..phi" + std::to_string(d) + ")"
                                  : "(the controller's full parameter list)";
    if (const auto sol = p->OptNumbers("solution", c.layout.parameters().size(), shape)) {
      if (!((*sol)[0] > 0)) p->FailAt(p->Key("solution") + "[0]", "w must be > 0, got " + FormatNumber((*sol)[0]));
      // The printed solution must be expressible in this layout so that it can be replayed.
      Rethrow(*p, p->Key("solution"), [&] { c.layout.ThetaFromFull(*sol); });
      for (size_t j = 0; j < sol->size(); ++j) {
        const ParameterSpec& spec = c.layout.parameters()[j];
        if (spec.free && !((*sol)[j] >= spec.lower && (*sol)[j] <= spec.upper))
          p->FailAt(p->Key("solution") + "[" + std::to_string(j) + "]",
                    spec.name + " must lie in its bounds [" + FormatNumber(spec.lower) + ", " +
                        FormatNumber(spec.upper) + "] (widen [controller] to replay it), got " +
                        FormatNumber((*sol)[j]));
      }
      c.paper_solution = *sol;
    }
    c.paper_tf_s = p->OptNumber("tf", kPositive);
  }
  return c;
}

Case LoadCase(const std::string& path) { return ParseCase(ParseTomlFile(path, "case"), path); }

std::string UnreachableTarget(const Case& c) {
  if (c.model.links != 2 || c.model.passive != std::vector<int>{1}) return "";
  if (c.start_dq.size() != 2 || c.start_q.size() != 2 || c.target_q.size() != 2 || c.beta.size() != 2) return "";
  if (c.start_dq[0] != 0 || c.start_dq[1] != 0) return "";  // the law below is the one from rest
  double slope = 0;
  const double q1 = PassiveFirstReachableQ1(c.model, c.start_q[0], c.start_q[1], c.target_q[1], &slope);
  const double e = q1 - c.target_q[0], b1 = c.beta[0], b2 = c.beta[1];
  // min over d of b1 (e + slope d)^2 + b2 d^2 (q2(tf) = qd2 + d, q1 on the reachable curve).
  const double least = b1 > 0 && b2 > 0 ? b1 * b2 * e * e / (b2 + b1 * slope * slope) : 0.0;
  if (least <= c.eps0) return "";
  return "unreachable: with joint 1 passive and the arm starting at rest, the angular momentum about the base "
         "(M11 q1' + M12 q2') stays zero, so q1(tf) is fixed by q2(tf); for q2(tf) = " +
         FormatNumber(c.target_q[1]) + " rad the reachable q1 is " + FormatNumber(q1) + " rad, the target asks " +
         FormatNumber(c.target_q[0]) + " rad (no motion ends below ft " + FormatNumber(least) + " > eps0 " +
         FormatNumber(c.eps0) + "); set target.q = [" + FormatNumber(q1) + ", " + FormatNumber(c.target_q[1]) + "]";
}

}  // namespace pendubench
