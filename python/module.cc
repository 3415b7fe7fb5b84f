// The _pendubench extension module: the C++ Case, SteeringProblem, Objective, Result and suite
// objects bound for Python with numpy in and out. Nothing is reimplemented here; every method
// calls the C++ one, with the GIL released while it computes.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "core/case.h"
#include "core/problem.h"
#include "experiments/io/files.h"
#include "experiments/optimal/free_control.h"
#include "experiments/suite/instances.h"
#include "experiments/suite/runner.h"
#include "experiments/suite/suite.h"
#include "optimizers/optimizer.h"
#include "python/arrays.h"
#include "python/objective_handle.h"
#include "python/suite_runner.h"

namespace pendubench::python {
namespace {

py::object ToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = ToPython(v);
      return d;
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(ToPython(v));
      return l;
    }
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    default: return py::none();
  }
}

// The terminal report as a dict with the keys of `pendubench simulate --json`.
py::dict ReportDict(const TerminalReport& r) { return ToPython(ReportJson(r)); }

void Require(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(std::string(what) + " failed at this theta (non-finite state or input)");
}

py::tuple BoundsTuple(const Bounds& b) { return py::make_tuple(ToArray(b.lower), ToArray(b.upper)); }

}  // namespace

std::span<const double> ThetaSpan(const Vector& theta, int n, const char* what) {
  if (theta.ndim() != 1 || theta.shape(0) != n)
    throw py::value_error(
        std::string(what) + ": expected a 1-d array of " + std::to_string(n) + " values, got shape (" +
        (theta.ndim() == 0 ? std::string() : std::to_string(theta.shape(0))) + (theta.ndim() > 1 ? ", ..." : "") + ")");
  return {theta.data(), static_cast<size_t>(n)};
}

void BindCase(py::module_& m) {
  py::class_<Case>(m, "Case", "A validated case file (core/case.h): model, start, target, controller layout.")
      .def_readonly("name", &Case::name)
      .def_readonly("title", &Case::title)
      .def_readonly("source", &Case::source)
      .def_readonly("notes", &Case::notes)
      .def_readonly("eps0", &Case::eps0)
      .def_property_readonly("links", &Case::links, "n, the number of links (2 for the Pendubot)")
      .def_property_readonly(
          "passive", [](const Case& c) { return c.model.passive; }, "the passive joints, 1-based")
      .def_property_readonly(
          "length_m",
          [](const Case& c) {
            return std::vector<double>(c.model.length_m.begin(), c.model.length_m.begin() + c.model.links);
          },
          "each link's length in m (the arm's drawing; the dynamics use mu)")
      .def_readonly("beta", &Case::beta, "eq. 19's weights, one per joint")
      .def_property_readonly(
          "start", [](const Case& c) { return py::make_tuple(ToArray(c.start_q), ToArray(c.start_dq)); },
          "(q(0), q'(0)), one entry per joint each")
      .def_property_readonly(
          "target", [](const Case& c) { return ToArray(c.target_q); }, "qd, one angle per joint")
      .def_property_readonly(
          "names", [](const Case& c) { return c.layout.free_names(); }, "the free parameters, theta's order")
      .def_property_readonly(
          "paper_theta",
          [](const Case& c) -> py::object {
            if (!c.paper_solution) return py::none();
            return ToArray(c.layout.ThetaFromFull(*c.paper_solution));
          },
          "the paper's printed solution as theta, or None")
      .def("__repr__", [](const Case& c) { return "<pendubench.Case " + c.name + " from " + c.source + ">"; });
  m.def("load_case", &LoadCase, py::arg("path"), "Loads and validates a case file; CaseError names the file and key.");
}

void BindProblem(py::module_& m) {
  py::class_<Problem>(m, "Problem", "What an Objective evaluates (core/problem_interface.h).")
      .def_property_readonly("dimension", &Problem::num_parameters)
      .def_property_readonly(
          "bounds", [](const Problem& p) { return BoundsTuple(p.bounds()); }, "(lower, upper)")
      .def_property_readonly("num_residuals", &Problem::num_residuals)
      .def_property_readonly("num_constraints", &Problem::num_constraints)
      .def_property_readonly("eps0", &Problem::eps0)
      .def(
          "fitness",
          [](const Problem& p, const Vector& theta) {
            const auto t = ThetaSpan(theta, p.num_parameters());
            py::gil_scoped_release release;
            return p.Fitness(t);
          },
          py::arg("theta"), "ft (eq. 19) by the fast integrator; 1e30 on failure. Uncounted: use an Objective.")
      .def(
          "fitness_batch",
          [](const Problem& p, const Vector& thetas) {
            const int n = p.num_parameters();
            if (thetas.ndim() != 2 || thetas.shape(1) != n)
              throw py::value_error("thetas: expected a (k, " + std::to_string(n) + ") array");
            const py::ssize_t k = thetas.shape(0);
            py::array_t<double> out(k);
            double* ft = out.mutable_data();
            const double* x = thetas.data();
            {
              py::gil_scoped_release release;
              // Problem::FitnessBatch: SIMD lanes at a time where the problem batches (SteeringProblem).
              std::vector<std::vector<double>> points(k);
              for (py::ssize_t i = 0; i < k; ++i) points[i].assign(x + i * n, x + (i + 1) * n);
              p.FitnessBatch(points, std::span<double>(ft, static_cast<size_t>(k)));
            }
            return out;
          },
          py::arg("thetas"),
          "ft of each row of a (k, n) array by the problem's batch (SIMD lanes for a SteeringProblem, each equal "
          "to fitness), on the calling thread with the GIL released")
      .def(
          "residual",
          [](const Problem& p, const Vector& theta) {
            const auto t = ThetaSpan(theta, p.num_parameters());
            std::vector<double> r(p.num_residuals());
            bool ok;
            {
              py::gil_scoped_release release;
              ok = p.Residuals(t, r);
            }
            Require(ok, "residual");
            return ToArray(r);
          },
          py::arg("theta"), "r with |r|^2 = ft")
      .def(
          "jacobian",
          [](const Problem& p, const Vector& theta) {
            const int n = p.num_parameters(), m = p.num_residuals();
            const auto t = ThetaSpan(theta, n);
            std::vector<double> r(m), j(static_cast<size_t>(m) * n);
            bool ok;
            {
              py::gil_scoped_release release;
              ok = p.Jacobian(t, r, j);
            }
            Require(ok, "jacobian");
            return py::make_tuple(ToArray(r), Matrix(j, m, n));
          },
          py::arg("theta"), "(r, dr/dtheta) from one forward-mode rollout")
      .def(
          "constraints",
          [](const Problem& p, const Vector& theta) {
            const auto t = ThetaSpan(theta, p.num_parameters());
            std::vector<double> c(p.num_constraints());
            double ft = 0;
            bool ok;
            {
              py::gil_scoped_release release;
              ok = p.Constraints(t, c, &ft);
            }
            Require(ok, "constraints");
            return ToArray(c);
          },
          py::arg("theta"), "terminal equality constraints (q1 - q1d, q2 - q2d, q1', q2') at tf")
      .def(
          "constraint_jacobian",
          [](const Problem& p, const Vector& theta) {
            const int n = p.num_parameters(), m = p.num_constraints();
            const auto t = ThetaSpan(theta, n);
            std::vector<double> c(m), j(static_cast<size_t>(m) * n);
            double ft = 0;
            bool ok;
            {
              py::gil_scoped_release release;
              ok = p.ConstraintJacobian(t, c, j, &ft);
            }
            Require(ok, "constraint_jacobian");
            return py::make_tuple(ToArray(c), Matrix(j, m, n));
          },
          py::arg("theta"), "(c, dc/dtheta)")
      .def(
          "evaluate",
          [](const Problem& p, const Vector& theta) {
            const auto t = ThetaSpan(theta, p.num_parameters());
            TerminalReport r;
            {
              py::gil_scoped_release release;
              r = p.Evaluate(t);
            }
            return ReportDict(r);
          },
          py::arg("theta"), "the terminal report by the fast integrator, as a dict")
      .def(
          "verify",
          [](const Problem& p, const Vector& theta) {
            const auto t = ThetaSpan(theta, p.num_parameters());
            TerminalReport r;
            {
              py::gil_scoped_release release;
              r = p.Verify(t);
            }
            return ReportDict(r);
          },
          py::arg("theta"),
          "the terminal report by the verification pair (CVODES Adams-Moulton; ft_check by "
          "Runge-Kutta-Fehlberg 7(8)), as a dict (decides success)");

  py::class_<SteeringProblem, Problem>(m, "SteeringProblem",
                                       "The steering problem of a case, any arm (core/problem.h).")
      .def(py::init<Case>(), py::arg("case"))
      .def(py::init([](const std::string& path) { return SteeringProblem(LoadCase(path)); }), py::arg("path"))
      .def_property_readonly("case", &SteeringProblem::problem_case, py::return_value_policy::reference_internal)
      .def_property_readonly("names", [](const SteeringProblem& p) { return p.layout().free_names(); })
      .def_property_readonly("steps", &SteeringProblem::steps)
      .def_property_readonly("links", &SteeringProblem::links, "n, the arm's links")
      .def(
          "fast_error",
          [](const SteeringProblem& p, const Vector& theta) {
            const auto t = ThetaSpan(theta, p.num_parameters());
            py::gil_scoped_release release;
            return p.FastError(t);
          },
          py::arg("theta"),
          "the fast integrator's terminal state against twice its steps, every joint (rad, rad/s); above 1e-6 "
          "the fast figure is not trusted; inf on failure")
      .def(
          "trajectory",
          [](const SteeringProblem& p, const Vector& theta, bool reference, double horizon_s, double sample_dt) {
            const auto t = ThetaSpan(theta, p.num_parameters());
            std::vector<Sample> samples;
            {
              py::gil_scoped_release release;
              samples = p.Trajectory(t, reference, horizon_s, sample_dt);
            }
            const py::ssize_t k = static_cast<py::ssize_t>(samples.size()), n = p.links();
            py::array_t<double> time(k), q({k, n}), dq({k, n}), tau({k, n});
            auto tq = q.mutable_unchecked<2>(), tdq = dq.mutable_unchecked<2>(), ttau = tau.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < k; ++i) {
              time.mutable_data()[i] = samples[i].t;
              for (py::ssize_t j = 0; j < n; ++j) {
                tq(i, j) = samples[i].q[j];
                tdq(i, j) = samples[i].dq[j];
                ttau(i, j) = samples[i].tau[j];
              }
            }
            py::dict out;
            out["t"] = time;
            out["q"] = q;
            out["dq"] = dq;
            out["tau"] = tau;
            return out;
          },
          py::arg("theta"), py::arg("reference") = false, py::arg("horizon") = 0.0, py::arg("sample_dt") = 0.005,
          "the open-loop trajectory as a dict of arrays t (k), q, dq, tau (k x n): by the fast integrator at every "
          "step over [0, tf], or by CVODES every sample_dt over [0, max(horizon, tf)]")
      .def_property_readonly("disturbed", &SteeringProblem::disturbed,
                             "whether the case gives a [disturbance] or an [observer] (Case C)")
      .def(
          "simulate_closed_loop",
          [](const SteeringProblem& p, const Vector& theta, bool disturbance, bool observer, std::optional<double> gain,
             double horizon_s, double sample_dt, bool mismatch) {
            const auto t = ThetaSpan(theta, p.num_parameters());
            SteeringProblem::ClosedLoopRun run;
            {
              py::gil_scoped_release release;
              run = p.SimulateClosedLoop(t, {disturbance, observer, gain, horizon_s, sample_dt, mismatch});
            }
            const py::ssize_t k = static_cast<py::ssize_t>(run.samples.size());
            py::array_t<double> time(k), q({k, py::ssize_t{2}}), d1(k), d_hat1(k);
            auto tq = q.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < k; ++i) {
              const Sample& s = run.samples[i];
              time.mutable_data()[i] = s.t;
              tq(i, 0) = s.q[0];
              tq(i, 1) = s.q[1];
              d1.mutable_data()[i] = s.d1;
              d_hat1.mutable_data()[i] = s.d_hat1;
            }
            py::dict out = ToPython(ClosedLoopJson(p.problem_case(), run)).cast<py::dict>();  // simulate's keys
            out["at_tf"] = ReportDict(run.at_tf);
            out["t"] = time;
            out["q"] = q;
            out["d1"] = d1;
            out["d_hat1"] = d_hat1;
            return out;
          },
          py::arg("theta"), py::arg("disturbance") = true, py::arg("observer") = true, py::arg("gain") = py::none(),
          py::arg("horizon") = 0.0, py::arg("sample_dt") = 0.01, py::arg("mismatch") = true,
          "the closed loop of Case C by CVODES, as `simulate` runs it: the case's d1(t) (disturbance=False: none), "
          "its true arm where it gives a [mismatch] (mismatch=False: the nominal one) "
          "and the observer of eqs. 20-22 (gain None: the case's, else the rule's); the reports at tf and at the "
          "horizon, the largest angle error after tf, and the samples t, q, d1, d_hat1")
      .def(
          "full_values",
          [](const SteeringProblem& p, const Vector& theta) {
            return ToArray(p.layout().FullValues(ThetaSpan(theta, p.num_parameters())));
          },
          py::arg("theta"), "(w, A1..AD, phi1..phiD), fixed parameters included");
}

void BindResult(py::module_& m) {
  py::class_<RunContext>(m, "RunContext", "What a run is given besides its Objective: the seed and a start.")
      .def(py::init([](uint64_t seed, std::optional<std::vector<double>> start, bool verify) {
             RunContext c;
             c.seed = seed;
             c.start = std::move(start);
             c.verify = verify;
             return c;
           }),
           py::arg("seed") = 1, py::arg("start") = py::none(), py::arg("verify") = true)
      .def_readonly("seed", &RunContext::seed)
      .def_property_readonly("start",
                             [](const RunContext& c) -> py::object {
                               if (!c.start) return py::none();
                               return ToArray(*c.start);
                             })
      .def_readonly("verify", &RunContext::verify);

  py::class_<Result>(m, "Result", "How a run ended, its best point verified by CVODES (optimizers/optimizer.h).")
      .def_property_readonly("status", [](const Result& r) { return std::string(ToString(r.status)); })
      .def_readonly("message", &Result::message)
      .def_property_readonly("theta", [](const Result& r) { return ToArray(r.theta); })
      .def_readonly("ft", &Result::ft)
      .def_property_readonly("verified", [](const Result& r) { return ReportDict(r.verified); })
      .def_readonly("success", &Result::success)
      .def_readonly("rollouts", &Result::rollouts)
      .def_readonly("derivative_rollouts", &Result::derivative_rollouts)
      .def_readonly("cost", &Result::cost)
      .def_readonly("wall_s", &Result::wall_s)
      .def_readonly("backend_code", &Result::backend_code)
      .def_readonly("backend_reason", &Result::backend_reason)
      .def("brief_report", &Result::BriefReport);

  m.def(
      "complete_run",
      [](ObjectiveHandle& h, const RunContext& run, const std::string& status, const std::string& message) {
        const Status s = StatusFromString(status);
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(h.mu);
        h.Get().CloseTrace();
        return CompleteRun(h.Get(), run, SearchOutcome(s, message));
      },
      py::arg("objective"), py::arg("context") = RunContext(), py::arg("status") = "converged", py::arg("message") = "",
      "Ends a run searched outside a suite (CompleteRun): the Objective's best point, counts and times, "
      "verified by CVODES; a convergence away from a solution becomes local_minimum.");
}

void BindSuite(py::module_& m) {
  py::class_<SuiteInstance>(m, "SuiteInstance")
      .def_readonly("group", &SuiteInstance::group)
      .def_readonly("family", &SuiteInstance::family)
      .def_readonly("instance", &SuiteInstance::instance)
      .def_readonly("case", &SuiteInstance::problem_case)
      .def_property_readonly("name", [](const SuiteInstance& i) { return i.problem_case.name; })
      .def_property_readonly(
          "resolved", [](const SuiteInstance& i) { return ToPython(InstanceJson(i)); },
          "The instance resolved as manifest.json and `pendubench instances --json` record it (a dict).");
  py::class_<OptimizerVariant>(m, "OptimizerVariant")
      .def_readonly("label", &OptimizerVariant::label)
      .def_readonly("optimizer", &OptimizerVariant::optimizer);
  py::class_<Suite>(m, "Suite", "A suite file (experiments/suite/suite.h), loaded and validated.")
      .def_readonly("path", &Suite::path)
      .def_readonly("name", &Suite::name)
      .def_readonly("sha256", &Suite::sha256)
      .def_readonly("instances", &Suite::instances)
      .def_readonly("variants", &Suite::variants)
      .def_readonly("repetitions", &Suite::repetitions)
      .def_readonly("max_cost", &Suite::max_cost)
      .def_readonly("max_cost_per_parameter", &Suite::max_cost_per_parameter)
      .def_readonly("max_wall_s", &Suite::max_wall_s);
  m.def("load_suite", &LoadSuite, py::arg("path"));
  m.def(
      "judge",
      [](double ft, double ft_check, double threshold) {
        return std::string(ToString(Judge(ft, ft_check, threshold)));
      },
      py::arg("ft"), py::arg("ft_check"), py::arg("threshold"),
      "The one success rule (Judge, core/problem_interface.h) on two verification figures: 'success', "
      "'marginal' (they straddle the threshold) or 'failure'; a NaN ft_check means there is none.");
  m.def("load_instance", &LoadCaseOrInstance, py::arg("suite_path"), py::arg("name"),
        "The Case of one instance of a suite file (e.g. 'targets#3'), as `simulate SUITE --instance NAME` "
        "runs it; an empty name loads suite_path as a case file.");
  m.def(
      "draw_uniform_start", [](uint64_t seed, const Problem& p) { return ToArray(DrawUniformStart(seed, p.bounds())); },
      py::arg("seed"), py::arg("problem"),
      "The seeded start a local method gets in a run with this seed (DrawUniformStart).");
  m.def("run_seed", &RunSeed, py::arg("suite"), py::arg("case"), py::arg("instance"), py::arg("label"),
        py::arg("repetition"), "The seed of one suite run: the C++ runner's RunSeed.");
  m.def(
      "run_list",
      [](const Suite& s) {
        py::list out;
        for (const RunSpec& r : MakeRunList(s))
          out.append(py::dict(py::arg("run") = r.index, py::arg("instance") = r.instance,
                              py::arg("variant") = r.variant, py::arg("repetition") = r.repetition,
                              py::arg("seed") = r.seed));
        return out;
      },
      py::arg("suite"), "The suite's run list with each run's seed, as the C++ runner makes it.");
  m.def(
      "free_control",
      [](const Case& c, const std::string& objective, double tf, double umax, int knots, int max_knots,
         std::optional<std::vector<double>> start_theta, const std::string& hessian, double regularisation,
         bool polish) {
        FreeControlRequest r;
        r.time_regularisation = regularisation;
        r.polish = polish;
        r.objective = CollocationObjectiveFromString(objective);
        r.tf_s = tf;
        r.umax_nm = umax;
        r.intervals = knots;
        r.max_intervals = max_knots;
        r.fourier_theta = std::move(start_theta);
        r.hessian = hessian;
        py::gil_scoped_release release;
        const FreeControlResult result = SolveFreeControl(c, r);
        py::gil_scoped_acquire gil;
        py::dict out = ToPython(result.Json(c, r)).cast<py::dict>();
        out["controls_csv"] = result.ControlsCsv();
        return out;
      },
      py::arg("case"), py::arg("objective"), py::arg("tf") = 0.0, py::arg("umax") = 0.0, py::arg("knots") = 100,
      py::arg("max_knots") = 1600, py::arg("start_theta") = py::none(), py::arg("hessian") = "auto",
      py::arg("regularisation") = FreeControlRequest::kDefaultTimeRegularisation, py::arg("polish") = true,
      "The free-control optimum of a case (experiments/optimal/free_control.h), as `pendubench optimal` "
      "computes it: objective 'effort' (at fixed tf), 'time' (under |u| <= umax) or 'feasible'; start_theta: "
      "a Fourier solution's free parameters to start from; regularisation: the time objective's smallest "
      "effort weight (0: none); polish: shooting polish where the interpolant misses eps0. Returns the report of "
      "`optimal --json` as a dict, "
      "with the torques as controls_csv; success is both CVODES figures at or below eps0.");
}

}  // namespace pendubench::python

PYBIND11_MODULE(_pendubench, m) {
  using namespace pendubench;
  using namespace pendubench::python;
  m.doc() = "pendubench: the C++ Pendubot steering problems, counted and verified";
  py::register_exception<CaseError>(m, "CaseError", PyExc_ValueError);
  py::register_exception<OptionError>(m, "OptionError", PyExc_ValueError);
  BindCase(m);
  BindProblem(m);
  BindObjective(m);
  BindResult(m);
  BindSuite(m);
  BindSuiteRunner(m);
}
