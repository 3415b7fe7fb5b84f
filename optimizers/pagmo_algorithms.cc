#include "optimizers/pagmo_algorithms.h"

#include <sstream>
#include <vector>

#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/de1220.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/xnes.hpp>

#include "optimizers/backends.h"
#include "optimizers/pagmo_adapter.h"

namespace pendubench {
namespace {

// pagmo's tolerances, off: a flatness below zero never happens, so the budget governs.
constexpr double kNoTolerance = 0;

template <class O>
void AddCommon(OptionFields<O>& f) {
  f.Add("population_size", static_cast<int O::*>(&PagmoCommonOptions::population_size),
        "individuals per generation (pagmo's population size)")
      .Add("max_generations", static_cast<long O::*>(&PagmoCommonOptions::max_generations),
           "generation limit; 0 = budget only")
      .Add("stall_generations", static_cast<long O::*>(&PagmoCommonOptions::stall_generations),
           "stop as stalled after this many generations without a better best; 0 = never");
}

// pagmo's own minimum population (it throws below it: cmaes, xnes and de need 5, sade and de1220 7,
// because their mutation draws that many distinct members).
void ValidateCommon(const PagmoCommonOptions& o, const std::string& who, int min_population) {
  Require(o.population_size >= min_population, who, "population_size",
          "must be >= " + std::to_string(min_population) + " (pagmo's minimum for this algorithm)");
  Require(o.population_size <= kMaxPopulation, who, "population_size", "must be <= " + std::to_string(kMaxPopulation));
  Require(o.max_generations >= 0, who, "max_generations", "must be >= 0");
  Require(o.stall_generations >= 0, who, "stall_generations", "must be >= 0");
}

// pagmo's "-1 = automatic, else in [lo, hi]" coefficients; open_low: (0, hi].
void RequireAutoOr(double v, bool open_low, const std::string& who, const std::string& option) {
  const bool in = open_low ? (v > 0 && v <= 1) : (v >= 0 && v <= 1);
  Require(v == -1 || in, who, option,
          open_low ? "must be -1 (automatic) or in (0, 1]" : "must be -1 (automatic) or in [0, 1]");
}

std::vector<unsigned> ParseVariants(const std::string& text, const std::string& who) {
  std::vector<unsigned> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    Require(used > 0 && used == item.size() && v >= 1 && v <= 18, who, "allowed_variants",
            "= '" + text + "': expected comma-separated integers in 1..18");
    out.push_back(static_cast<unsigned>(v));
  }
  Require(!out.empty(), who, "allowed_variants", "must list at least one variant");
  return out;
}

class PagmoOptimizer : public Optimizer {
 public:
  PagmoOptimizer(PagmoRunSpec spec, PagmoAlgorithmMaker make) : spec_(std::move(spec)), make_(std::move(make)) {}
  // One generation, or the initial population: population_size evaluations between looks at Stop().
  long MaxBatchCost(int) const override { return spec_.population_size; }

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override {
    return SearchPagmo(objective, run, spec_, make_);
  }
  PagmoRunSpec spec_;
  PagmoAlgorithmMaker make_;
};

PagmoRunSpec SpecOf(const std::string& name, const PagmoCommonOptions& o) {
  // pagmo 2.18's pso keeps only velocities between evolve calls (see pagmo_adapter.h).
  return {name, o.population_size, o.max_generations, o.stall_generations, name == "pagmo.pso"};
}

// Registers one algorithm: parse, validate, build the maker.
template <class O, class MakeFn>
void RegisterOne(const std::string& name, const std::string& description, MakeFn make) {
  OptimizerInfo info;
  info.name = name;
  info.description = description;
  info.family = "pagmo";
  info.options = O::Fields().Describe(O{});
  RegisterOptimizer(info, [name, make](const OptionMap& values) -> std::unique_ptr<Optimizer> {
    O o;
    O::Fields().Apply(name, values, &o);
    o.Validate();
    return std::make_unique<PagmoOptimizer>(SpecOf(name, o), make(o));
  });
}

}  // namespace

const OptionFields<PagmoCmaesOptions>& PagmoCmaesOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<PagmoCmaesOptions>;
    AddCommon(*f);
    f->Add("sigma0", &PagmoCmaesOptions::sigma0, "initial step size as a fraction of the box width")
        .Add("cc", &PagmoCmaesOptions::cc, "cumulation constant for C in [0, 1]; -1 = automatic")
        .Add("cs", &PagmoCmaesOptions::cs, "cumulation constant for sigma in [0, 1]; -1 = automatic")
        .Add("c1", &PagmoCmaesOptions::c1, "rank-one learning rate in [0, 1]; -1 = automatic")
        .Add("cmu", &PagmoCmaesOptions::cmu, "rank-mu learning rate in [0, 1]; -1 = automatic");
    return f;
  }();
  return *fields;
}

void PagmoCmaesOptions::Validate() const {
  const std::string who = "pagmo.cmaes";
  ValidateCommon(*this, who, 5);
  Require(sigma0 > 0, who, "sigma0", "must be > 0");
  RequireAutoOr(cc, false, who, "cc");
  RequireAutoOr(cs, false, who, "cs");
  RequireAutoOr(c1, false, who, "c1");
  RequireAutoOr(cmu, false, who, "cmu");
}

const OptionFields<PagmoXnesOptions>& PagmoXnesOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<PagmoXnesOptions>;
    AddCommon(*f);
    f->Add("sigma0", &PagmoXnesOptions::sigma0,
           "initial search width as a fraction of the box width in (0, 1]; -1 = 0.5")
        .Add("eta_mu", &PagmoXnesOptions::eta_mu, "learning rate of the mean in (0, 1]; -1 = automatic")
        .Add("eta_sigma", &PagmoXnesOptions::eta_sigma, "learning rate of the step size in (0, 1]; -1 = automatic")
        .Add("eta_b", &PagmoXnesOptions::eta_b, "learning rate of the covariance in (0, 1]; -1 = automatic");
    return f;
  }();
  return *fields;
}

void PagmoXnesOptions::Validate() const {
  const std::string who = "pagmo.xnes";
  ValidateCommon(*this, who, 5);
  RequireAutoOr(sigma0, true, who, "sigma0");
  RequireAutoOr(eta_mu, true, who, "eta_mu");
  RequireAutoOr(eta_sigma, true, who, "eta_sigma");
  RequireAutoOr(eta_b, true, who, "eta_b");
}

const OptionFields<PagmoDeOptions>& PagmoDeOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<PagmoDeOptions>;
    AddCommon(*f);
    f->Add("f", &PagmoDeOptions::f, "weight F of the difference vector in [0, 1]")
        .Add("cr", &PagmoDeOptions::cr, "crossover probability CR in [0, 1]")
        .Add("variant", &PagmoDeOptions::variant, "mutation variant 1..10 (pagmo's numbering; 2 = rand/1/exp)");
    return f;
  }();
  return *fields;
}

void PagmoDeOptions::Validate() const {
  const std::string who = "pagmo.de";
  ValidateCommon(*this, who, 5);
  Require(f >= 0 && f <= 1, who, "f", "must be in [0, 1]");
  Require(cr >= 0 && cr <= 1, who, "cr", "must be in [0, 1]");
  Require(variant >= 1 && variant <= 10, who, "variant", "must be in 1..10");
}

const OptionFields<PagmoSadeOptions>& PagmoSadeOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<PagmoSadeOptions>;
    AddCommon(*f);
    f->Add("variant", &PagmoSadeOptions::variant, "mutation variant 1..18 (pagmo's numbering; 2 = rand/1/exp)")
        .Add("variant_adptv", &PagmoSadeOptions::variant_adptv, "F and CR self-adaptation: 1 = jDE, 2 = iDE");
    return f;
  }();
  return *fields;
}

void PagmoSadeOptions::Validate() const {
  const std::string who = "pagmo.sade";
  ValidateCommon(*this, who, 7);
  Require(variant >= 1 && variant <= 18, who, "variant", "must be in 1..18");
  Require(variant_adptv == 1 || variant_adptv == 2, who, "variant_adptv", "must be 1 (jDE) or 2 (iDE)");
}

const OptionFields<PagmoDe1220Options>& PagmoDe1220Options::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<PagmoDe1220Options>;
    AddCommon(*f);
    f->Add("allowed_variants", &PagmoDe1220Options::allowed_variants,
           "comma-separated mutation variants to adapt among, each 1..18")
        .Add("variant_adptv", &PagmoDe1220Options::variant_adptv, "F and CR self-adaptation: 1 = jDE, 2 = iDE");
    return f;
  }();
  return *fields;
}

void PagmoDe1220Options::Validate() const {
  const std::string who = "pagmo.de1220";
  ValidateCommon(*this, who, 7);
  ParseVariants(allowed_variants, who);
  Require(variant_adptv == 1 || variant_adptv == 2, who, "variant_adptv", "must be 1 (jDE) or 2 (iDE)");
}

const OptionFields<PagmoPsoOptions>& PagmoPsoOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<PagmoPsoOptions>;
    AddCommon(*f);
    f->Add("omega", &PagmoPsoOptions::omega, "inertia weight gamma in [0, 1] (eq. 23: 0.5)")
        .Add("eta1", &PagmoPsoOptions::eta1, "cognitive coefficient C1 in [0, 4] (eq. 23: 2.8)")
        .Add("eta2", &PagmoPsoOptions::eta2, "social coefficient C2 in [0, 4] (eq. 23: 1.3)")
        .Add("max_vel", &PagmoPsoOptions::max_vel, "max |v_j| as a fraction of the box width, in (0, 1]")
        .Add("variant", &PagmoPsoOptions::variant, "1..6 (pagmo's numbering; 1 = inertia weight, r1 r2 per dimension)")
        .Add("neighb_type", &PagmoPsoOptions::neighb_type, "topology: 1 gbest, 2 lbest, 3 von Neumann, 4 random")
        .Add("neighb_param", &PagmoPsoOptions::neighb_param, "neighbourhood size for lbest and random, >= 1");
    return f;
  }();
  return *fields;
}

void PagmoPsoOptions::Validate() const {
  const std::string who = "pagmo.pso";
  ValidateCommon(*this, who, 2);
  Require(omega >= 0 && omega <= 1, who, "omega", "must be in [0, 1]");
  Require(eta1 >= 0 && eta1 <= 4, who, "eta1", "must be in [0, 4]");
  Require(eta2 >= 0 && eta2 <= 4, who, "eta2", "must be in [0, 4]");
  Require(max_vel > 0 && max_vel <= 1, who, "max_vel", "must be in (0, 1]");
  Require(variant >= 1 && variant <= 6, who, "variant", "must be in 1..6");
  Require(neighb_type >= 1 && neighb_type <= 4, who, "neighb_type", "must be in 1..4");
  Require(neighb_param >= 1, who, "neighb_param", "must be >= 1");
}

void RegisterPagmo() {
  // gen = 1 except for pso (single_call): the shared loop calls evolve once per generation. memory =
  // true where pagmo has it, or each call would restart the adaptation. force_bounds: points stay
  // in the box.
  RegisterOne<PagmoCmaesOptions>(
      "pagmo.cmaes", "pagmo CMA-ES (bounds forced, memory across generations)", [](const PagmoCmaesOptions& o) {
        return [o](unsigned seed, unsigned gen) {
          return pagmo::algorithm(
              pagmo::cmaes(gen, o.cc, o.cs, o.c1, o.cmu, o.sigma0, kNoTolerance, kNoTolerance, true, true, seed));
        };
      });
  RegisterOne<PagmoXnesOptions>(
      "pagmo.xnes", "pagmo exponential natural evolution strategy (bounds forced)", [](const PagmoXnesOptions& o) {
        return [o](unsigned seed, unsigned gen) {
          return pagmo::algorithm(
              pagmo::xnes(gen, o.eta_mu, o.eta_sigma, o.eta_b, o.sigma0, kNoTolerance, kNoTolerance, true, true, seed));
        };
      });
  RegisterOne<PagmoDeOptions>("pagmo.de", "pagmo differential evolution (fixed F and CR)", [](const PagmoDeOptions& o) {
    return [o](unsigned seed, unsigned gen) {
      return pagmo::algorithm(
          pagmo::de(gen, o.f, o.cr, static_cast<unsigned>(o.variant), kNoTolerance, kNoTolerance, seed));
    };
  });
  RegisterOne<PagmoSadeOptions>("pagmo.sade", "pagmo self-adaptive differential evolution (jDE / iDE)",
                                [](const PagmoSadeOptions& o) {
                                  return [o](unsigned seed, unsigned gen) {
                                    return pagmo::algorithm(pagmo::sade(gen, static_cast<unsigned>(o.variant),
                                                                        static_cast<unsigned>(o.variant_adptv),
                                                                        kNoTolerance, kNoTolerance, true, seed));
                                  };
                                });
  RegisterOne<PagmoDe1220Options>(
      "pagmo.de1220", "pagmo DE-1220: self-adaptive DE that also adapts the mutation variant",
      [](const PagmoDe1220Options& o) {
        const std::vector<unsigned> variants = ParseVariants(o.allowed_variants, "pagmo.de1220");
        return [o, variants](unsigned seed, unsigned gen) {
          return pagmo::algorithm(pagmo::de1220(gen, variants, static_cast<unsigned>(o.variant_adptv), kNoTolerance,
                                                kNoTolerance, true, seed));
        };
      });
  RegisterOne<PagmoPsoOptions>(
      "pagmo.pso", "pagmo PSO, inertia-weight variant with the paper's coefficients (eq. 18, 23)",
      [](const PagmoPsoOptions& o) {
        return [o](unsigned seed, unsigned gen) {
          return pagmo::algorithm(pagmo::pso(gen, o.omega, o.eta1, o.eta2, o.max_vel, static_cast<unsigned>(o.variant),
                                             static_cast<unsigned>(o.neighb_type),
                                             static_cast<unsigned>(o.neighb_param), true, seed));
        };
      });
}

}  // namespace pendubench
