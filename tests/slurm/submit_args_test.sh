#!/usr/bin/env bash
# scripts/slurm/submit refuses bad arguments with exit 2 and one line naming what is wrong, before it
# creates anything or calls sbatch (a stand-in here, so this runs without a cluster):
#   tests/slurm/submit_args_test.sh BINARY SOURCE_DIR
set -euo pipefail
binary=$(realpath "${1:?usage: submit_args_test.sh BINARY SOURCE_DIR}")
source_dir=$(realpath "${2:?usage: submit_args_test.sh BINARY SOURCE_DIR}")
submit=$source_dir/scripts/slurm/submit
suite=$source_dir/experiments/suites/smoke.toml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
touch "$tmp/a-file"
# A stand-in sbatch that notes any call: no refused submit may reach SLURM.
mkdir "$tmp/bin"
printf '#!/bin/sh\necho called >>"%s"\nexit 1\n' "$tmp/sbatch-called" >"$tmp/bin/sbatch"
chmod +x "$tmp/bin/sbatch"
export PATH=$tmp/bin:$PATH

failures=0 cases=0
# expect "MESSAGE FRAGMENT" ARGS...   (PENDUBENCH_BINARY is the build's unless the case sets BIN)
expect() {
  local fragment=$1 rc=0 err
  shift
  cases=$((cases + 1))
  err=$(cd "$tmp" && PENDUBENCH_BINARY=${BIN:-$binary} "$submit" "$@" 2>&1 >/dev/null) || rc=$?
  if ((rc != 2)) || [[ "$err" != *"$fragment"* ]] || (($(wc -l <<<"$err") != 1)); then
    echo "FAIL: submit $* -> exit $rc, stderr: $err (wanted exit 2 and one line with '$fragment')" >&2
    failures=$((failures + 1))
  fi
}
expect "expected SUITE.toml OUT_DIR N, got 0" 
expect "expected SUITE.toml OUT_DIR N, got 2" "$suite" "$tmp/out"
expect "N (the number of shards) is '0'" "$suite" "$tmp/out" 0
expect "N (the number of shards) is '4x'" "$suite" "$tmp/out" 4x
expect "N (the number of shards) is '-3'" "$suite" "$tmp/out" -3
expect "--cpus-per-task is '0'" "$suite" "$tmp/out" 4 --cpus-per-task=0
expect "--cpus-per-task is 'two'" "$suite" "$tmp/out" 4 -c two
expect "-c needs a value" "$suite" "$tmp/out" 4 -c
expect "option '--array=1-3' is set by this script" "$suite" "$tmp/out" 4 --array=1-3
expect "option '--output' is set by this script" "$suite" "$tmp/out" 4 --output x.log
expect "option '--dependency=afterok:1' is set by this script" "$suite" "$tmp/out" 4 --dependency=afterok:1
expect "SUITE.toml '$tmp/none.toml' is not a readable file" "$tmp/none.toml" "$tmp/out" 4
expect "SUITE.toml '$tmp' is not a readable file" "$tmp" "$tmp/out" 4
expect "OUT_DIR '$tmp/a-file' exists and is not a directory" "$suite" "$tmp/a-file" 4
expect "contains '%'" "$suite" "$tmp/out-%j" 4
BIN=$tmp/none expect "the binary '$tmp/none' is not an executable file" "$suite" "$tmp/out" 4
BIN=$tmp/a-file expect "the binary '$tmp/a-file' is not an executable file" "$suite" "$tmp/out" 4
[[ ! -e "$tmp/sbatch-called" ]] || { echo "FAIL: a refused submit called sbatch" >&2; failures=$((failures + 1)); }
[[ ! -e "$tmp/out" ]] || { echo "FAIL: a refused submit created $tmp/out" >&2; failures=$((failures + 1)); }

cases=$((cases + 1))
if ! help=$("$submit" --help) || [[ "$help" != usage:* || "$help" != *--cpus-per-task* ]]; then
  echo "FAIL: submit --help did not print the usage with exit 0" >&2
  failures=$((failures + 1))
fi
echo "$((cases - failures)) passed, $failures failed"
((failures == 0))
