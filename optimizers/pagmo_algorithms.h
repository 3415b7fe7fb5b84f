// The pagmo 2 algorithms behind the shared interface: CMA-ES, xNES, DE, SADE, DE-1220 and pagmo's own
// PSO (an independent implementation of the paper's inertia-weight rule, eq. 18). One options struct
// per algorithm; the shared loop (pagmo_adapter.h) calls evolve one generation at a time with
// pagmo's tolerances off (ftol = xtol = 0), so only the budget, the target, and our generation and
// stall limits stop a run. Populations smaller than pagmo accepts are refused here, before a run.
#pragma once

#include <string>

#include "optimizers/optimizer.h"

namespace pendubench {

// Fields every pagmo algorithm has (the shared loop's own limits).
struct PagmoCommonOptions {
  int population_size = 20;    // individuals per generation (pagmo: the population's size)
  long max_generations = 0;    // generation limit; 0 = budget only
  long stall_generations = 0;  // stop as stalled after this many generations without improvement; 0 = never
};

struct PagmoCmaesOptions : PagmoCommonOptions {
  double sigma0 = 0.5;  // initial step size as a fraction of the box width
  double cc = -1;       // cumulation constant for C, in [0, 1]; -1 = pagmo's automatic value
  double cs = -1;       // cumulation constant for sigma, in [0, 1]; -1 = automatic
  double c1 = -1;       // rank-one learning rate, in [0, 1]; -1 = automatic
  double cmu = -1;      // rank-mu learning rate, in [0, 1]; -1 = automatic
  static const OptionFields<PagmoCmaesOptions>& Fields();
  void Validate() const;
};

struct PagmoXnesOptions : PagmoCommonOptions {
  double sigma0 = -1;     // initial search width as a fraction of the box width, in (0, 1]; -1 = 0.5
  double eta_mu = -1;     // learning rate of the mean, in (0, 1]; -1 = automatic (1)
  double eta_sigma = -1;  // learning rate of the step size, in (0, 1]; -1 = automatic
  double eta_b = -1;      // learning rate of the covariance, in (0, 1]; -1 = automatic
  static const OptionFields<PagmoXnesOptions>& Fields();
  void Validate() const;
};

struct PagmoDeOptions : PagmoCommonOptions {
  double f = 0.8;   // weight F of the difference vector, in [0, 1]
  double cr = 0.9;  // crossover probability CR, in [0, 1]
  int variant = 2;  // mutation variant 1..10 (pagmo's numbering; 2 = rand/1/exp)
  static const OptionFields<PagmoDeOptions>& Fields();
  void Validate() const;
};

struct PagmoSadeOptions : PagmoCommonOptions {
  int variant = 2;        // mutation variant 1..18 (pagmo's numbering; 2 = rand/1/exp)
  int variant_adptv = 1;  // F and CR self-adaptation: 1 = jDE, 2 = iDE
  static const OptionFields<PagmoSadeOptions>& Fields();
  void Validate() const;
};

struct PagmoDe1220Options : PagmoCommonOptions {
  std::string allowed_variants = "2,3,7,10,13,14,15,16";  // comma-separated mutation variants, each 1..18
  int variant_adptv = 1;                                  // F and CR self-adaptation: 1 = jDE, 2 = iDE
  static const OptionFields<PagmoDe1220Options>& Fields();
  void Validate() const;
};

struct PagmoPsoOptions : PagmoCommonOptions {
  PagmoPsoOptions() { population_size = 40; }  // as the paper's PSO here (pso)
  double omega = 0.5;                          // inertia weight gamma (eq. 23: 0.5), in [0, 1]
  double eta1 = 2.8;                           // cognitive coefficient C1 (eq. 23: 2.8), in [0, 4]
  double eta2 = 1.3;                           // social coefficient C2 (eq. 23: 1.3), in [0, 4]
  double max_vel = 1.0;  // max |v_j| as a fraction of the box width, in (0, 1] (1: the loosest pagmo allows)
  int variant = 1;       // 1..6; 1 = inertia weight with r1, r2 drawn per dimension (the paper's eq. 18)
  int neighb_type = 1;   // topology 1..4: 1 = gbest (the paper's g), 2 = lbest, 3 = von Neumann, 4 = random
  int neighb_param = 4;  // neighbourhood size for lbest / random topologies, >= 1
  static const OptionFields<PagmoPsoOptions>& Fields();
  void Validate() const;
};

}  // namespace pendubench
