"""Reproduce the thesis's table 4.1 with a plot: the thesis scene at 510x302,
depth 2, timed with Embree, OSG's kd-trees and OSG's plain intersection on
1 and 2 threads beside the thesis's own rows, as
`specula bench scenes/mirror-lights.osgt --accel embree,kdtree,none --threads 1,2
 --width 510 --height 302 --depth 2 --repeat 5 --with-thesis` measures it.

    PYTHONPATH=build/python /usr/bin/python3 examples/thesis_table.py [--out DIR] [--quick]
"""
import os

from _common import MIRROR, arguments

import specula
from specula.plot import bench_bars


def main():
    a = arguments(__doc__.splitlines()[0])
    if a.quick:  # the tests: a small image, one run, `none` extrapolated from a few rows
        rows = specula.bench(MIRROR, accel=["embree", "kdtree", "none"], threads=[1], repeat=1, width=64,
                             height=38, depth=2, none_budget=0.05, with_thesis=True)
    else:
        rows = specula.bench(MIRROR, accel=["embree", "kdtree", "none"], threads=[1, 2], repeat=5, width=510,
                             height=302, depth=2, with_thesis=True)
    print(f"{'configuration':<34} {'prepare':>10} {'build':>10} {'render':>10} {'total':>10} {'speed-up':>9}")
    for r in rows:
        st = r["stages_s"]
        print(f"{r['label']:<34} " + " ".join(f"{st[k]['median']:>10.4g}" for k in ("prepare", "build", "render",
                                                                                   "total"))
              + f" {r['speedup']:>9.4g}")
    measured = [r for r in rows if not r["quoted"]]
    fastest = min(measured, key=lambda r: r["stages_s"]["total"]["median"])
    print(f"fastest: {fastest['label']}, total {fastest['stages_s']['total']['median'] * 1e3:.2f} ms")
    out = os.path.join(a.out, "thesis_table.svg")
    bench_bars(rows, out=out)
    print("wrote", out)


if __name__ == "__main__":
    main()
