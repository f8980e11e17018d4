#!/usr/bin/env bash
# Did a generator change alter any result? Compares the shipped robots' generated headers of
# a git revision with the working tree's, bit for bit, on random states (every generated
# function; eval_robots.cpp, compare_main.cpp). For emitter changes that must only change the
# order or the form of the statements (codegen/README.md "Emission order").
#
#   tools/generated_bits/compare.sh [REV]     default REV: main
#
# Host build (c++ -O2 -ffp-contract=off, as the firmware's host reference); exit 0 when
# every value is identical, 1 when one differs (the first five are printed), 2 on bad input.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
rev="${1:-main}"
git -C "$ROOT" rev-parse --verify --quiet "$rev^{commit}" >/dev/null || { echo "compare.sh: no revision '$rev'" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
robots=(panda ur5 planar2r)
inc_old=() inc_new=()
for r in "${robots[@]}"; do
  path="robots/$r/generated/momenta/robots/$r.h"
  mkdir -p "$work/old/$r/momenta/robots"
  git -C "$ROOT" show "$rev:$path" > "$work/old/$r/momenta/robots/$r.h" || { echo "compare.sh: $rev has no $path" >&2; exit 2; }
  inc_old+=(-I"$work/old/$r")
  inc_new+=(-I"$ROOT/robots/$r/generated")
done
flags=(-std=c++17 -O2 -ffp-contract=off -isystem /usr/include/eigen3)
# core headers (trig.h, model_types.h) from each side too: sincos is part of the result
mkdir -p "$work/old/core"
git -C "$ROOT" archive "$rev" core/include | tar -x -C "$work/old/core"
c++ "${flags[@]}" "${inc_old[@]}" -I"$work/old/core/core/include" -DFN=eval_old -DMOMENTA_NS=momenta_old -c "$HERE/eval_robots.cpp" -o "$work/old.o" &
c++ "${flags[@]}" "${inc_new[@]}" -I"$ROOT/core/include" -DFN=eval_new -DMOMENTA_NS=momenta_new -c "$HERE/eval_robots.cpp" -o "$work/new.o" &
wait %1 && wait %2
c++ -O2 "$HERE/compare_main.cpp" "$work/old.o" "$work/new.o" -o "$work/compare"
echo "generated headers of $rev vs the working tree:"
"$work/compare"
