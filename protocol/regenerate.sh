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
# shellcheck source=../codegen/regen/regen.sh
source "$ROOT/codegen/regen/regen.sh"
regen_parse_args momenta-can-codegen "$ROOT/build/host/codegen/momenta-can-codegen" "$@"

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
"$regen_codegen" --dbc "$HERE/momenta.dbc" --out "$scratch/generated_codec.h"
regen_install generated_codec.h "$scratch/generated_codec.h" "$HERE/include/momenta/protocol/generated_codec.h" "$ROOT"
