#!/usr/bin/env bash
# `./momenta model eval`: generate, compile (once, cached) and run the model of any URDF.
#
#   tools/model_eval.sh CODEGEN --urdf FILE --root LINK --tip LINK [--lock J=V ...] [--gravity gx,gy,gz]
#
# CODEGEN is the momenta-codegen binary. The model is generated into and compiled in
#   ${MOMENTA_CACHE:-<repo>/build/model-cache}/<key>/{include/momenta/robots/model.h,model-eval}
# key = sha256 over the URDF bytes, root, tip, locks, gravity, the codegen binary,
# tools/model_eval_main.cpp and the compiler version. An entry also records the project
# headers the compiler read (core/include/..., from its depfile) and their hash; an entry
# whose headers changed since is rebuilt. Entries are built in a temporary directory and
# renamed into place, so concurrent runs never see a half-built one (a per-key flock only
# saves duplicate work). Then the runner reads JSON states on stdin
# (tools/model_eval_main.cpp has the format).
#
# Exit codes: 0 ok; 2 bad arguments, URDF rejected by codegen (its message is passed
# through) or bad input line; 1 internal error (codegen crash, compile failure).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
NAME=model  # generated struct: momenta::robots::model

die() { printf 'momenta model eval: %s\n' "$*" >&2; exit 2; }
usage() { die "$1"$'\n'"usage: ./momenta model eval --urdf FILE --root LINK --tip LINK [--lock J=V ...] [--gravity gx,gy,gz]"; }

(($# >= 1)) || usage "missing code generator path"
CODEGEN="$1"; shift
[[ -x "$CODEGEN" ]] || die "code generator '$CODEGEN' is not an executable"

urdf="" root="" tip="" gravity="" locks=()
while (($#)); do
  case "$1" in
    --urdf|--root|--tip|--lock|--gravity)
      (($# >= 2)) || usage "$1 needs a value"
      case "$1" in
        --urdf) urdf="$2" ;;
        --root) root="$2" ;;
        --tip) tip="$2" ;;
        --lock) locks+=("$2") ;;
        --gravity) gravity="$2" ;;
      esac
      shift 2 ;;
    -h|--help) usage "help" ;;
    *) usage "unknown argument '$1'" ;;
  esac
done
[[ -n "$urdf" && -n "$root" && -n "$tip" ]] || usage "--urdf, --root and --tip are required"
[[ -f "$urdf" && -r "$urdf" ]] || die "$urdf: cannot read URDF file"

sha() { sha256sum | cut -d' ' -f1; }
CXX="${CXX:-c++}"
key="$(
  {
    printf 'urdf %s\n' "$(sha <"$urdf")"
    printf 'root %s\ntip %s\n' "$root" "$tip"
    for l in "${locks[@]+"${locks[@]}"}"; do printf 'lock %s\n' "$l"; done
    printf 'gravity %s\n' "$gravity"
    printf 'codegen %s\n' "$(sha <"$CODEGEN")"
    printf 'main %s\n' "$(sha <"$ROOT/tools/model_eval_main.cpp")"
    "$CXX" --version 2>/dev/null | sed -n 1p  # sed, not head: no SIGPIPE under pipefail
  } | sha
)"
cache_root="${MOMENTA_CACHE:-$ROOT/build/model-cache}"
entry="$cache_root/$key"
runner="$entry/model-eval"

# Hash of the project headers an entry was compiled from (listed in <entry>/deps).
deps_hash() { (cd "$1" && xargs -d '\n' -r cat -- <deps 2>/dev/null | sha) || echo missing; }
entry_ok() { [[ -x "$runner" && -f "$entry/deps.sha" && "$(deps_hash "$entry")" == "$(cat "$entry/deps.sha")" ]]; }

build_entry() {
  local tmp rc
  tmp="$(mktemp -d "$cache_root/.tmp-$key.XXXXXX")"
  trap 'rm -rf "$tmp"' EXIT
  local args=(--urdf "$urdf" --root "$root" --tip "$tip" --name "$NAME"
              --out "$tmp/include/momenta/robots")
  for l in "${locks[@]+"${locks[@]}"}"; do args+=(--lock "$l"); done
  [[ -n "$gravity" ]] && args+=(--gravity "$gravity")
  rc=0
  "$CODEGEN" "${args[@]}" >&2 || rc=$?
  if ((rc != 0)); then
    ((rc == 2)) || printf 'momenta model eval: code generator failed (exit %d)\n' "$rc" >&2
    exit "$rc"
  fi
  local eigen_flags
  eigen_flags="$(pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)"
  printf '[momenta] compiling the model (cached in %s)\n' "$entry" >&2
  # shellcheck disable=SC2086  # eigen_flags is a list of flags
  if ! "$CXX" -std=c++17 -O1 -I "$ROOT/core/include" -I "$ROOT/codegen/include" -I "$tmp/include" $eigen_flags \
      "-DMOMENTA_ROBOT_HEADER=<momenta/robots/$NAME.h>" "-DMOMENTA_ROBOT=momenta::robots::$NAME" \
      -MMD -MF "$tmp/model-eval.d" \
      "$ROOT/tools/model_eval_main.cpp" -o "$tmp/model-eval" 2>"$tmp/compile.log"; then
    cat "$tmp/compile.log" >&2
    printf 'momenta model eval: compiling the generated model failed\n' >&2
    exit 1
  fi
  # Project headers read (absolute paths under core/): checked again on every lookup.
  tr -s '\\ ' '\n' <"$tmp/model-eval.d" | grep -F "$ROOT/core/" | sort -u >"$tmp/deps" || true
  deps_hash "$tmp" >"$tmp/deps.sha"
  # Atomic publish: rename(2) of the finished directory. A stale entry is first renamed
  # away (runs already using it keep their open files); if another run won, keep theirs.
  if [[ -e "$entry" ]]; then
    local stale="$cache_root/.stale-$key.$$"
    mv -T "$entry" "$stale" 2>/dev/null && rm -rf "$stale"
  fi
  mv -T "$tmp" "$entry" 2>/dev/null || true
  rm -rf "$tmp"
  trap - EXIT
}

if ! entry_ok; then
  mkdir -p "$cache_root"
  if command -v flock >/dev/null; then
    exec 9>"$cache_root/.lock-$key"
    flock 9
  fi
  entry_ok || (build_entry) || exit $?
  exec 9>&-
  [[ -x "$runner" ]] || { printf 'momenta model eval: cache entry %s is incomplete\n' "$entry" >&2; exit 1; }
fi
exec "$runner"
