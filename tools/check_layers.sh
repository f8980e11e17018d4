#!/usr/bin/env bash
# tools/check_layers.sh [--root DIR] — the layering rule of README.md "Layout": every
# `#include <momenta/...>` (or "momenta/...") in a product folder points down, never up or
# sideways into a layer it may not use. ctest `layering_check` runs it on the tree,
# `layering_check_catches_upward_include` on a copy with a planted upward include.
#
# How: each scanned file gets the layer of its folder; each include is resolved to the file
# it names in one of the include folders below (so the layer of an include is where the
# header really is, not what its prefix claims); the pair must be in ALLOWED. Also checked:
# include prefix = folder (a header under F/include/momenta/ sits under
# F/include/momenta/F/ for F = hal, protocol, platform/*, sim/*), and no "../" includes in
# product folders (they would bypass the resolution).
# Output: one line per violation, `file:line: rule: what`, then a count; exit 1 on any
# violation, 2 on bad usage, 0 when clean. Bash + grep only (no extra packages).
set -euo pipefail

usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; }
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
while (($#)); do
  case "$1" in
    --root) [[ $# -ge 2 ]] || { echo "check_layers.sh: --root needs a folder" >&2; exit 2; }
            ROOT="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "check_layers.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ -d "$ROOT" ]] || { echo "check_layers.sh: --root '$ROOT' is not a folder" >&2; exit 2; }
ROOT="$(cd "$ROOT" && pwd)"

# --- the arrows: layer -> the layers it may include from (besides itself) -------------------
# core's areas in their order (core/README.md): root headers < estimation, residuals <
# identification < detection < control < reaction < pipeline.
core_root="core/root"
core_l1="core/estimation core/residuals core/identification"
core_all="$core_root $core_l1 core/detection core/control core/reaction core/pipeline"
declare -A ALLOWED=(
  [core/root]=""
  [core/estimation]="$core_root"
  [core/residuals]="$core_root"
  [core/identification]="$core_root core/estimation core/residuals"
  [core/detection]="$core_root $core_l1"
  [core/control]="$core_root $core_l1 core/detection"
  [core/reaction]="$core_root $core_l1 core/detection core/control"
  [core/pipeline]="$core_all"
  [robots]="$core_root"
  [hal]=""
  [protocol]="hal $core_all"
  [drivers]="hal"
  [platform]="hal protocol robots $core_all"
  [platform/controller]="hal protocol robots $core_all"
  [sim/plant]="hal robots $core_all"
  [sim/drives]="sim/plant platform/controller drivers hal protocol robots $core_all"
  [sim/runner]="sim/plant sim/drives platform/controller drivers hal protocol robots codegen $core_all"
  [codegen]="tools protocol $core_all"
)
# Who may include a layer is the inverse of this table: sim/* appears only under sim/*, so
# nothing outside sim/, tools/ and tests/ (not scanned: they may include anything) uses it.

# layer_of_path PATH (relative to ROOT): LAYER = its layer, or "" when not a product file
# (a variable, not echo: no subshell per include).
layer_of_path() {
  local p="$1" a
  case "$p" in
    core/include/momenta/*/*) a="${p#core/include/momenta/}"; LAYER="core/${a%%/*}" ;;
    core/*) LAYER="$core_root" ;;
    hal/*) LAYER=hal ;;
    protocol/*) LAYER=protocol ;;
    drivers/*) LAYER=drivers ;;
    platform/controller/*) LAYER=platform/controller ;;
    platform/*) LAYER=platform ;;
    sim/plant/*) LAYER=sim/plant ;;
    sim/drives/*) LAYER=sim/drives ;;
    sim/*) LAYER=sim/runner ;;
    robots/*) LAYER=robots ;;
    codegen/*) LAYER=codegen ;;
    tools/*) LAYER=tools ;;
    *) LAYER="" ;;
  esac
}
include_re='^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]([^">]*)[">]'


# The include folders, in the order a header is looked for.
mapfile -t INCLUDE_DIRS < <(cd "$ROOT" && ls -d core/include hal/include protocol/include \
  drivers/*/include platform/*/include sim/*/include codegen/include tools/*/include 2>/dev/null)

violations=0
report() {  # report FILE LINE RULE WHAT
  echo "$1:$2: $3: $4"
  violations=$((violations + 1))
}

cd "$ROOT"
PRODUCT=(core hal protocol drivers platform sim robots codegen)
existing=()
for d in "${PRODUCT[@]}"; do [[ -d "$d" ]] && existing+=("$d"); done
[[ ${#existing[@]} -gt 0 ]] || { echo "check_layers.sh: no product folder under $ROOT" >&2; exit 2; }

# Include prefix = folder.
while IFS= read -r h; do
  case "$h" in
    hal/include/momenta/*) want="hal/include/momenta/hal/" ;;
    protocol/include/momenta/*) want="protocol/include/momenta/protocol/" ;;
    platform/*/include/momenta/*) f="${h%%/include/*}"; want="$f/include/momenta/$f/" ;;
    sim/*/include/momenta/*) f="${h%%/include/*}"; want="$f/include/momenta/$f/" ;;
    *) continue ;;
  esac
  [[ "$h" == "$want"* ]] || report "$h" 1 "prefix-equals-folder" \
    "a header of ${want%%/include/*}/ must be under $want (include it as <${want#*/include/}...>)"
done < <(find "${existing[@]}" -path '*/include/momenta/*' -type f \( -name '*.h' -o -name '*.hpp' \) | sort)

# Every include of every product source.
while IFS= read -r hit; do
  file="${hit%%:*}"; rest="${hit#*:}"; line="${rest%%:*}"; text="${rest#*:}"
  layer_of_path "$file"; from="$LAYER"
  [[ -n "$from" ]] || continue
  [[ "$text" =~ $include_re ]] || continue
  inc="${BASH_REMATCH[1]}"
  if [[ "$inc" == *../* ]]; then
    report "$file" "$line" "no-relative-include" "\"$inc\" climbs out of its folder: include <momenta/...> so the layer can be checked"
    continue
  fi
  [[ "$inc" == momenta/* ]] || continue
  found=""
  for dir in "${INCLUDE_DIRS[@]}"; do
    if [[ -f "$dir/$inc" ]]; then found="$dir/$inc"; break; fi
  done
  if [[ -z "$found" ]]; then
    if [[ "$inc" == momenta/robots/* ]]; then
      to=robots  # generated into the build tree (robots/CMakeLists.txt)
    else
      report "$file" "$line" "unresolved" "<$inc> is in no include folder of the tree"
      continue
    fi
  else
    layer_of_path "$found"; to="$LAYER"
  fi
  [[ "$to" == "$from" ]] && continue
  if [[ -z "${ALLOWED[$from]+set}" ]]; then
    report "$file" "$line" "unknown-layer" "no arrows are defined for layer $from"
    continue
  fi
  ok=0
  for a in ${ALLOWED[$from]}; do [[ "$a" == "$to" ]] && { ok=1; break; }; done
  if ((ok == 0)); then
    report "$file" "$line" "upward-include" \
      "$from may not include $to (<$inc>, $found); $from may include: ${ALLOWED[$from]:-nothing}"
  fi
done < <(grep -rnE --include='*.h' --include='*.hpp' --include='*.c' --include='*.cc' \
           --include='*.cpp' --include='*.inc' '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]' \
           "${existing[@]}" | sort -t: -k1,1 -k2,2n)

if ((violations > 0)); then
  echo "check_layers.sh: $violations layering violation(s) (arrows: tools/check_layers.sh ALLOWED, README.md \"Layout\")"
  exit 1
fi
echo "check_layers.sh: no upward include in ${existing[*]} (${#INCLUDE_DIRS[@]} include folders)"
