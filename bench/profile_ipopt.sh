#!/usr/bin/env bash
# Where the time of ipopt.shooting and ipopt.multiple_shooting goes: one `pendubench solve` of Case A
# (seed 2, budget 20000) each under callgrind (instructions by shared object, and inclusive counts of
# the parts named below), and the system calls of the same solve (strace -c). Writes OUT (default
# results/performance/ipopt_profile.md; LABEL names the build in it).   bench/profile_ipopt.sh   (BUILD=build)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BUILD:-build}/pendubench
out=${OUT:-results/performance/ipopt_profile.md}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# label, method and its options: the defaults, and multiple shooting with the L-BFGS term in one
# extended factorisation (limited_memory_aug_solver = extended, not the default).
for entry in "ipopt.shooting ipopt.shooting" "ipopt.multiple_shooting ipopt.multiple_shooting" \
  "ipopt.multiple_shooting.extended ipopt.multiple_shooting --set limited_memory_aug_solver=extended"; do
  read -r m method opts <<<"$entry"
  args=(solve experiments/cases/case_a.toml --optimizer "$method" $opts --seed 2 --budget 20000)
  valgrind --tool=callgrind --callgrind-out-file="$tmp/$m.cg" "$bin" "${args[@]}" --json >"$tmp/$m.json" 2>/dev/null
  callgrind_annotate --inclusive=no --threshold=100 "$tmp/$m.cg" >"$tmp/$m.self" 2>/dev/null
  callgrind_annotate --inclusive=yes --threshold=100 "$tmp/$m.cg" >"$tmp/$m.incl" 2>/dev/null
  strace -f -c -o "$tmp/$m.strace" "$bin" "${args[@]}" >/dev/null 2>&1
done
label=${LABEL:-"$bin, built from commit $(git rev-parse --short HEAD)"}
/usr/bin/python3 - "$tmp" "$label" >"$out" <<'PY'
import json, re, sys
tmp, label = sys.argv[1], sys.argv[2]
line_re = re.compile(r"^\s*([\d,]+) \([ \d.]+%\)\s+(.*?)\s+\[(.*)\]\s*$")
def rows(path):
    for line in open(path):
        m = line_re.match(line)
        if m: yield int(m.group(1).replace(",", "")), m.group(2), m.group(3)
def group(obj):
    for key, name in (("pendubench", "ours (rollouts, Jacobians, problem, CLI)"), ("libipopt", "Ipopt"),
                      ("mumps", "MUMPS"), ("gfortran", "MUMPS (gfortran runtime)"), ("libc.so", "libc (malloc, memcmp, getrusage)"),
                      ("libm.so", "libm (sin, cos)"), ("sundials", "SUNDIALS CVODES (verification)"), ("ld-linux", "dynamic loader")):
        if key in obj: return name
    return "other"
print("# Where the wall time of the Ipopt methods goes (one run of bench/profile_ipopt.sh)\n")
print(f"{label}. `pendubench solve experiments/cases/case_a.toml --optimizer METHOD --seed 2 --budget 20000` under")
print("(`.extended`: `--optimizer ipopt.multiple_shooting --set limited_memory_aug_solver=extended`)")
print("callgrind (user-space instructions of the whole process: start-up, search, verification) and strace -c.\n")
import os
for m in ("ipopt.shooting", "ipopt.multiple_shooting", "ipopt.multiple_shooting.extended"):
    if not os.path.exists(f"{tmp}/{m}.json"): continue  # a build without the option (LABEL's older builds)
    r = json.load(open(f"{tmp}/{m}.json"))
    total = sum(c for c, _, _ in rows(f"{tmp}/{m}.self"))
    by = {}
    for c, _, obj in rows(f"{tmp}/{m}.self"): by[group(obj)] = by.get(group(obj), 0) + c
    incl = {}
    for c, fn, _ in rows(f"{tmp}/{m}.incl"):
        for key, name in (("pendubench::Optimizer::Run(", "run contract (search + verification)"),
                          ("dmumps_c", "MUMPS calls (dmumps_c)"),
                          ("dmumps_compute_memory_save", "of which DMUMPS_COMPUTE_MEMORY_SAVE"),
                          ("pendubench::SteeringProblem::Verify(std::span<double const, 18446744073709551615ul>) const", "CVODES verification (target check and final)"),
                          ("Ipopt::IpoptApplication::IpoptApplication(bool", "Ipopt set-up: new application (option registration)"),
                          ("Ipopt::IpoptApplication::Initialize(std::string", "Ipopt set-up: Initialize (options)")):
            if fn.split(":", 1)[-1].startswith(key) or (key.startswith("dmumps") and key in fn):
                incl[name] = max(incl.get(name, 0), c)
    calls = {}
    for line in open(f"{tmp}/{m}.strace"):
        p = line.split()
        if len(p) >= 5 and p[-1] in ("getrusage", "brk", "mmap", "munmap"): calls[p[-1]] = int(p[3])
    print(f"## {m}\n")
    print(f"Status {r['status']}, success {r['success']}, cost {r['cost']} ({r['rollouts']} rollouts, "
          f"{r['derivative_rollouts']} derivative rollouts); {total / 1e6:.0f} M instructions, "
          f"{total / r['cost'] / 1e3:.0f} k per unit of cost.\n")
    print("| part (instructions by shared object, self) | M instructions | share |\n|---|---:|---:|")
    for name, c in sorted(by.items(), key=lambda kv: -kv[1]):
        print(f"| {name} | {c / 1e6:.0f} | {100 * c / total:.1f}% |")
    print("\n| part (inclusive) | M instructions | share |\n|---|---:|---:|")
    for name, c in incl.items():
        print(f"| {name} | {c / 1e6:.1f} | {100 * c / total:.1f}% |")
    print("\nSystem calls of the same solve: " + ", ".join(f"{k} {v}" for k, v in sorted(calls.items())) + ".\n")
PY
cat "$out"
