#!/usr/bin/env python3
"""Draws the figures of a stwp-experiment run directory with matplotlib, to restyle at will.

Reads what the binary wrote (figure.csv, summary.json, overlays/*.json) and writes, per
figure, one file per --format into --out:

  fig5.*                the paper's Fig. 5, lower row: success rate, collisions, path length
                        and time to goal over the obstacle speed, a line per generator with
                        95 % interval bars; one row per (group, obstacle count)
  paired.*              the paired differences in success rate (pooled per table) with their
                        95 % intervals and McNemar p-values
  overlay_<cell>.*      every overlay: all arms' paths of one episode on its map, collisions
                        marked (the paper's Fig. 5, upper row)

Needs python3 with matplotlib (Debian: apt-get install python3-matplotlib); the experiment
itself does not. See docs/experiments.md, "Figures".
"""
import argparse
import csv
import glob
import json
import os
import sys

# The arms' colours of the built-in SVG figures (experiments/main/figures.cpp, ArmColor).
ARM_COLORS = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e"]

METRICS = [
    ("success_rate", "success_low", "success_high", "success rate [%]", 100.0),
    ("collisions_mean", "collisions_low", "collisions_high", "collisions / episode", 1.0),
    ("path_length_mean", "path_length_low", "path_length_high", "path length (reached) [m]", 1.0),
    ("time_to_goal_mean", "time_to_goal_low", "time_to_goal_high", "time to goal (reached) [s]", 1.0),
]


def number(text):
    """A CSV field as float; None for an empty (undefined) one."""
    return float(text) if text not in ("", None) else None


def read_figure_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def generator_order(rows):
    order = []
    for r in rows:
        if r["generator"] not in order:
            order.append(r["generator"])
    return order


def save(fig, out_dir, stem, formats):
    paths = []
    for fmt in formats:
        path = os.path.join(out_dir, f"{stem}.{fmt}")
        fig.savefig(path, dpi=150, bbox_inches="tight")
        paths.append(path)
    return paths


def plot_fig5(plt, rows, out_dir, formats):
    """Fig. 5, lower row: four panels over the obstacle speed per (group, obstacle count)."""
    panel_rows = []
    for r in rows:
        key = (r["group"], int(r["num_obstacles"]))
        if key not in panel_rows:
            panel_rows.append(key)
    arms = generator_order(rows)
    fig, axes = plt.subplots(len(panel_rows), 4, figsize=(16, 3.4 * len(panel_rows)), squeeze=False)
    for i, (group, count) in enumerate(panel_rows):
        in_row = [r for r in rows if r["group"] == group and int(r["num_obstacles"]) == count]
        speeds = sorted({float(r["speed"]) for r in in_row})
        for m, (key, lo, hi, title, scale) in enumerate(METRICS):
            ax = axes[i][m]
            for g, arm in enumerate(arms):
                pts = sorted((float(r["speed"]), r) for r in in_row if r["generator"] == arm)
                xs, ys, err_lo, err_hi = [], [], [], []
                for speed, r in pts:
                    y = number(r[key])
                    if y is None:
                        continue
                    y *= scale
                    low, high = number(r[lo]), number(r[hi])
                    xs.append(speeds.index(speed) + (g - (len(arms) - 1) / 2) * 0.06)
                    ys.append(y)
                    err_lo.append(y - low * scale if low is not None else 0.0)
                    err_hi.append(high * scale - y if high is not None else 0.0)
                ax.errorbar(xs, ys, yerr=[err_lo, err_hi], color=ARM_COLORS[g % 5], marker="o",
                            capsize=3, label=arm)
            ax.set_xticks(range(len(speeds)))
            ax.set_xticklabels([f"{s:g}" for s in speeds])
            ax.set_xlabel("obstacle speed [m/s]")
            ax.set_title(f"({'abcd'[m]}) {title}\n{group}, {count} obstacles", fontsize=10)
            if m == 0:
                ax.set_ylim(0, 105)
            else:
                ax.set_ylim(bottom=0)
            ax.grid(alpha=0.3)
    axes[0][0].legend(loc="lower left", fontsize=9)
    fig.tight_layout()
    paths = save(fig, out_dir, "fig5", formats)
    plt.close(fig)
    return paths


def plot_paired(plt, summary, out_dir, formats):
    """The pooled paired differences a - b in success rate with 95 % intervals."""
    pooled = [p for p in summary.get("paired", []) if p.get("cell") is None]
    if not pooled:
        return []
    fig, ax = plt.subplots(figsize=(8, 0.45 * len(pooled) + 1.2))
    for i, p in enumerate(pooled):
        d = p["difference"]
        lo, hi = p["difference_ci95"]
        y = len(pooled) - 1 - i
        if d is None or lo is None or hi is None:
            continue
        ax.errorbar([100 * d], [y], xerr=[[100 * (d - lo)], [100 * (hi - d)]], fmt="o",
                    color="black", capsize=3)
        ax.text(100 * hi + 2, y, f"p = {p['mcnemar_exact_p']:.3g} (n = {p['pairs']})",
                va="center", fontsize=8)
    ax.axvline(0, color="grey", lw=1)
    ax.set_yticks(range(len(pooled)))
    ax.set_yticklabels([f"{p['a']} − {p['b']} ({p['group']})" for p in reversed(pooled)])
    ax.set_xlabel("difference in success rate [percentage points], 95 % CI (Newcombe)")
    ax.set_xlim(-105, 130)
    fig.tight_layout()
    paths = save(fig, out_dir, "paired", formats)
    plt.close(fig)
    return paths


def plot_overlay(plt, overlay, stem, out_dir, formats):
    """All arms' paths of one episode over its map, collisions marked."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    x0, y0, x1, y1 = overlay["view"]
    fig, ax = plt.subplots(figsize=(8, 8 * (y1 - y0) / max(x1 - x0, 1e-9)))
    walls = [Rectangle((b[0], b[1]), b[2] - b[0], b[3] - b[1]) for b in overlay["blocked"]]
    ax.add_collection(PatchCollection(walls, facecolor="#404040", edgecolor="none"))
    for g, arm in enumerate(overlay["arms"]):
        color = ARM_COLORS[g % 5]
        xs = [p[0] for p in arm["path"]]
        ys = [p[1] for p in arm["path"]]
        ax.plot(xs, ys, color=color, lw=2,
                label=f"{arm['generator']}: {arm['status']}, {arm['collisions']} collisions")
        cx = [c["x"] for c in arm["collision_events"]]
        cy = [c["y"] for c in arm["collision_events"]]
        ax.scatter(cx, cy, s=60, color=color, edgecolor="black", zorder=3)
    start, goal = overlay["arms"][0]["start"], overlay["arms"][0]["goal"]
    ax.scatter([start[0]], [start[1]], s=90, color="white", edgecolor="black", zorder=4)
    ax.scatter([goal[0]], [goal[1]], s=90, color="#ffd700", edgecolor="black", zorder=4)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_title(f"{overlay['scenario']} (cell {overlay['cell']}, episode {overlay['episode']})")
    ax.legend(loc="upper left", fontsize=8)
    paths = save(fig, out_dir, f"overlay_{stem}", formats)
    plt.close(fig)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("run_dir", help="a stwp-experiment output directory (or a merged one)")
    parser.add_argument("--out", help="where the figures go (default: RUN_DIR/plots)")
    parser.add_argument("--format", default="png,pdf", help="comma-separated, e.g. png,pdf,svg")
    parser.add_argument("--figures", default="fig5,paired,overlays",
                        help="comma-separated subset of fig5, paired, overlays")
    parser.add_argument("--skip-without-matplotlib", action="store_true",
                        help="exit with 77 (a skipped test) when matplotlib is missing")
    args = parser.parse_args(argv)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot.py: matplotlib is not installed (Debian: apt-get install python3-matplotlib)",
              file=sys.stderr)
        return 77 if args.skip_without_matplotlib else 1
    out_dir = args.out or os.path.join(args.run_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    formats = [f for f in args.format.split(",") if f]
    wanted = set(args.figures.split(","))
    written = []
    if "fig5" in wanted:
        csv_path = os.path.join(args.run_dir, "figure.csv")
        if not os.path.exists(csv_path):
            print(f"plot.py: {csv_path} missing: not a stwp-experiment run directory", file=sys.stderr)
            return 2
        written += plot_fig5(plt, read_figure_csv(csv_path), out_dir, formats)
    if "paired" in wanted:
        with open(os.path.join(args.run_dir, "summary.json")) as f:
            written += plot_paired(plt, json.load(f), out_dir, formats)
    if "overlays" in wanted:
        for path in sorted(glob.glob(os.path.join(args.run_dir, "overlays", "*.json"))):
            with open(path) as f:
                overlay = json.load(f)
            stem = os.path.splitext(os.path.basename(path))[0]
            written += plot_overlay(plt, overlay, stem, out_dir, formats)
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
