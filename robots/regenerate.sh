#!/usr/bin/env bash
# Refresh the checked-in generated headers of the shipped robots (robots/shipped.txt).
#
#   robots/regenerate.sh [--check] [PATH/TO/momenta-codegen]
#
# Default generator: build/host/codegen/momenta-codegen (build it with
# `cmake --preset host && cmake --build build/host --target momenta-codegen`).
# --check writes nothing: it regenerates into a scratch directory and exits 1 if any
# checked-in header differs (what the ctest regen_diff_<id> does per robot).
# Review the diff of the headers before committing them.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$HERE")"
# shellcheck source=../codegen/regen/regen.sh
source "$ROOT/codegen/regen/regen.sh"
regen_parse_args momenta-codegen "$ROOT/build/host/codegen/momenta-codegen" "$@"

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
status=0
count=0
while read -r id urdf root tip config rest; do
  [[ -z "${id:-}" || "$id" == \#* ]] && continue
  if [[ -z "${config:-}" || -n "${rest:-}" ]]; then
    echo "regenerate.sh: robots/shipped.txt: expected 5 columns in row '$id'" >&2
    exit 2
  fi
  args=(--urdf "$HERE/$urdf" --root "$root" --tip "$tip" --name "$id" --out "$scratch/$id")
  [[ "$config" != "-" ]] && args+=(--config "$HERE/$config")
  if ! "$regen_codegen" "${args[@]}"; then
    echo "regenerate.sh: momenta-codegen failed for '$id'" >&2
    exit 1
  fi
  count=$((count + 1))
  regen_install "$id" "$scratch/$id/$id.h" "$HERE/$id/generated/momenta/robots/$id.h" "$ROOT" || status=1
done < "$HERE/shipped.txt"
((count > 0)) || { echo "regenerate.sh: no robots in robots/shipped.txt" >&2; exit 2; }
exit $status
