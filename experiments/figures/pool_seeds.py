#!/usr/bin/env python3
"""Pools runs of stwp-experiment that differ only in their seed into one table.

    experiments/figures/pool_seeds.py RUN_DIR... [--out pooled.md] [--json pooled.json]

Each RUN_DIR is an --out directory of stwp-experiment (manifest.json + episodes.jsonl, a
finished run or a merge). The runs must have the same configuration apart from `seed`
(the script names the first field that differs otherwise) and different seeds. Per cell and
arm: episodes, success under the paper's rule (< 2 collisions, the headline) per seed and
pooled with its 95 % Wilson interval, success under the authors' script's rule (< 3),
collisions, timeouts (frozen). Per pair of arms, per cell and over all cells: the paired
difference in success over the scenarios both arms ran (the same seed, cell and episode),
with Newcombe's (1998) method-10 interval and the exact McNemar p, computed as
stwp-experiment's summary does (experiments/main/stats.cpp). Standard library only.
"""
import argparse
import json
import math
import sys
from collections import defaultdict
from pathlib import Path

Z95 = 1.959963984540054


def wilson(k, n, z=Z95):
    if n <= 0:
        return (0.0, 1.0)
    p = k / n
    z2n = z * z / n
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / (1.0 + z2n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def mcnemar_exact_p(b, c):
    m = b + c
    if m <= 0:
        return 1.0
    k = min(b, c)
    tail = sum(math.exp(math.lgamma(m + 1) - math.lgamma(i + 1) - math.lgamma(m - i + 1) -
                        m * math.log(2.0)) for i in range(k + 1))
    return min(1.0, 2.0 * tail)


def compare_paired(both, a_only, b_only, neither, z=Z95):
    """Newcombe's method 10, as ComparePaired in experiments/main/stats.cpp."""
    n = both + a_only + b_only + neither
    out = {"pairs": n, "both_success": both, "a_success_b_fail": a_only,
           "a_fail_b_success": b_only, "both_fail": neither,
           "mcnemar_exact_p": mcnemar_exact_p(a_only, b_only)}
    if n == 0:
        return out
    sa, sb = both + a_only, both + b_only
    ra, rb = sa / n, sb / n
    wa, wb = wilson(sa, n, z), wilson(sb, n, z)
    ad_bc = both * neither - a_only * b_only
    margins = sa * (n - sa) * sb * (n - sb)
    phi = 0.0
    if margins > 0:
        num = max(ad_bc - n / 2.0, 0.0) if ad_bc > 0 else ad_bc
        phi = num / math.sqrt(margins)
    da, ua = ra - wa[0], wa[1] - ra
    db, ub = rb - wb[0], wb[1] - rb
    lower = math.sqrt(max(0.0, da * da - 2.0 * phi * da * ub + ub * ub))
    upper = math.sqrt(max(0.0, db * db - 2.0 * phi * db * ua + ua * ua))
    d = ra - rb
    out.update({"success_rate_a": ra, "success_rate_b": rb, "difference": d,
                "difference_ci95": [max(-1.0, d - lower), min(1.0, d + upper)]})
    return out


def first_difference(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                return path + key
            d = first_difference(a[key], b[key], path + key + ".")
            if d:
                return d
        return None
    return None if a == b else path.rstrip(".")


def load_run(directory):
    d = Path(directory)
    try:
        manifest = json.loads((d / "manifest.json").read_text())
        config = manifest["identity"]["configuration"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"pool_seeds: {d / 'manifest.json'}: not a stwp-experiment manifest ({e})")
    records = []
    try:
        lines = (d / "episodes.jsonl").read_text().splitlines()
    except OSError as e:
        sys.exit(f"pool_seeds: {d / 'episodes.jsonl'}: {e}")
    for number, line in enumerate(lines, 1):
        try:
            records.append(json.loads(line))
        except ValueError as e:
            sys.exit(f"pool_seeds: {d / 'episodes.jsonl'}:{number}: malformed record ({e})")
    return config, records


def pool(run_dirs):
    runs = [load_run(d) for d in run_dirs]
    base = dict(runs[0][0])
    base.pop("seed", None)
    seeds = []
    for d, (config, _) in zip(run_dirs, runs):
        other = dict(config)
        seed = other.pop("seed", None)
        diff = first_difference(base, other)
        if diff:
            sys.exit(f"pool_seeds: {d}: configuration field {diff} differs from {run_dirs[0]}'s; "
                     "only the seed may differ")
        if seed in seeds:
            sys.exit(f"pool_seeds: {d}: seed {seed} twice")
        seeds.append(seed)

    cells = defaultdict(lambda: {"episodes": 0, "success": 0, "success_lt3": 0,
                                 "collisions": 0, "timeouts": 0, "frozen": 0,
                                 "per_seed": {}})
    outcome = {}  # (seed, label, episode, arm) -> success
    arms, labels = [], []
    for seed, (_, records) in zip(seeds, runs):
        for r in records:
            label, arm = r["label"], r["generator"]
            if arm not in arms:
                arms.append(arm)
            if label not in labels:
                labels.append(label)
            c = cells[(label, arm)]
            c["episodes"] += 1
            c["success"] += bool(r["success"])
            c["success_lt3"] += bool(r["success_lt3"])
            c["collisions"] += r["collisions"]
            c["timeouts"] += r["status"] == "timeout"
            c["frozen"] += bool(r["frozen"])
            k, n = c["per_seed"].get(seed, (0, 0))
            c["per_seed"][seed] = (k + bool(r["success"]), n + 1)
            outcome[(seed, label, r["episode"], arm)] = bool(r["success"])

    rows = []
    for label in labels:
        for arm in arms:
            c = cells.get((label, arm))
            if not c:
                continue
            n = c["episodes"]
            rows.append({"cell": label, "generator": arm, "episodes": n,
                         "success_rate": c["success"] / n,
                         "success_rate_ci95": list(wilson(c["success"], n)),
                         "success_rate_lt3": c["success_lt3"] / n,
                         "success_rate_lt3_ci95": list(wilson(c["success_lt3"], n)),
                         "per_seed_success_rate": {str(s): k / m for s, (k, m) in
                                                   sorted(c["per_seed"].items())},
                         "collisions_total": c["collisions"], "timeouts": c["timeouts"],
                         "frozen_timeouts": c["frozen"]})

    paired = []
    for i, a in enumerate(arms):
        for b in arms[i + 1:]:
            for cell in labels + [None]:
                counts = [0, 0, 0, 0]  # both, a only, b only, neither
                for (seed, label, episode, arm), sa in outcome.items():
                    if arm != a or (cell is not None and label != cell):
                        continue
                    sb = outcome.get((seed, label, episode, b))
                    if sb is None:
                        continue
                    counts[0 if sa and sb else 1 if sa else 2 if sb else 3] += 1
                entry = {"a": a, "b": b, "cell": cell}
                entry.update(compare_paired(*counts))
                paired.append(entry)
    return {"seeds": seeds, "runs": [str(d) for d in run_dirs], "rows": rows, "paired": paired}


def pct(x):
    return f"{100.0 * x:.0f} %"


def markdown(p):
    seeds = ", ".join(str(s) for s in p["seeds"])
    out = [f"Pooled over seeds {seeds} ({len(p['runs'])} runs).", "",
           "| cell | generator | episodes | success (< 2) per seed | pooled [95 % CI] | "
           "success (< 3) | collisions | timeouts (frozen) |", "|---|---|---|---|---|---|---|---|"]
    for r in p["rows"]:
        lo, hi = r["success_rate_ci95"]
        per_seed = " / ".join(pct(v) for v in r["per_seed_success_rate"].values())
        out.append(f"| {r['cell']} | {r['generator']} | {r['episodes']} | {per_seed} | "
                   f"**{pct(r['success_rate'])}** [{100 * lo:.0f}, {100 * hi:.0f}] | "
                   f"{pct(r['success_rate_lt3'])} | {r['collisions_total']} | "
                   f"{r['timeouts']} ({r['frozen_timeouts']}) |")
    out += ["", "Paired (same seed, cell and episode): difference in success (< 2), a − b.", "",
            "| a − b | cell | pairs | discordant (a only / b only) | difference [95 % CI] | "
            "McNemar p |", "|---|---|---|---|---|---|"]
    for q in p["paired"]:
        if q["pairs"] == 0:
            continue
        lo, hi = q["difference_ci95"]
        out.append(f"| {q['a']} − {q['b']} | {q['cell'] or 'all cells'} | {q['pairs']} | "
                   f"{q['a_success_b_fail']} / {q['a_fail_b_success']} | "
                   f"{100 * q['difference']:+.0f} pp [{100 * lo:+.0f}, {100 * hi:+.0f}] | "
                   f"{q['mcnemar_exact_p']:.3g} |")
    return "\n".join(out) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="stwp-experiment --out directories")
    ap.add_argument("--out", help="write the Markdown table here (default: stdout)")
    ap.add_argument("--json", help="also write the pooled numbers as JSON here")
    args = ap.parse_args(argv)
    pooled = pool(args.runs)
    text = markdown(pooled)
    if args.out:
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    if args.json:
        Path(args.json).write_text(json.dumps(pooled, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
