#!/usr/bin/env bash
# ./momenta quality end to end, small (CI): 8 draws as two shards (independent processes),
# merged; the outputs exist and are well-formed, the shards hold the right draw indices
# (shard i of n: k % n == i), the merged report covers each draw once, every detector's
# force bins sum to its events; bad input exits 2 and writes nothing.
# usage: quality_cli.sh MOMENTA_SIL BASE_SCENARIO WORKDIR
set -euo pipefail
sil=$1 base=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
"$sil" quality --runs 8 --shard 0/2 --base "$base" --out "$work/shards" >/dev/null
"$sil" quality --runs 8 --shard 1/2 --base "$base" --out "$work/shards" >/dev/null
"$sil" quality --merge "$work/shards" --out "$work/report" >"$work/merge.out"
grep -q "^| \*\*all\*\* | 8 |" "$work/merge.out" || { echo "merge output: no ISO pass-rate headline row"; exit 1; }
for f in quality.json quality.md detection_rate_vs_force.png delay_histogram.png; do
  [[ -s "$work/report/$f" ]] || { echo "missing or empty: $work/report/$f"; exit 1; }
done
head -c 8 "$work/report/detection_rate_vs_force.png" | od -An -tx1 | grep -q "89 50 4e 47" || { echo "not a PNG"; exit 1; }
grep -q "^| momentum/observer |" "$work/report/quality.md" || { echo "quality.md: no headline row"; exit 1; }
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
s0 = json.load(open(f"{w}/shards/shard-0.json"))
s1 = json.load(open(f"{w}/shards/shard-1.json"))
assert [r["draw"]["index"] for r in s0["records"]] == [0, 2, 4, 6], "shard 0 indices"
assert [r["draw"]["index"] for r in s1["records"]] == [1, 3, 5, 7], "shard 1 indices"
q = json.load(open(f"{w}/report/quality.json"))
assert q["draws"] == 8 and q["runs_total"] == 8
assert sorted(r["draw"]["index"] for r in q["records"]) == list(range(8))
names = [d["name"] for d in q["detectors"]]
assert names == ["momentum/observer", "energy/observer", "momentum/numerical_differentiation",
                 "energy/numerical_differentiation"], names
for d in q["detectors"]:
    assert d["events"] == 8, d["name"]
    assert sum(d["bin_events"]) == 8 and sum(d["bin_detected"]) == d["detected"] <= 8, d["name"]
    assert sum(d["delay_histogram"]) == d["detected"], d["name"]
    assert d["collision_free_h"] > 0
for r in q["records"]:
    assert len(r["runs"]) == 2
    for run in r["runs"]:
        # the runner's contact episode is on the drawn link (Panda: primitives are on body links)
        assert run["true_link"] == r["draw"]["link"], (r["draw"]["index"], run["true_link"])
# body regions: every draw names one; the impact force is recomputed here from the record's
# v and m_R with ISO/TS 15066 Tables A.2/A.3 (m_H kg, K_H N/mm, quasi-static F N, p N/cm^2,
# transient factor; typed from the standard, not read from the code) and the pass rate per
# region and overall recounted from the records
iso = {"skull_forehead": (4.4, 150, 130, 110, 0), "face": (4.4, 75, 65, 110, 0), "neck": (1.2, 50, 150, 140, 2),
       "back_shoulders": (40, 35, 210, 160, 2), "chest": (40, 25, 140, 120, 2), "abdomen": (40, 10, 110, 140, 2),
       "pelvis": (40, 25, 180, 210, 2), "upper_arm_elbow": (3, 30, 150, 190, 2),
       "lower_arm_wrist": (2, 40, 160, 180, 2), "hand_finger": (0.6, 75, 140, 190, 2),
       "thigh_knee": (75, 50, 220, 220, 2), "lower_leg": (75, 60, 130, 210, 2)}
count = {}
for r in q["records"]:
    d = r["draw"]
    mH, K, F, P, fac = iso[d["region"]]
    v, mR = d["impact_speed_m_s"], d["robot_effective_mass_kg"]
    assert v >= 0 and mR >= 0, d["index"]
    # m_R = 0 is written when J_p^T d = 0 (the joints cannot move the point along d: then v = 0)
    f = v * (K * 1e3 / (1 / mR + 1 / mH)) ** 0.5 if mR > 0 else 0.0
    assert abs(f - d["impact_force_N"]) <= 1e-9 * max(1, f), (d["index"], f, d["impact_force_N"])
    ok = v == 0 or (fac > 0 and f <= fac * F and f <= fac * P)  # 1 cm^2
    assert ok == d["impact_within_limits"], d["index"]
    for key in (d["region"], "all"):
        c = count.setdefault(key, [0, 0, 0])
        c[0] += 1; c[1] += v > 0; c[2] += v > 0 and ok
regs = {g["region"]: g for g in q["body_regions"]}
assert set(regs) == set(count), (sorted(regs), sorted(count))
for key, (n, imp, within) in count.items():
    g = regs[key]
    assert (g["draws"], g["impacts"], g["impacts_within_limits"]) == (n, imp, within), key
    assert abs(g["iso_pass_rate"] - (n - imp + within) / n) < 1e-12, key
md = open(f"{w}/report/quality.md").read()
assert "| **all** | 8 |" in md, "quality.md: no ISO pass-rate row"
print("quality outputs well-formed")
PY
# bad input: exit 2, nothing written
set +e
"$sil" quality --runs 8 --shard 2/2 --base "$base" --out "$work/bad" >/dev/null 2>&1; rc=$?
set -e
[[ $rc == 2 && ! -e "$work/bad" ]] || { echo "--shard 2/2: expected exit 2 and no output, got $rc"; exit 1; }
set +e
"$sil" quality --merge "$work/shards/shard-0.json" "$work/shards/shard-0.json" --out "$work/bad" >/dev/null 2>&1; rc=$?
set -e
[[ $rc == 2 && ! -e "$work/bad" ]] || { echo "duplicate shard merge: expected exit 2, got $rc"; exit 1; }
echo "PASSED"
