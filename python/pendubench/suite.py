"""Runs a suite file with Python optimizers through the C++ suite runner.

    python3 -m pendubench.suite SUITE --optimizer LABEL=MODULE:FUNCTION [--optimizer ...] [--scipy]
                                --out DIR [--jobs N] [--shard K/N] [--resume] [--quiet]

The suite's instances, repetitions and budget, the runs' seeds (a hash of suite, case, instance,
label and repetition), the random starts and the CVODES verification are the C++ runner's, and so
are the rows: OUT holds runs.csv, trace.csv and manifest.json in the C++ schema. Only the Python
variants run; their run indices follow the suite file's own runs, so `pendubench merge CPP_DIR OUT
--out MERGED` and `pendubench report MERGED` put them next to the C++ optimizers.

An optimizer is a function f(objective, context): it evaluates only through `objective` (a
pendubench.Objective: fitness, fitness_batch, residual, jacobian, constraints, constraint_jacobian),
may use context.seed and context.start, and returns None or a dict with status (a pendubench
status name such as "converged" or "stalled"), message, backend_code, backend_reason. A function
with the attribute `takes_start = True` is a local method: like the C++ ones it gets the run's
seeded uniform point of the box as context.start (DrawUniformStart); the others get None. Once the budget is spent or the
target reached the objective raises pendubench.RunStopped; letting it propagate ends the run
normally. Any other exception becomes a backend_error row and the sweep goes on.

--scipy adds every adapter of pendubench.scipy_optimizers under its label (scipy.*). Exit codes: 0 done, 2 bad input, 130 interrupted (Ctrl-C finishes the
running runs; --resume continues).
"""
import argparse
import os
import shlex
import sys

from . import _pendubench


def _pairs(values, flag):
    out = []
    for v in values:
        label, sep, rest = v.partition("=")
        if not sep or not label or not rest:
            raise ValueError(f"{flag} {v}: expected LABEL=VALUE")
        out.append((label, rest))
    return out


def variants_from_args(args):
    """(label, MODULE:FUNCTION) for each requested Python optimizer."""
    chosen = _pairs(args.optimizer, "--optimizer")
    if args.scipy:
        from . import scipy_optimizers
        chosen += [(label, f"pendubench.scipy_optimizers:{function.__name__}")
                   for label, function in scipy_optimizers.ADAPTERS.items()]
    return chosen


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m pendubench.suite",
                                     description="run a suite file with Python optimizers")
    parser.add_argument("suite", help="suite file (TOML)")
    parser.add_argument("--optimizer", action="append", default=[], metavar="LABEL=MODULE:FUNCTION",
                        help="a Python optimizer f(objective, context) under a label (repeatable)")
    parser.add_argument("--scipy", action="store_true", help="add every scipy adapter (labels scipy.*)")
    parser.add_argument("--out", default="", help="output folder (default: the suite's output)")
    parser.add_argument("--jobs", type=int, default=1, help="worker threads, one run each")
    parser.add_argument("--shard", default="1/1", help="K/N: only the runs with index %% N == K - 1")
    parser.add_argument("--resume", action="store_true", help="skip runs already complete in OUT/runs.csv")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = parser.parse_args(argv)
    command = "python3 -m pendubench.suite " + " ".join(shlex.quote(a) for a in (argv if argv is not None else sys.argv[1:]))
    # Optimizer modules are imported by name, as from the working directory.
    if "" not in sys.path and os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        variants = variants_from_args(args)
        outcome = _pendubench.run_suite(args.suite, variants, args.out, jobs=args.jobs, shard=args.shard,
                                        resume=args.resume, progress=not args.quiet, command_line=command)
    except (ValueError, _pendubench.CaseError, _pendubench.OptionError) as e:
        print(f"pendubench.suite: {e}", file=sys.stderr)
        return 2
    print(f"pendubench.suite: {outcome['finished']} runs finished ({outcome['unsuccessful']} unsuccessful, "
          f"{outcome['errors']} errors), {outcome['already_done']} already done, {outcome['shard_runs']} in shard "
          f"{args.shard}, {outcome['wall_s']:.1f} s; results in {outcome['out_dir']}", file=sys.stderr)
    return 130 if outcome["interrupted"] else 0


if __name__ == "__main__":
    sys.exit(main())
