// pendubench.Objective: core/objective.h for Python. Every evaluation goes through the C++
// Objective, so counts, budget, best point and trace are exactly those of a C++ run (a Jacobian is
// charged n + 1 rollouts).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>
#include <string>
#include <vector>

#include "python/arrays.h"
#include "python/objective_handle.h"

namespace pendubench::python {
namespace {

// Refuses an evaluation once the run is over; called with the handle's mutex held.
void CheckRunning(const Objective& o) {
  if (!o.Stop()) return;
  std::string why = ToString(o.stop_reason());
  if (o.stop_reason() == StopReason::kCostExhausted)
    why += " (cost " + std::to_string(o.cost()) + " of " +
           std::to_string(o.phase_cost_limit() > 0 ? o.phase_cost_limit() : o.budget().max_cost) + ")";
  throw RunStopped("the run is over: " + why);
}

// Runs fn(objective) with the GIL released and the handle locked, after the stop check.
template <class Fn>
auto Locked(ObjectiveHandle& h, Fn fn) {
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(h.mu);
  Objective& o = h.Get();
  CheckRunning(o);
  return fn(o);
}

// Reads the Objective's state under its mutex (the GIL may stay held: a computing call never needs
// the GIL while it holds the mutex).
template <class Fn>
auto Read(ObjectiveHandle& h, Fn fn) {
  std::lock_guard<std::mutex> lock(h.mu);
  return fn(h.Get());
}

py::handle g_run_stopped;

}  // namespace

py::handle RunStoppedType() { return g_run_stopped; }

void BindObjective(py::module_& m) {
  auto& run_stopped = py::register_exception<RunStopped>(m, "RunStopped");
  run_stopped.doc() = "Raised by an Objective's evaluations once the run's budget is spent or its target reached.";
  g_run_stopped = run_stopped;

  py::class_<ObjectiveHandle>(m, "Objective", R"(One run's only door to a problem (core/objective.h).

Counts rollouts and derivative rollouts (a Jacobian is charged n + 1), enforces the budget, keeps the
best point and the anytime trace. Once the budget is spent or the target reached, every evaluation
raises pendubench.RunStopped (the evaluation that crosses the limit still runs). Thread-safe: calls
are serialised, with the GIL released while C++ computes.)")
      .def(py::init([](py::object problem, long max_cost, double max_wall_s, double target_ft, int threads) {
             const Problem& p = problem.cast<const Problem&>();
             auto h = std::make_unique<ObjectiveHandle>();
             if (threads > 1) h->pool = std::make_unique<ThreadPool>(threads);
             h->owned = std::make_unique<Objective>(p, Budget{max_cost, max_wall_s, target_ft}, h->pool.get());
             h->objective = h->owned.get();
             h->problem = problem;
             return h;
           }),
           py::arg("problem"), py::arg("max_cost") = 0, py::arg("max_wall_s") = 0.0, py::arg("target_ft") = 0.0,
           py::arg("threads") = 1,
           "max_cost: rollouts + (n + 1) derivative rollouts, 0 unlimited; target_ft: stop once best ft <= it "
           "and the reference confirms that point, 0 never; threads: for fitness_batch")
      .def_property_readonly(
          "problem", [](ObjectiveHandle& h) { return h.problem; },
          "the problem (None for a suite run's Objective: evaluate through the Objective)")
      .def_property_readonly("dimension", [](ObjectiveHandle& h) { return h.Get().dimension(); })
      .def_property_readonly("bounds",
                             [](ObjectiveHandle& h) {
                               const Bounds b = h.Get().bounds();
                               return py::make_tuple(ToArray(b.lower), ToArray(b.upper));
                             })
      .def_property_readonly("num_residuals", [](ObjectiveHandle& h) { return h.Get().problem().num_residuals(); })
      .def_property_readonly("num_constraints", [](ObjectiveHandle& h) { return h.Get().problem().num_constraints(); })
      .def_property_readonly("eps0", [](ObjectiveHandle& h) { return h.Get().problem().eps0(); })
      .def(
          "fitness",
          [](ObjectiveHandle& h, const Vector& theta) {
            const auto t = ThetaSpan(theta, h.Get().dimension());
            return Locked(h, [&](Objective& o) { return o.Evaluate(t); });
          },
          py::arg("theta"), "ft; one rollout")
      .def(
          "fitness_batch",
          [](ObjectiveHandle& h, const Vector& thetas) {
            const int n = h.Get().dimension();
            if (thetas.ndim() != 2 || thetas.shape(1) != n)
              throw py::value_error("thetas: expected a (k, " + std::to_string(n) + ") array");
            const py::ssize_t k = thetas.shape(0);
            std::vector<std::vector<double>> points(k);
            for (py::ssize_t i = 0; i < k; ++i) points[i].assign(thetas.data(i, 0), thetas.data(i, 0) + n);
            std::vector<double> ft(k);
            Locked(h, [&](Objective& o) {
              o.EvaluateBatch(points, ft);
              return 0;
            });
            return ToArray(ft);
          },
          py::arg("thetas"), "ft of each row of a (k, n) array; k rollouts, over the Objective's threads")
      .def(
          "residual",
          [](ObjectiveHandle& h, const Vector& theta) {
            const auto t = ThetaSpan(theta, h.Get().dimension());
            std::vector<double> r(h.Get().problem().num_residuals());
            Locked(h, [&](Objective& o) { return o.Residuals(t, r); });
            return ToArray(r);
          },
          py::arg("theta"), "r with |r|^2 = ft (NaN on failure); one rollout")
      .def(
          "jacobian",
          [](ObjectiveHandle& h, const Vector& theta) {
            const int n = h.Get().dimension(), m = h.Get().problem().num_residuals();
            const auto t = ThetaSpan(theta, n);
            std::vector<double> r(m), j(static_cast<size_t>(m) * n);
            Locked(h, [&](Objective& o) { return o.Jacobian(t, r, j); });
            return py::make_tuple(ToArray(r), Matrix(j, m, n));
          },
          py::arg("theta"), "(r, dr/dtheta); one derivative rollout, charged n + 1")
      .def(
          "constraints",
          [](ObjectiveHandle& h, const Vector& theta) {
            const auto t = ThetaSpan(theta, h.Get().dimension());
            std::vector<double> c(h.Get().problem().num_constraints());
            const bool ok = Locked(h, [&](Objective& o) { return o.Constraints(t, c); });
            if (!ok) std::fill(c.begin(), c.end(), std::numeric_limits<double>::quiet_NaN());
            return ToArray(c);
          },
          py::arg("theta"), "terminal equality constraints (NaN on failure); one rollout")
      .def(
          "constraint_jacobian",
          [](ObjectiveHandle& h, const Vector& theta) {
            const int n = h.Get().dimension(), m = h.Get().problem().num_constraints();
            const auto t = ThetaSpan(theta, n);
            std::vector<double> c(m), j(static_cast<size_t>(m) * n);
            const bool ok = Locked(h, [&](Objective& o) { return o.ConstraintJacobian(t, c, j); });
            if (!ok) std::fill(c.begin(), c.end(), std::numeric_limits<double>::quiet_NaN());
            return py::make_tuple(ToArray(c), Matrix(j, m, n));
          },
          py::arg("theta"), "(c, dc/dtheta); one derivative rollout, charged n + 1")
      .def_property_readonly(
          "stop", [](ObjectiveHandle& h) { return Read(h, [](Objective& o) { return o.Stop(); }); },
          "True once the budget is spent or the target reached")
      .def_property_readonly("stop_reason",
                             [](ObjectiveHandle& h) {
                               return Read(h, [](Objective& o) { return std::string(ToString(o.stop_reason())); });
                             })
      .def_property_readonly(
          "remaining_cost", [](ObjectiveHandle& h) { return Read(h, [](Objective& o) { return o.remaining_cost(); }); })
      .def_property_readonly("rollouts",
                             [](ObjectiveHandle& h) { return Read(h, [](Objective& o) { return o.rollouts(); }); })
      .def_property_readonly(
          "derivative_rollouts",
          [](ObjectiveHandle& h) { return Read(h, [](Objective& o) { return o.derivative_rollouts(); }); })
      .def_property_readonly(
          "cost", [](ObjectiveHandle& h) { return Read(h, [](Objective& o) { return o.cost(); }); },
          "rollouts + (n + 1) derivative rollouts")
      .def_property_readonly("derivative_weight", [](ObjectiveHandle& h) { return h.Get().derivative_weight(); })
      .def_property_readonly("wall_s",
                             [](ObjectiveHandle& h) { return Read(h, [](Objective& o) { return o.wall_s(); }); })
      .def_property_readonly("best_ft",
                             [](ObjectiveHandle& h) -> py::object {
                               std::lock_guard<std::mutex> lock(h.mu);
                               if (!h.Get().has_best()) return py::none();
                               return py::float_(h.Get().best_ft());
                             })
      .def_property_readonly("best_theta",
                             [](ObjectiveHandle& h) -> py::object {
                               std::lock_guard<std::mutex> lock(h.mu);
                               if (!h.Get().has_best()) return py::none();
                               return ToArray(h.Get().best_theta());
                             })
      .def_property_readonly(
          "trace",
          [](ObjectiveHandle& h) {
            std::lock_guard<std::mutex> lock(h.mu);
            const auto& tr = h.Get().trace();
            const auto k = static_cast<py::ssize_t>(tr.size());
            py::array_t<long> rollouts(k), derivative(k), cost(k);
            py::array_t<double> wall(k), ft(k);
            for (py::ssize_t i = 0; i < k; ++i) {
              rollouts.mutable_at(i) = tr[i].rollouts;
              derivative.mutable_at(i) = tr[i].derivative_rollouts;
              cost.mutable_at(i) = tr[i].cost;
              wall.mutable_at(i) = tr[i].wall_s;
              ft.mutable_at(i) = tr[i].ft;
            }
            py::dict d;
            d["rollouts"] = rollouts;
            d["derivative_rollouts"] = derivative;
            d["cost"] = cost;
            d["ft"] = ft;
            d["wall_s"] = wall;
            return d;
          },
          "the anytime trace (improvements of at least 10%) as a dict of arrays: rollouts, "
          "derivative_rollouts, cost, ft, wall_s");
}

}  // namespace pendubench::python
