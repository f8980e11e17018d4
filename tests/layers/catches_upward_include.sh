#!/usr/bin/env bash
# layering_check_catches_upward_include: copy the product folders (and the include folders of
# tools/) into WORK, check the clean copy passes, then plant one violation of each kind and
# require exit 1 with every planted file:line in the output and nothing else reported.
#   catches_upward_include.sh SOURCE_DIR WORK_DIR
set -euo pipefail
[[ $# -eq 2 ]] || { echo "usage: $0 SOURCE_DIR WORK_DIR" >&2; exit 2; }
SRC="$1"; WORK="$2"
CHECK="$SRC/tools/check_layers.sh"
rm -rf "$WORK"; mkdir -p "$WORK/tools"
for d in core hal protocol drivers platform sim robots codegen; do
  cp -r "$SRC/$d" "$WORK/$d"
done
for inc in "$SRC"/tools/*/include; do
  t="${inc#"$SRC"/}"; mkdir -p "$WORK/$(dirname "$t")"; cp -r "$inc" "$WORK/$t"
done
rm -rf "$WORK"/robots/*/build 2>/dev/null || true

fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. The clean copy passes: the planted lines below are what makes it fail.
"$CHECK" --root "$WORK" >"$WORK/clean.txt" 2>&1 || { cat "$WORK/clean.txt"; fail "the unmodified copy does not pass"; }

# 2. Plant. plant FILE LINE TEXT: insert TEXT as line LINE (after the existing line LINE-1).
plant() {
  [[ -f "$WORK/$1" ]] || fail "fixture file $1 is missing from the tree (update this test)"
  sed -i "$(($2 - 1))a $3" "$WORK/$1"
  [[ "$(sed -n "$2p" "$WORK/$1")" == "$3" ]] || fail "could not plant line $2 of $1"
  expected+=("$1:$2: upward-include:")
}
expected=()
plant hal/include/momenta/hal/clock.h 3 '#include <momenta/protocol/ids.h>'            # hal -> protocol
plant core/include/momenta/scalar.h 2 '#include "momenta/hal/clock.h"'                  # core -> hal
plant core/include/momenta/control/trajectory.h 4 '#include <momenta/reaction/strategies.h>'  # control -> reaction
plant drivers/loopback/include/momenta/drivers/loopback_can_bus.h 5 '#  include <momenta/protocol/catalogue.h>'  # drivers -> protocol
plant platform/controller/include/momenta/platform/controller/node_config.h 6 '#include <momenta/sim/plant/plant.h>'  # node -> sim
plant protocol/include/momenta/protocol/ids.h 7 '#include <momenta/platform/controller/node_config.h>'  # protocol -> node
# A header whose prefix is not its folder.
mkdir -p "$WORK/hal/include/momenta/can"
echo '#pragma once' >"$WORK/hal/include/momenta/can/misplaced.h"
expected+=("hal/include/momenta/can/misplaced.h:1: prefix-equals-folder:")

set +e
"$CHECK" --root "$WORK" >"$WORK/planted.txt" 2>&1
rc=$?
set -e
cat "$WORK/planted.txt"
[[ $rc -eq 1 ]] || fail "check_layers.sh exited $rc on the planted copy (want 1)"
for e in "${expected[@]}"; do
  grep -qF -- "$e" "$WORK/planted.txt" || fail "no report for $e"
done
n=$(grep -c ': upward-include: \|: prefix-equals-folder: \|: unresolved: \|: no-relative-include: ' "$WORK/planted.txt" || true)
[[ $n -eq ${#expected[@]} ]] || fail "$n violations reported, ${#expected[@]} planted"
grep -qF "${#expected[@]} layering violation(s)" "$WORK/planted.txt" || fail "summary line missing"
echo "PASS: ${#expected[@]} planted violations reported with file:line, exit 1"
