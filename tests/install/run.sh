#!/usr/bin/env bash
# Installs the build into a temporary prefix, checks that the installed headers are the public ones
# and closed under their includes (every "dir/file.h" a header includes is installed too, and no
# internal header is), builds tests/install/consumer against the installed package with
# find_package(pendubench), and runs it on Case A.
set -euo pipefail
build=$1 source=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
inc=$tmp/prefix/include/pendubench
missing=0
while IFS= read -r header; do
  for dep in $(sed -n 's/^#include "\(\(core\|optimizers\|experiments\)\/[^"]*\)".*/\1/p' "$header"); do
    if [ ! -f "$inc/$dep" ]; then
      echo "installed ${header#$inc/} includes $dep, which is not installed" >&2
      missing=1
    fi
  done
done < <(find "$inc" -name '*.h')
for internal in core/batch_lanes.h optimizers/ipopt_common.h optimizers/ipopt_adapter.h \
                experiments/cli/commands.h experiments/suite/scheduler.h experiments/suite/folder.h; do
  if [ -e "$inc/$internal" ]; then
    echo "internal header $internal is installed" >&2
    missing=1
  fi
done
[ "$missing" = 0 ]
cmake -S "$source/tests/install/consumer" -B "$tmp/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/consumer" >/dev/null
"$tmp/consumer/consumer" "$source/experiments/cases/case_a.toml"
