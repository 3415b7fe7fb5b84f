"""scipy.optimize methods as pendubench optimizers f(objective, context).

Each evaluates only through the Objective, so its cost is counted as for the C++ optimizers: a
value is one rollout, an exact gradient or Jacobian one derivative rollout (n + 1). The budget
governs: scipy's own iteration limits are set out of reach and the Objective raises
pendubench.RunStopped once the budget is spent or the target (eps0) reached, which ends the run.
Local methods (takes_start = True) start from context.start: the run's seeded uniform point of the
box in a suite, as the C++ local methods do, or the midpoint when run by hand without one. Seeded
methods draw from numpy's Generator seeded with the run's seed. DIRECT and SHGO read no seed
(seed_independent = True): a suite runs them once per instance, since their repetitions would be
copies of one run.

    differential_evolution  DE/rand/1/bin, population 15 n, batched through fitness_batch, no polish
    dual_annealing          generalised simulated annealing with its L-BFGS-B local search
    direct                  DIRECT-L (locally biased), the same method as nlopt.gn_direct_l
    shgo                    simplicial homology global optimisation, SLSQP local searches on the
                            exact gradient
    least_squares           trust-region reflective on the residual r (|r|^2 = ft) with the exact
                            Jacobian, bounded
    slsqp                   SLSQP: min ft subject to the terminal equalities c(theta) = 0, exact
                            gradients, bounded
    trust_constr            trust-constr: the same constrained problem, BFGS Hessian approximations

The constrained methods keep the linearly independent rows of dc/dtheta at the start (the four
terminal conditions of the Pendubot have rank 3), as nlopt.ld_slsqp.eq does, and pay one
derivative rollout for that check.
"""
import numpy as np
import scipy
import scipy.linalg
import scipy.optimize as so

import pendubench

_OUT_OF_REACH = 10 ** 9  # iteration limits the budget always ends first


def _start(objective, context):
    lower, upper = objective.bounds
    return np.array(context.start, dtype=float) if context.start is not None else 0.5 * (lower + upper)


def _box(objective):
    lower, upper = objective.bounds
    return list(zip(lower, upper))


def _outcome(result, converged=True):
    status = "converged" if converged and result.success else "stalled"
    return {"status": status, "message": f"scipy {scipy.__version__}: {result.message}",
            "backend_code": int(getattr(result, "status", 0) or 0)}


class _Memo:
    """One evaluation per point and kind: the value, or the value with its derivative."""

    def __init__(self, objective):
        self.objective = objective
        self.x_res = self.x_jac = self.x_con = self.x_cjac = None

    def residual(self, x):
        if self.x_jac is not None and np.array_equal(x, self.x_jac):
            return self.r_jac
        if self.x_res is None or not np.array_equal(x, self.x_res):
            self.x_res, self.r = np.array(x), self.objective.residual(x)
        return self.r

    def jacobian(self, x):
        if self.x_jac is None or not np.array_equal(x, self.x_jac):
            self.x_jac = np.array(x)
            self.r_jac, self.j = self.objective.jacobian(x)
        return self.j

    def ft(self, x):
        r = self.residual(x)
        value = float(r @ r)
        return value if np.isfinite(value) else 1e30

    def gradient(self, x):
        j = self.jacobian(x)
        g = 2.0 * j.T @ self.r_jac
        return np.where(np.isfinite(g), g, 0.0)

    def constraints(self, x):
        if self.x_cjac is not None and np.array_equal(x, self.x_cjac):
            return self.c_jac
        if self.x_con is None or not np.array_equal(x, self.x_con):
            self.x_con, self.c = np.array(x), self.objective.constraints(x)
        return self.c

    def constraint_jacobian(self, x):
        if self.x_cjac is None or not np.array_equal(x, self.x_cjac):
            self.x_cjac = np.array(x)
            self.c_jac, self.cj = self.objective.constraint_jacobian(x)
        return self.cj


def _independent_rows(jacobian, tol=1e-6):
    """Rows of a constraint Jacobian kept by a pivoted QR of its transpose, in their order."""
    if not np.all(np.isfinite(jacobian)):
        return list(range(jacobian.shape[0]))
    _, r, pivots = scipy.linalg.qr(jacobian.T, pivoting=True, mode="economic")
    d = np.abs(np.diag(r))
    rank = int(np.sum(d > tol * max(d[0], 1e-300))) if d.size else 0
    return sorted(pivots[:max(rank, 1)].tolist())


def differential_evolution(objective, context):
    def batch(x):  # vectorized: x has shape (n, S)
        return objective.fitness_batch(np.ascontiguousarray(np.atleast_2d(x.T)))
    result = so.differential_evolution(batch, _box(objective), seed=np.random.default_rng(context.seed),
                                       maxiter=_OUT_OF_REACH, tol=0, atol=0, polish=False,
                                       vectorized=True, updating="deferred")
    return _outcome(result)


def dual_annealing(objective, context):
    memo = _Memo(objective)
    result = so.dual_annealing(memo.ft, _box(objective), seed=np.random.default_rng(context.seed),
                               maxiter=_OUT_OF_REACH, maxfun=_OUT_OF_REACH)
    return _outcome(result, converged=False)


def direct(objective, context):
    # scipy 1.10's DIRECT loses an exception raised by the function (SystemError), so RunStopped is
    # caught here and answered with f_min, which ends DIRECT at once; the Objective counts nothing
    # after the stop, and the exception is raised again below.
    stopped = []

    def fitness(x):
        if stopped:
            return -1.0
        try:
            return objective.fitness(x)
        except pendubench.RunStopped as e:
            stopped.append(e)
            return -1.0
    # DIRECT allocates for maxfun points up front: the budget, not an out-of-reach limit.
    maxfun = int(min(objective.remaining_cost, 10 ** 6))
    result = so.direct(fitness, _box(objective), maxfun=maxfun, maxiter=maxfun, locally_biased=True,
                       vol_tol=0, len_tol=0, f_min=-1.0)
    if stopped:
        raise stopped[0]
    return _outcome(result, converged=False)


def shgo(objective, context):
    memo = _Memo(objective)
    result = so.shgo(memo.ft, _box(objective), iters=_OUT_OF_REACH, sampling_method="simplicial",
                     minimizer_kwargs={"method": "SLSQP", "jac": memo.gradient})
    return _outcome(result, converged=False)


def least_squares(objective, context):
    memo = _Memo(objective)
    lower, upper = objective.bounds
    result = so.least_squares(memo.residual, _start(objective, context), jac=memo.jacobian, bounds=(lower, upper),
                              method="trf", ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=_OUT_OF_REACH)
    return _outcome(result)


def _equality(objective, x0):
    memo = _Memo(objective)
    rows = _independent_rows(memo.constraint_jacobian(x0))
    return memo, rows


def slsqp(objective, context):
    x0 = _start(objective, context)
    memo, rows = _equality(objective, x0)
    constraint = {"type": "eq", "fun": lambda x: memo.constraints(x)[rows],
                  "jac": lambda x: memo.constraint_jacobian(x)[rows]}
    result = so.minimize(memo.ft, x0, jac=memo.gradient, method="SLSQP", bounds=_box(objective),
                         constraints=[constraint], options={"maxiter": _OUT_OF_REACH, "ftol": 1e-15})
    return _outcome(result)


def trust_constr(objective, context):
    x0 = _start(objective, context)
    memo, rows = _equality(objective, x0)
    constraint = so.NonlinearConstraint(lambda x: memo.constraints(x)[rows], 0.0, 0.0,
                                        jac=lambda x: memo.constraint_jacobian(x)[rows], hess=so.BFGS())
    lower, upper = objective.bounds
    result = so.minimize(memo.ft, x0, jac=memo.gradient, hess=so.BFGS(), method="trust-constr",
                         bounds=so.Bounds(lower, upper), constraints=[constraint],
                         options={"maxiter": _OUT_OF_REACH, "gtol": 1e-15, "xtol": 1e-15})
    return _outcome(result)


# The labels --scipy uses; the local adapters take the run's start.
ADAPTERS = {
    "scipy.differential_evolution": differential_evolution,
    "scipy.dual_annealing": dual_annealing,
    "scipy.direct": direct,
    "scipy.shgo": shgo,
    "scipy.least_squares": least_squares,
    "scipy.slsqp": slsqp,
    "scipy.trust_constr": trust_constr,
}
for _local in (least_squares, slsqp, trust_constr):
    _local.takes_start = True
for _fixed in (direct, shgo):
    _fixed.seed_independent = True
