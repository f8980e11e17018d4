#!/usr/bin/env bash
# CLI contract of momenta-codegen (codegen/README.md "Input checks"): bad input ends with
# exit code 2 and a message naming file, line, element and reason, and writes nothing —
# not even over an existing output; good input is byte-for-byte reproducible.
# usage: cli_bad_input.sh MOMENTA_CODEGEN FIXTURES_DIR SCRATCH_DIR
set -u
codegen="$1" fixtures="$2" scratch="$3"
rm -rf "$scratch" && mkdir -p "$scratch/out"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_bad NAME 'message regex' ARGS...: exit 2, stderr matches, no file in out/.
expect_bad() {
  local name="$1" pattern="$2"; shift 2
  local before; before=$(ls -A "$scratch/out" | sort | md5sum)
  "$codegen" "$@" --out "$scratch/out" 2>"$scratch/$name.err" >/dev/null
  local rc=$?
  [[ $rc -eq 2 ]] || fail "$name: exit code $rc, expected 2"
  grep -Eq -- "$pattern" "$scratch/$name.err" || fail "$name: message '$(cat "$scratch/$name.err")' does not match /$pattern/"
  [[ "$(ls -A "$scratch/out" | sort | md5sum)" == "$before" ]] || fail "$name: output directory changed"
}

two_link() {  # two_link FILE AXIS JOINT_TYPE MASS
  cat >"$1" <<URDF
<robot name="t">
  <link name="base"/>
  <link name="l1"><inertial><mass value="$4"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="$3"><parent link="base"/><child link="l1"/><axis xyz="$2"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>
URDF
}

good="$scratch/good.urdf"; two_link "$good" "0 0 1" revolute 1.0
two_link "$scratch/zero_axis.urdf" "0 0 0" revolute 1.0
two_link "$scratch/bad_type.urdf" "0 0 1" spherical 1.0
two_link "$scratch/neg_mass.urdf" "0 0 1" revolute -2.0
printf '<robot name="t"><link name="base"/>\n<link name="l1">\n</robot>\n' >"$scratch/malformed.urdf"

base=(--root base --tip l1 --name m)
expect_bad malformed 'malformed\.urdf:[0-9]+:' --urdf "$scratch/malformed.urdf" "${base[@]}"
expect_bad zero_axis "zero_axis\.urdf:[0-9]+: joint 'j1'.*axis" --urdf "$scratch/zero_axis.urdf" "${base[@]}"
expect_bad bad_type "bad_type\.urdf:[0-9]+: joint 'j1'.*spherical" --urdf "$scratch/bad_type.urdf" "${base[@]}"
expect_bad neg_mass "neg_mass\.urdf:[0-9]+: link 'l1'.*mass" --urdf "$scratch/neg_mass.urdf" "${base[@]}"
expect_bad missing_file "nothere\.urdf" --urdf "$scratch/nothere.urdf" "${base[@]}"
expect_bad tip_not_found "tip|'nolink'" --urdf "$good" --root base --tip nolink --name m
expect_bad unlocked_finger "panda_finger_joint1.*--lock" --urdf "$fixtures/third_party/panda.urdf" \
  --root panda_link0 --tip panda_hand --name p
expect_bad bad_lock_syntax "--lock" --urdf "$good" "${base[@]}" --lock j1
expect_bad bad_name "C\+\+ identifier" --urdf "$good" --root base --tip l1 --name 9bad
expect_bad missing_root "--root is required" --urdf "$good" --tip l1 --name m
printf '{ "joints": { "j1": { "viscous": -1 } } }' >"$scratch/neg.json"
expect_bad bad_config "neg\.json.*joints\.j1\.viscous" --urdf "$good" "${base[@]}" --config "$scratch/neg.json"

# --fixed-point q31_32 (codegen/src/fixed_point_bounds.h): a robot whose cycle_terms cannot be
# proven to fit Q31.32 within its limits is refused, nothing written; the good one passes.
# 1e9 kg, 1 m from a horizontal axis: gravity alone is 9.8e9 Nm, beyond Q31.32's 2^31
cat >"$scratch/huge_inertia.urdf" <<'URDF'
<robot name="t">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="1 0 0"/><mass value="1e9"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>
URDF
expect_bad fixed_point_huge "cannot prove that cycle_terms fits Q31\.32.*may reach" --urdf "$scratch/huge_inertia.urdf" \
  "${base[@]}" --fixed-point q31_32
# the observer's solve too: 1e9 Nm on a 0.1 kg m^2 link is qdd = 1e10 rad/s^2 (cycle_terms fit)
sed 's/effort="10"/effort="1e9"/' "$good" >"$scratch/huge_effort.urdf"
expect_bad fixed_point_solve "cannot prove that the observer's solve \(forward_dynamics_from_terms\) fits Q31\.32.*may reach" \
  --urdf "$scratch/huge_effort.urdf" "${base[@]}" --fixed-point q31_32
expect_bad fixed_point_format "--fixed-point: only q31_32" --urdf "$good" "${base[@]}" --fixed-point q15_16
"$codegen" --urdf "$good" "${base[@]}" --fixed-point q31_32 --out "$scratch/fp_ok" 2>"$scratch/fp_ok.err" ||
  fail "fixed_point_ok: the revolute two-link robot was refused: $(cat "$scratch/fp_ok.err")"

# Issue 13: names are data. --name must be an identifier the header does not use itself;
# URDF names follow codegen/README.md "Names"; an overflowing config number is an input error.
for id in class int kDof std Eigen Vector point_jacobian NULL a__b; do
  expect_bad "name_$id" "--name '$id' (is a C\+\+ keyword|is a name the generated header itself uses|is reserved)" \
    --urdf "$good" --root base --tip l1 --name "$id"
done
sed 's/name="j1"/name="j1\\"/' "$good" >"$scratch/backslash.urdf"
expect_bad joint_backslash "backslash\.urdf:[0-9]+: <joint>: name 'j1..' contains '.' \(byte x5c\)" \
  --urdf "$scratch/backslash.urdf" "${base[@]}"
sed 's/name="j1"/name="j1\&#10;#error injected"/' "$good" >"$scratch/newline.urdf"
expect_bad joint_newline "newline\.urdf:[0-9]+: <joint>: name 'j1.012#error injected' contains" \
  --urdf "$scratch/newline.urdf" "${base[@]}"
expect_bad root_newline "--root: link 'base.012#error x' contains" --urdf "$good" --root $'base\n#error x' --tip l1 --name m
printf '{\n  "joints": { "j1": { "viscous": 1e999 } }\n}\n' >"$scratch/overflow.json"
expect_bad config_overflow "overflow\.json:2: JSON: number out of range" --urdf "$good" "${base[@]}" --config "$scratch/overflow.json"
two_link "$scratch/huge_mass.urdf" "0 0 1" revolute 1e308  # was exit 1 "internal error", no location
expect_bad huge_mass "huge_mass\.urdf:[0-9]+: link 'l1' <inertial> <mass>: .*out of range" --urdf "$scratch/huge_mass.urdf" "${base[@]}"
# A failed run leaves no directory behind (a --name whose temp file name exceeds NAME_MAX
# is refused before anything is created; a write failure removes the directories made).
long=$(printf 'r%.0s' $(seq 1 250))
"$codegen" --urdf "$good" --root base --tip l1 --name "$long" --out "$scratch/newdir/sub" 2>"$scratch/long.err" >/dev/null
rc=$?
[[ $rc -eq 2 ]] || fail "long_name: exit code $rc, expected 2"
grep -q "at most 64" "$scratch/long.err" || fail "long_name: message '$(cat "$scratch/long.err")'"
[[ ! -e "$scratch/newdir" ]] || fail "long_name: directories left behind"
mkdir -p "$scratch/ro" && chmod 555 "$scratch/ro"
if [[ ! -w "$scratch/ro" ]]; then  # root can write anyway: then skip
  "$codegen" --urdf "$good" "${base[@]}" --out "$scratch/ro/a/b" 2>/dev/null; rc=$?
  [[ $rc -eq 2 ]] || fail "unwritable: exit code $rc, expected 2"
fi
chmod 755 "$scratch/ro"
"$codegen" --urdf "$good" "${base[@]}" --out "$scratch/fresh/x" 2>/dev/null || fail "fresh: exit $?"
[[ -f "$scratch/fresh/x/m.h" ]] || fail "fresh: no header written into new directories"

# Good input: exit 0, one header, identical bytes on a second run.
"$codegen" --urdf "$good" "${base[@]}" --out "$scratch/out" 2>"$scratch/good.err" || fail "good: exit $?: $(cat "$scratch/good.err")"
[[ -f "$scratch/out/m.h" ]] || fail "good: no m.h written"
cp "$scratch/out/m.h" "$scratch/first.h"
"$codegen" --urdf "$good" "${base[@]}" --out "$scratch/out" 2>/dev/null
cmp -s "$scratch/first.h" "$scratch/out/m.h" || fail "good: second run differs (not reproducible)"
[[ -z "$(ls "$scratch/out" | grep -v '^m\.h$')" ]] || fail "good: stray files left: $(ls "$scratch/out")"

# A failing run must not touch an existing header of the same name.
expect_bad keeps_existing "zero_axis" --urdf "$scratch/zero_axis.urdf" "${base[@]}"
cmp -s "$scratch/first.h" "$scratch/out/m.h" || fail "keeps_existing: existing header was modified"

if ((failures)); then echo "$failures failure(s)"; exit 1; fi
echo "codegen CLI: all checks passed"
