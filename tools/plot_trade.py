#!/usr/bin/python3
"""Plot occ bench's speed/accuracy trade: error against time per frame, one series per layout,
the Pareto front (no other point both faster and more accurate) marked.

usage: tools/plot_trade.py trade.csv trade.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    rows = list(csv.DictReader(open(argv[1])))
    if not rows:
        print(f"{argv[1]}: no rows", file=sys.stderr)
        return 1
    for r in rows:
        r["t"] = float(r["ms_per_frame"])
        r["e"] = float(r["rel_rmse"])
    fig, ax = plt.subplots(figsize=(10, 7))
    layouts = sorted({r["layout"] for r in rows}, key=lambda s: (s == "plain-latlong", s))
    markers = "osD^v<>p*h"
    for i, name in enumerate(layouts):
        pts = [r for r in rows if r["layout"] == name]
        ax.scatter([r["t"] for r in pts], [r["e"] for r in pts], s=40 if name == "plain-latlong" else 12,
                   marker="X" if name == "plain-latlong" else markers[i % len(markers)],
                   label=name, alpha=0.9 if name == "plain-latlong" else 0.6,
                   color="black" if name == "plain-latlong" else None)
    # Pareto front over all points: sorted by time, keep each point more accurate than all faster ones.
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: (r["t"], r["e"])):
        if r["e"] < best:
            front.append(r)
            best = r["e"]
    ax.plot([r["t"] for r in front], [r["e"] for r in front], "r-", lw=1.5, label="Pareto front")
    for r in front:
        ax.annotate(f'{r["layout"]} {r["sampling"]} ss{r["ss"]}{" dup" if r["dup"] == "1" else ""}'
                    f'{" fast" if r["fast_math"] == "1" else ""}', (r["t"], r["e"]), fontsize=6,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("time per frame, ms (median)")
    ax.set_ylabel("relative RMSE against the exact radiance (linear)")
    ax.set_title("occ bench: speed/accuracy trade on the synthetic house")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
