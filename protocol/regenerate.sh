#!/usr/bin/env bash
# Refresh the generated CAN codec (include/momenta/protocol/generated_codec.h) from momenta.dbc.
#
#   protocol/regenerate.sh [--check] [PATH/TO/momenta-can-codegen]
#
# Default generator: build/host/codegen/momenta-can-codegen (build it with
# `cmake --preset host && cmake --build build/host --target momenta-can-codegen`).
# --check writes nothing: it regenerates into a scratch file and exits 1 if the checked-in
# header differs (what the ctest regen_diff_can_codec does).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
check=0
codegen=""
for arg in "$@"; do
  case "$arg" in
    --check) check=1 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "regenerate.sh: unknown option '$arg'" >&2; exit 2 ;;
    *) [[ -z "$codegen" ]] || { echo "regenerate.sh: one generator path only" >&2; exit 2; }
       codegen="$arg" ;;
  esac
done
codegen="${codegen:-$ROOT/build/host/codegen/momenta-can-codegen}"
if [[ ! -x "$codegen" ]]; then
  echo "regenerate.sh: no momenta-can-codegen at $codegen" >&2
  echo "  build it: cmake --preset host && cmake --build build/host --target momenta-can-codegen" >&2
  exit 2
fi
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
dest="$HERE/include/momenta/protocol/generated_codec.h"
"$codegen" --dbc "$HERE/momenta.dbc" --out "$scratch/generated_codec.h"
if cmp -s "$scratch/generated_codec.h" "$dest" 2>/dev/null; then
  echo "  generated_codec.h: unchanged"
elif ((check)); then
  echo "  generated_codec.h: DIFFERS from a fresh generation ($dest)" >&2
  diff -u "$dest" "$scratch/generated_codec.h" | head -200 >&2 || true
  exit 1
else
  cp "$scratch/generated_codec.h" "$dest"
  echo "  generated_codec.h: written $(realpath --relative-to="$ROOT" "$dest")"
fi
