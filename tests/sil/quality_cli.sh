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
"$sil" quality --merge "$work/shards" --out "$work/report" >/dev/null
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
