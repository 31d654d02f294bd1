#!/usr/bin/env python3
"""Generate a large tour for the node cache and session benchmark (tests/tour/scale_test.cpp).

The tour is a grid of COLS x ROWS nodes, 2 m apart, each linked to its 4 neighbours by hotspots
whose directions come from the node positions (no yaw/pitch in the file). Every node has its own
map path (hard links to a few base maps rendered once with `occ synth` from the house scene), so
the node cache loads and evicts every node separately while the disk holds only the base maps.

    tools/gen_tour.py OUTDIR [--nodes 200] [--cols 20] [--width 512] [--occ build/occ]

Then walk it end to end (memory vs budget, ms per frame at start and end):

    OCC_TOUR_BENCH=OUTDIR/tour.yaml build/tests/occ_test_tour --gtest_filter='TourBench.*'
"""
import argparse
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "tours", "house", "scene.yaml")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--cols", type=int, default=20)
    ap.add_argument("--width", type=int, default=512, help="texels around the equator of the base maps")
    ap.add_argument("--occ", default=os.path.join(HERE, "..", "build", "occ"), help="the occ binary")
    a = ap.parse_args()
    if a.nodes < 2 or a.cols < 1:
        sys.exit("gen_tour.py: need at least 2 nodes and 1 column")

    base = os.path.join(a.outdir, "base")
    maps = os.path.join(a.outdir, "maps")
    os.makedirs(maps, exist_ok=True)
    if not os.path.isdir(base) or not any(f.endswith(".exr") for f in os.listdir(base)):
        subprocess.run([a.occ, "synth", SCENE, base, "--width", str(a.width), "--ss", "1"], check=True)
    bases = sorted(os.path.join(base, f) for f in os.listdir(base) if f.endswith(".exr"))
    if not bases:
        sys.exit("gen_tour.py: occ synth made no maps in " + base)

    cols = a.cols
    rows = (a.nodes + cols - 1) // cols

    def nid(i):
        return "n%03d" % i

    lines = ["occ_tour: 1", "title: Generated grid of %d nodes" % a.nodes, "start: " + nid(0),
             "defaults:", "  transition: {type: zoom-blend, duration: 0.5}", "nodes:"]
    for i in range(a.nodes):
        r, c = divmod(i, cols)
        m = os.path.join(maps, nid(i) + ".exr")
        if os.path.lexists(m):
            os.remove(m)
        try:
            os.link(bases[i % len(bases)], m)  # a distinct path, no extra disk
        except OSError:
            import shutil
            shutil.copyfile(bases[i % len(bases)], m)
        lines.append("  - id: " + nid(i))
        lines.append("    map: maps/%s.exr" % nid(i))
        lines.append("    position: [%g, 1.6, %g]" % (2.0 * c, -2.0 * r))
        lines.append("    north: %d" % ((i * 37) % 360 - 180))  # panoramas not aligned: north matters
        nbrs = []
        for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            rr, cc = r + dr, c + dc
            j = rr * cols + cc
            if 0 <= rr < rows and 0 <= cc < cols and j < a.nodes:
                nbrs.append(j)
        lines.append("    hotspots:")
        for j in nbrs:
            lines.append("      - {id: to-%s, target: %s}" % (nid(j), nid(j)))
    with open(os.path.join(a.outdir, "tour.yaml"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(os.path.join(a.outdir, "tour.yaml"), "nodes:", a.nodes, "base maps:", len(bases))


if __name__ == "__main__":
    main()
