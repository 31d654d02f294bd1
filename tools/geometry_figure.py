#!/usr/bin/python3
"""Draw the figure of docs/geometry.md: where each cylinder's used region (its leaves) lies in
the cross, clover and octahedral layouts, and how the octahedral warp bends the lines of
constant height. The regions come from the formulas of engine/geometry/layout.cpp, evaluated
here on a fine grid (guard band left out).

usage: tools/geometry_figure.py [OUT.svg]     (default: docs/geometry-layouts.svg)
"""
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

XZ_COLOUR = "#4c8bd6"
XY_COLOUR = "#e39a3b"
SPARE = "#eeeeee"


def sinc(x):
    """sin(x)/x with the limit 1 at 0 (engine/geometry/direction.hpp: sinXOverX)."""
    return np.where(np.abs(x) < 1e-9, 1.0, np.sin(x) / np.where(x == 0, 1.0, x))


def cylinder_block(ax, name, labels):
    """One block of the cross layout: theta = 0 .. 2 pi to the right, v = +1 (top) .. -1."""
    theta = np.linspace(0, 2 * math.pi, 241)
    ax.fill_between(theta, -1, 1, color=SPARE)
    s = np.abs(np.sin(theta))
    ax.fill_between(theta, -s, s, color=XZ_COLOUR if name == "XZ" else XY_COLOUR)
    ax.set_xlim(0, 2 * math.pi)
    ax.set_ylim(-1, 1)
    ax.set_xticks([0, math.pi / 2, math.pi, 3 * math.pi / 2, 2 * math.pi])
    ax.set_xticklabels(["0\n" + labels[0], "π/2\n" + labels[1], "π\n" + labels[2],
                        "3π/2\n" + labels[3], "2π\n" + labels[0]], fontsize=8)
    ax.set_yticks([-1, 0, 1])
    ax.set_ylabel("v", fontsize=9)
    ax.set_title(f"cross: {name} cylinder map, used where |v| {'≤' if name == 'XZ' else '<'} "
                 "|sin θ|", fontsize=9)


def square(ax, octahedral):
    """The +X square of clover / octahedral: a (towards +Z) to the right, b (towards +Y) up."""
    h = math.pi / 2
    ax.add_patch(plt.Rectangle((-h, -h), 2 * h, 2 * h, color=SPARE, lw=0))
    t = np.linspace(0, h, 91)
    # Each leaf's edge: clover |b| = sin|a| (XZ) and |a| = sin|b| (XY); octahedral the diagonals.
    edge = t if octahedral else np.sin(t)
    for sign in (-1, 1):
        ax.fill(np.concatenate([sign * t, sign * t[::-1]]),
                np.concatenate([edge, -edge[::-1]]), color=XZ_COLOUR, lw=0)
        ax.fill(np.concatenate([edge, -edge[::-1]]),
                np.concatenate([sign * t, sign * t[::-1]]), color=XY_COLOUR, lw=0)
    ax.set_xlim(-h, h)
    ax.set_ylim(-h, h)
    ax.set_aspect("equal")
    # Lines of constant cylinder height v on the XZ part: b = v (clover) or b = v / sinc(a)
    # (octahedral), drawn where the texel is XZ's.
    angle = np.linspace(-h, h, 241)
    for v in (-0.75, -0.5, -0.25, 0.25, 0.5, 0.75):
        for sign in (-1, 1):
            a_ = angle[angle * sign > 0]
            b_ = v / sinc(a_) if octahedral else np.full_like(a_, v)
            keep = np.abs(b_) <= np.abs(a_) if octahedral else np.abs(b_) <= np.sin(np.abs(a_))
            ax.plot(a_[keep], b_[keep], color="white", lw=0.6)
    ticks = [-h, 0, h]
    ax.set_xticks(ticks)
    ax.set_xticklabels(["-π/2\n-Z", "0\n+X", "π/2\n+Z"], fontsize=8)
    ax.set_yticks(ticks)
    ax.set_yticklabels(["-π/2 -Y", "0", "π/2 +Y"], fontsize=8)
    ax.set_xlabel("a", fontsize=9)
    ax.set_ylabel("b", fontsize=9)
    title = "octahedral" if octahedral else "clover"
    ax.set_title(f"{title}: the +X square", fontsize=9)


def main(argv):
    out = argv[1] if len(argv) > 1 else "docs/geometry-layouts.svg"
    plt.rcParams["svg.hashsalt"] = "occ-geometry-figure"  # stable ids: the SVG diffs cleanly
    plt.rcParams["svg.fonttype"] = "none"
    fig = plt.figure(figsize=(10, 6.2))
    grid = fig.add_gridspec(2, 3, width_ratios=[1.0, 1.0, 1.0], height_ratios=[1, 1])
    cylinder_block(fig.add_subplot(grid[0, 0:2]), "XZ",
                   ["+X right", "+Z back", "-X left", "-Z forward"])
    cylinder_block(fig.add_subplot(grid[1, 0:2]), "XY", ["+X", "+Y up", "-X", "-Y down"])
    square(fig.add_subplot(grid[0, 2]), octahedral=False)
    square(fig.add_subplot(grid[1, 2]), octahedral=True)
    fig.text(0.01, 0.01,
             "blue: texels the XZ cylinder owns (|z| ≥ |y|); orange: the XY cylinder's "
             "(|z| < |y|); grey: stored but owned by the other cylinder.\n"
             "White lines: v = ±0.25, ±0.5, ±0.75 on the XZ part.",
             fontsize=8)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(out, metadata={"Date": None})
    print(f"wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
