# Sourced (not run) by robots/regenerate.sh and protocol/regenerate.sh, the two scripts that
# refresh a checked-in generated file: their command line, the generator check and the
# compare-then-write step, written once so both behave alike (codegen/regen/README.md).
# Callers run under `set -euo pipefail`.

# regen_parse_args GENERATOR_NAME DEFAULT_PATH "$@"
#   [--check] [PATH/TO/generator]; -h prints the caller's leading comment block.
#   Sets regen_check (0/1) and regen_codegen (an executable; exit 2 when there is none).
regen_parse_args() {
  local name="$1" default="$2"
  shift 2
  regen_check=0
  regen_codegen=""
  local arg
  for arg in "$@"; do
    case "$arg" in
      --check) regen_check=1 ;;
      -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
      -*) echo "regenerate.sh: unknown option '$arg'" >&2; exit 2 ;;
      *) [[ -z "$regen_codegen" ]] || { echo "regenerate.sh: one generator path only" >&2; exit 2; }
         regen_codegen="$arg" ;;
    esac
  done
  regen_codegen="${regen_codegen:-$default}"
  if [[ ! -x "$regen_codegen" ]]; then
    echo "regenerate.sh: no $name at $regen_codegen" >&2
    echo "  build it: cmake --preset host && cmake --build build/host --target $name" >&2
    exit 2
  fi
}

# regen_install LABEL FRESH DEST ROOT
#   FRESH equal to DEST: "unchanged". Otherwise with --check: "DIFFERS", the diff, return 1
#   (DEST untouched); without: DEST replaced by FRESH, "written".
regen_install() {
  local label="$1" fresh="$2" dest="$3" root="$4"
  if cmp -s "$fresh" "$dest" 2>/dev/null; then
    echo "  $label: unchanged"
  elif ((regen_check)); then
    echo "  $label: DIFFERS from a fresh generation ($dest)" >&2
    diff -u "$dest" "$fresh" | head -200 >&2 || true
    return 1
  else
    mkdir -p "$(dirname "$dest")"
    cp "$fresh" "$dest"
    echo "  $label: written $(realpath --relative-to="$root" "$dest")"
  fi
}
