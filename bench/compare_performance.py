#!/usr/bin/python3
"""Reads results/performance/bench.json (Google Benchmark, medians of repetitions) and scipy.json
(bench/baselines/scipy_fitness.py) from one run; prints the headline figures and the ratio to scipy,
and writes comparison.md, comparison.json and scaling.md next to them."""
import json
import os
import re
import sys

UNIT_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def load_medians(path):
    with open(path) as f:
        data = json.load(f)
    rows = {}
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"])
        b["cpu_us"] = b["cpu_time"] * UNIT_US[b["time_unit"]]
        b["real_us"] = b["real_time"] * UNIT_US[b["time_unit"]]
        rows[name] = b
    return data["context"], rows


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "results/performance"
    context, b = load_medians(os.path.join(out, "bench.json"))
    with open(os.path.join(out, "scipy.json")) as f:
        scipy = json.load(f)

    fit, jac = b["BM_FitnessCaseA"], b["BM_JacobianCaseA"]
    pso1, pso2 = b["BM_PsoGenerationCaseA/1/real_time"], b["BM_PsoGenerationCaseA/2/real_time"]
    st1, st2 = b["BM_SuiteThroughput/real_time/threads:1"], b["BM_SuiteThroughput/real_time/threads:2"]
    res = {
        "load_avg": context.get("load_avg"),
        "num_cpus": context.get("num_cpus"),
        "fitness": {"cpu_us": fit["cpu_us"], "real_us": fit["real_us"], "terminal_err": fit["terminal_err"],
                    "steps": fit["steps"], "allocs_per_iter": fit["allocs_per_iter"], "ft": fit["ft"]},
        "jacobian": {"cpu_us": jac["cpu_us"], "terminal_err": jac["terminal_err"],
                     "ratio_to_fitness": jac["cpu_us"] / fit["cpu_us"], "allocs_per_iter": jac["allocs_per_iter"]},
        "verify": {"cpu_us": b["BM_VerifyCaseA"]["cpu_us"], "terminal_err": b["BM_VerifyCaseA"]["terminal_err"],
                   "ratio_to_fitness": b["BM_VerifyCaseA"]["cpu_us"] / fit["cpu_us"],
                   "ft_rel_diff": b["BM_VerifyCaseA"]["ft_rel_diff"],
                   # each reference method alone at the case's tolerances (BM_VerifyCaseAMethod/0..2)
                   "method": {name: {"cpu_us": b[f"BM_VerifyCaseAMethod/{i}"]["cpu_us"],
                                     "terminal_err": b[f"BM_VerifyCaseAMethod/{i}"]["terminal_err"]}
                              for i, name in enumerate(("bdf", "adams", "rk78"))}},
        "pso_generation": {"threads1_us": pso1["real_us"], "threads2_us": pso2["real_us"],
                           "speedup": pso1["real_us"] / pso2["real_us"],
                           "efficiency": pso1["real_us"] / pso2["real_us"] / 2,
                           "terminal_err_median": pso1["terminal_err"], "terminal_err_max": pso1["terminal_err_max"],
                           "allocs_per_iter_2threads": pso2["allocs_per_iter"]},
        "suite_throughput": {"threads1_per_s": st1["items_per_second"], "threads2_per_s": st2["items_per_second"],
                             "speedup": st2["items_per_second"] / st1["items_per_second"],
                             "efficiency": st2["items_per_second"] / st1["items_per_second"] / 2},
        "ceres_solve": {"cpu_ms": b["BM_CeresSolveCaseA"]["cpu_us"] / 1e3,
                        "terminal_err": b["BM_CeresSolveCaseA"]["terminal_err"],
                        "verified_ft": b["BM_CeresSolveCaseA"]["verified_ft"],
                        "iterations": b["BM_CeresSolveCaseA"]["iterations"]},
        "scipy": {},
        "batch": {},
    }
    # SIMD batches (core/batch.h): CPU us per point = 1 / items_per_second, against the scalar fitness.
    for name, r in b.items():
        m = re.match(r"BM_FitnessBatchCaseA/(\d)/(\d+)$", name)
        if m and "items_per_second" in r:
            per_point = 1e6 / r["items_per_second"]
            res["batch"][f"{r.get('label', m.group(1))}/{m.group(2)}"] = {
                "points": int(m.group(2)), "lanes": r["lanes"], "cpu_us_per_point": per_point,
                "ratio_to_scalar_fitness": per_point / fit["cpu_us"],
                "max_rel_diff_vs_scalar": r["max_rel_diff_vs_scalar"], "terminal_err_median": r["terminal_err"]}
    # The same for the three-link chain (joint 2 passive), against its scalar fitness.
    res["chain_batch"] = {}
    fit3 = b.get("BM_FitnessThreeLink")
    for name, r in b.items():
        m = re.match(r"BM_FitnessBatchThreeLink/(\d)/(\d+)$", name)
        if m and fit3 and "items_per_second" in r:
            per_point = 1e6 / r["items_per_second"]
            res["chain_batch"][f"{r.get('label', m.group(1))}/{m.group(2)}"] = {
                "points": int(m.group(2)), "lanes": r["lanes"], "cpu_us_per_point": per_point,
                "scalar_fitness_cpu_us": fit3["cpu_us"], "ratio_to_scalar_fitness": per_point / fit3["cpu_us"],
                "max_rel_diff_vs_scalar": r["max_rel_diff_vs_scalar"]}
    psob1 = b.get("BM_PsoGenerationBatchCaseA/1/real_time")
    if psob1:
        res["pso_generation"]["batch_threads1_cpu_us"] = psob1["cpu_us"]
        res["pso_generation"]["scalar_threads1_cpu_us"] = pso1["cpu_us"]
        res["pso_generation"]["batch_speedup_threads1_cpu"] = pso1["cpu_us"] / psob1["cpu_us"]
        res["pso_generation"]["batch_speedup_threads1_wall"] = pso1["real_us"] / psob1["real_us"]
        res["pso_generation"]["batch_path"] = psob1.get("label", "")
    scipy_ft = {m: s["ft"] for m, s in scipy["methods"].items()}
    for m, s in scipy["methods"].items():
        res["scipy"][m] = {"cpu_us": s["cpu_us_per_eval"], "real_us": s["us_per_eval"], "terminal_err": s["terminal_err"],
                           "rtol": s["rtol"], "atol": s["atol"], "nfev": s["nfev"],
                           "ratio_scipy_over_ours": s["cpu_us_per_eval"] / fit["cpu_us"]}
    best_scipy = min(s["cpu_us"] for s in res["scipy"].values()) if res["scipy"] else None
    for v in res["batch"].values():
        v["ratio_fastest_scipy_over_batch"] = best_scipy / v["cpu_us_per_point"] if best_scipy else None
    with open(os.path.join(out, "comparison.json"), "w") as f:
        json.dump(res, f, indent=2)

    L = []
    L.append("# Case A fitness: pendubench against scipy solve_ivp (one run)\n")
    L.append(f"Machine: {res['num_cpus']} CPUs, load average during the benchmark run {res['load_avg']}. "
             "Times are medians of 5 repetitions; ours is CPU time per evaluation (Google Benchmark), "
             "scipy's CPU time per evaluation (time.process_time). terminal_err: max |x(tf) - x_ref(tf)| "
             "over (q1, q2, q1', q2') at the printed solution (eq. 24); our reference is CVODES at rtol 1e-13, "
             "scipy's DOP853 at rtol 1e-13.\n")
    L.append("| evaluator | setting | us per evaluation | terminal_err | ft | scipy / ours |")
    L.append("|---|---|---:|---:|---:|---:|")
    L.append(f"| pendubench fitness | DOP853 tableau, {fit['steps']:.0f} fixed steps | {fit['cpu_us']:.2f} | "
             f"{fit['terminal_err']:.1e} | {fit['ft']:.9e} | 1 |")
    for m, s in res["scipy"].items():
        L.append(f"| scipy solve_ivp {m} | rtol {s['rtol']:.1e}, atol {s['atol']:.1e} ({s['nfev']} f-evals) | "
                 f"{s['cpu_us']:.0f} | {s['terminal_err']:.1e} | {scipy_ft[m]:.9e} | {s['ratio_scipy_over_ours']:.0f} |")
    L.append("")
    L.append("| figure | value |")
    L.append("|---|---:|")
    L.append(f"| Jacobian (4 x 8, forward mode, one direction per SIMD lane) | {jac['cpu_us']:.2f} us = {res['jacobian']['ratio_to_fitness']:.2f} x fitness |")
    L.append(f"| heap allocations per fitness / Jacobian | {fit['allocs_per_iter']:.0f} / {jac['allocs_per_iter']:.0f} |")
    v = res["verify"]
    L.append(f"| verification (the pair at rtol 1e-12: CVODES Adams-Moulton + Runge-Kutta-Fehlberg 7(8); target <= 1 ms) | "
             f"{v['cpu_us']:.0f} us = {v['ratio_to_fitness']:.0f} x fitness, terminal_err {v['terminal_err']:.1e}, "
             f"the two ft {v['ft_rel_diff']:.1e} apart (relative) |")
    for name, what in (("bdf", "CVODES BDF alone (the reference before the pair)"), ("adams", "CVODES Adams-Moulton alone"),
                       ("rk78", "Runge-Kutta-Fehlberg 7(8) alone")):
        L.append(f"| {what}, rtol 1e-12 | {v['method'][name]['cpu_us']:.0f} us, terminal_err "
                 f"{v['method'][name]['terminal_err']:.1e} |")
    L.append(f"| PSO generation, 40 particles, 1 / 2 threads (wall) | {pso1['real_us']:.0f} / {pso2['real_us']:.0f} us: "
             f"speedup {res['pso_generation']['speedup']:.2f}, efficiency {res['pso_generation']['efficiency']:.2f} |")
    L.append(f"| suite throughput (independent streams), 1 / 2 threads | {st1['items_per_second']:.0f} / "
             f"{st2['items_per_second']:.0f} evals/s: speedup {res['suite_throughput']['speedup']:.2f}, "
             f"efficiency {res['suite_throughput']['efficiency']:.2f} |")
    L.append(f"| swarm terminal_err (40 uniform points in the bounds) | median {pso1['terminal_err']:.1e}, max {pso1['terminal_err_max']:.1e} |")
    L.append(f"| Ceres LM solve from the printed solution | {res['ceres_solve']['cpu_ms']:.2f} ms, "
             f"{res['ceres_solve']['iterations']:.0f} iterations, verified ft {res['ceres_solve']['verified_ft']:.1e}, "
             f"terminal_err {res['ceres_solve']['terminal_err']:.1e} |")
    if res["batch"]:
        L.append("\n## SIMD batches (one point per lane, one thread)\n")
        L.append("CPU us per point = 1 / items_per_second of `BM_FitnessBatchCaseA` (the swarm's fitness through "
                 "`SteeringProblem::FitnessBatch`), set against `BM_FitnessCaseA` above. max_rel_diff_vs_scalar: "
                 "largest |ft_lane - ft_scalar| / ft_scalar over the swarm.\n")
        L.append("| path | lanes | points | us per point | / scalar fitness | max_rel_diff_vs_scalar | "
                 "swarm terminal_err (median) | fastest scipy / batch |")
        L.append("|---|---:|---:|---:|---:|---:|---:|---:|")
        for key, v in res["batch"].items():
            L.append(f"| {key.split('/')[0]} | {v['lanes']:.0f} | {v['points']} | {v['cpu_us_per_point']:.2f} | "
                     f"{v['ratio_to_scalar_fitness']:.3f} (1/{1 / v['ratio_to_scalar_fitness']:.2f}) | "
                     f"{v['max_rel_diff_vs_scalar']:.1e} | {v['terminal_err_median']:.1e} | "
                     f"{v['ratio_fastest_scipy_over_batch']:.0f} |")
        if res["chain_batch"]:
            L.append("\nThree-link chain, joint 2 passive (`BM_FitnessBatchThreeLink` against `BM_FitnessThreeLink`, "
                     f"{next(iter(res['chain_batch'].values()))['scalar_fitness_cpu_us']:.2f} us):\n")
            L.append("| path | lanes | points | us per point | / scalar fitness | max_rel_diff_vs_scalar |")
            L.append("|---|---:|---:|---:|---:|---:|")
            for key, v in res["chain_batch"].items():
                L.append(f"| {key.split('/')[0]} | {v['lanes']:.0f} | {v['points']} | {v['cpu_us_per_point']:.2f} | "
                         f"{v['ratio_to_scalar_fitness']:.3f} (1/{1 / v['ratio_to_scalar_fitness']:.2f}) | "
                         f"{v['max_rel_diff_vs_scalar']:.1e} |")
        pg = res["pso_generation"]
        if "batch_speedup_threads1_cpu" in pg:
            L.append(f"\nPSO generation, 40 particles, 1 thread, point by point / batched ({pg['batch_path']}): "
                     f"{pg['scalar_threads1_cpu_us']:.0f} / {pg['batch_threads1_cpu_us']:.0f} us CPU, "
                     f"speedup {pg['batch_speedup_threads1_cpu']:.2f} (wall {pg['batch_speedup_threads1_wall']:.2f}).")
    text = "\n".join(L) + "\n"
    with open(os.path.join(out, "comparison.md"), "w") as f:
        f.write(text)
    print(text)

    # Scaling tables.
    S = ["# Scaling (medians, CPU time unless noted; from bench.json)\n"]
    S.append("## Cost against the number of harmonics D (default scheme and steps)\n")
    S.append("| D | parameters | fitness us | Jacobian us | Jacobian / fitness | terminal_err |")
    S.append("|---:|---:|---:|---:|---:|---:|")
    for d in range(1, 13):
        f_, j_ = b.get(f"BM_FitnessVsHarmonics/{d}"), b.get(f"BM_JacobianVsHarmonics/{d}")
        if f_ and j_:
            S.append(f"| {d} | {j_['parameters']:.0f} | {f_['cpu_us']:.2f} | {j_['cpu_us']:.2f} | "
                     f"{j_['cpu_us'] / f_['cpu_us']:.2f} | {f_['terminal_err']:.1e} |")
    S.append("\n## Cost and accuracy against the step count (Case A, printed solution)\n")
    S.append("| scheme | steps | stages | us per fitness | terminal_err |")
    S.append("|---|---:|---:|---:|---:|")
    for name, r in sorted(((k, v) for k, v in b.items() if k.startswith("BM_FitnessVsSteps")),
                          key=lambda kv: (kv[0].split("/")[0], kv[1]["steps"])):
        scheme = re.search(r"<(\w+)Scheme>", name).group(1).lower()
        S.append(f"| {scheme} | {r['steps']:.0f} | {r['stages']:.0f} | {r['cpu_us']:.2f} | {r['terminal_err']:.1e} |")
    S.append("\n## Reference integrator (CVODES, rtol 1e-12) against the horizon\n")
    S.append("| horizon s | us per run | energy drift after tf |")
    S.append("|---:|---:|---:|")
    for name, r in sorted(((k, v) for k, v in b.items() if k.startswith("BM_ReferenceVsHorizon")),
                          key=lambda kv: kv[1]["horizon_s"]):
        S.append(f"| {r['horizon_s']:.0f} | {r['cpu_us']:.0f} | {r['energy_drift']:.1e} |")
    S.append("\n## Parallel efficiency (wall time)\n")
    S.append("| workload | 1 thread | 2 threads | speedup | efficiency |")
    S.append("|---|---:|---:|---:|---:|")
    S.append(f"| PSO generation (Objective::EvaluateBatch, 40 particles) | {pso1['real_us']:.0f} us | {pso2['real_us']:.0f} us | "
             f"{res['pso_generation']['speedup']:.2f} | {res['pso_generation']['efficiency']:.2f} |")
    S.append(f"| independent streams (suite-style) | {st1['items_per_second']:.0f}/s | {st2['items_per_second']:.0f}/s | "
             f"{res['suite_throughput']['speedup']:.2f} | {res['suite_throughput']['efficiency']:.2f} |")
    S.append(f"\nLoad average during the run: {res['load_avg']} on {res['num_cpus']} CPUs.")
    with open(os.path.join(out, "scaling.md"), "w") as f:
        f.write("\n".join(S) + "\n")


if __name__ == "__main__":
    main()
