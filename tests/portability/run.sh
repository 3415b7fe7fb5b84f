#!/usr/bin/env bash
# Portability of results: the portability suite run by two builds of pendubench (GCC and clang-14
# in CI, scripts/test) gives the same runs.csv and trace.csv in every column but the timing ones.
#   tests/portability/run.sh BINARY_A BINARY_B
set -euo pipefail
a=$1 b=$2
here="$(cd "$(dirname "$0")" && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$a" run "$here/suite.toml" --jobs 2 --quiet --out "$tmp/a"
"$b" run "$here/suite.toml" --jobs 2 --quiet --out "$tmp/b"
# Timing columns are the last two of runs.csv and the last of trace.csv (docs/file-formats.md);
# messages are quoted and may hold commas, so the columns are cut by a CSV reader.
strip() {
  /usr/bin/python3 -c 'import csv, sys
timing = int(sys.argv[2])
for row in csv.reader(open(sys.argv[1], newline="")):
    print(",".join(row[:len(row) - timing]))' "$1" "$2"
}
status=0
for f in runs.csv:2 trace.csv:1; do
  name=${f%%:*} timing=${f##*:}
  if ! diff <(strip "$tmp/a/$name" "$timing") <(strip "$tmp/b/$name" "$timing") >"$tmp/diff"; then
    echo "portability: $name differs between $a and $b:" >&2
    head -20 "$tmp/diff" >&2
    status=1
  fi
done
[ "$status" = 0 ] && echo "portability: $(($(wc -l <"$tmp/a/runs.csv") - 1)) runs, identical rows from $a and $b"
exit "$status"
