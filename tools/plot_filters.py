#!/usr/bin/python3
"""Plot the resampling filters' trade: dB below the plain latlong caster against nona (the worst
over the panoramas and yaws of tests/render/nona_test.cpp) against the map's texels relative to
the source's, one line per filter and layout, the 1 dB target marked.

usage: tools/plot_filters.py filters.csv filters.png
(filters.csv: the nona test writes it to build/test-tmp/nona/filters.csv; columns filter,
delta_scale, texels, layout, worst_db)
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
    try:
        rows = list(csv.DictReader(open(argv[1])))
    except OSError as e:
        print(f"{argv[1]}: {e.strerror}", file=sys.stderr)
        return 1
    if not rows or "worst_db" not in rows[0]:
        print(f"{argv[1]}: no rows with a worst_db column", file=sys.stderr)
        return 1
    fig, ax = plt.subplots(figsize=(7, 5))
    series = sorted({(r["filter"], r["layout"]) for r in rows})
    for f, layout in series:
        pts = sorted((float(r["texels"]), float(r["worst_db"])) for r in rows
                     if r["filter"] == f and r["layout"] == layout)
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-" if layout == "cross" else "s--",
                label=f"{f}, {layout}")
        for x, y in pts:
            ax.annotate(f"{y:.2f}", (x, y), fontsize=7, xytext=(4, 3), textcoords="offset points")
    ax.axhline(1.0, color="red", lw=1, label="1 dB target")
    ax.set_xlabel("map texels / the source's texels (delta = the source's / sqrt of it)")
    ax.set_ylabel("dB below the plain caster against nona (worst case)")
    ax.set_title("occ convert --filter: sharpness against texels")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
