#!/usr/bin/env bash
# Test of pool_seeds.py on tiny stwp-experiment runs ($STWP_EXPERIMENT): one run pooled alone
# gives its own summary.json (rows, Wilson intervals, paired comparisons, to 1e-12); two
# seeds pool to the sums of both; a run of another configuration, or the same seed twice, is
# refused naming why.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() {  # seed episodes dir
  "$STWP_EXPERIMENT" --generators goal-only,sh-wp --local straight --obstacles 2,4 --speeds 0.5 \
    --episodes "$2" --time-limit 20 --traces 0 --seed "$1" --out "$out/$3" > /dev/null
}
run 1 3 s1
run 2 3 s2
run 3 2 other
python3 "$here/pool_seeds.py" "$out/s1" --json "$out/one.json" --out "$out/one.md"
python3 "$here/pool_seeds.py" "$out/s1" "$out/s2" --json "$out/two.json" --out "$out/two.md"
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
load = lambda p: json.load(open(f"{out}/{p}"))
one, two = load("one.json"), load("two.json")
s1, s2 = load("s1/summary.json"), load("s2/summary.json")
def close(a, b):
    return all(abs(x - y) <= 1e-12 for x, y in zip(a, b))
rows = {(r["cell"], r["generator"].lower()): r for r in one["rows"]}
assert len(rows) == len(s1["rows"]) == 4, (len(rows), len(s1["rows"]))
for r in s1["rows"]:
    q = rows[(r["cell"], r["generator"])]
    for k in ("episodes", "success_rate", "success_rate_lt3", "collisions_total", "timeouts",
              "frozen_timeouts"):
        assert q[k] == r[k], (k, q[k], r[k])
    assert close(q["success_rate_ci95"], r["success_rate_ci95"]), r["cell"]
pairs = {(q["a"].lower(), q["b"].lower(), q["cell"]): q for q in one["paired"]}
assert len(s1["paired"]) == 3, len(s1["paired"])
for q in s1["paired"]:
    m = pairs[(q["a"], q["b"], q["cell"])]
    for k in ("pairs", "both_success", "a_success_b_fail", "a_fail_b_success", "both_fail",
              "mcnemar_exact_p"):
        assert m[k] == q[k], (k, m[k], q[k])
    assert close(m["difference_ci95"], q["difference_ci95"]), q["cell"]
# Two seeds: the sums of both runs, per cell and arm, and twice the pairs.
assert two["seeds"] == [1, 2], two["seeds"]
by = lambda s: {(r["cell"], r["generator"]): r for r in s["rows"]}
b1, b2 = by(s1), by(s2)
for r in two["rows"]:
    key = (r["cell"], r["generator"].lower())
    assert r["episodes"] == 6, r
    wins = round(b1[key]["success_rate"] * 3 + b2[key]["success_rate"] * 3)
    assert round(r["success_rate"] * 6) == wins, (key, r["success_rate"], wins)
    assert r["collisions_total"] == b1[key]["collisions_total"] + b2[key]["collisions_total"]
    assert len(r["per_seed_success_rate"]) == 2
overall = [q for q in two["paired"] if q["cell"] is None]
assert len(overall) == 1 and overall[0]["pairs"] == 12, overall
print("pool_seeds: one run = its summary; two seeds = the sums")
PY
grep -q "Pooled over seeds 1, 2 (2 runs)" "$out/two.md"
# Refusals.
if python3 "$here/pool_seeds.py" "$out/s1" "$out/other" > "$out/err1" 2>&1; then
  echo "FAIL: runs of different configurations pooled"; exit 1
fi
grep -q "configuration field episodes differs" "$out/err1" || { cat "$out/err1"; exit 1; }
if python3 "$here/pool_seeds.py" "$out/s1" "$out/s1" > "$out/err2" 2>&1; then
  echo "FAIL: the same seed pooled twice"; exit 1
fi
grep -q "seed 1 twice" "$out/err2" || { cat "$out/err2"; exit 1; }
echo "pool_seeds.py: all checks passed"
