"""Sweep and pick a Pareto point: render every combination of texture
filtering and samples per pixel, compare each with the reference render,
and pick the fastest setting on the Pareto front whose RMSE is within a
budget; plot time against RMSE with the front.

    PYTHONPATH=build/python /usr/bin/python3 examples/sweep_pareto.py [--out DIR] [--quick] [--rmse 0.02]
"""
import os
import sys

from _common import MIRROR, arguments

import specula
from specula.plot import pareto_rows, sweep_pareto


def main():
    budget = 0.02
    if "--rmse" in sys.argv:
        i = sys.argv.index("--rmse")
        budget = float(sys.argv[i + 1])
        del sys.argv[i:i + 2]
    a = arguments(__doc__.splitlines()[0])
    size = dict(width=96, height=57) if a.quick else dict(width=510, height=302)
    vary = {"mip": ["off", "trilinear", "aniso"], "spp": [1, 4] if a.quick else [1, 4, 16]}
    rows = specula.sweep(MIRROR, vary, repeat=1 if a.quick else 3, **size)
    for r in rows:
        print(f"{', '.join(f'{k}={v}' for k, v in r['varied'].items()):<24} time {r['time_s'] * 1e3:8.2f} ms  "
              f"RMSE {r['rmse']:.5f}{'  Pareto' if r['pareto'] else ''}")
    front = pareto_rows(rows)
    good = [r for r in front if r["rmse"] <= budget]
    pick = good[0] if good else front[-1]  # the fastest within the budget, else the most accurate
    print(f"pick (RMSE <= {budget}): {pick['varied']}: {pick['time_s'] * 1e3:.2f} ms, RMSE {pick['rmse']:.5f}, "
          f"{pick['speedup']:.2f}x the reference's speed")
    out = os.path.join(a.out, "sweep_pareto.svg")
    fig = sweep_pareto(rows)
    ax = fig.axes[0]
    ax.plot([pick["time_s"]], [pick["rmse"]], "*", ms=16, color="#ffb703", mec="black", label="picked")
    ax.legend(fontsize=8)
    from specula.plot import save

    save(fig, out)
    print("wrote", out)


if __name__ == "__main__":
    main()
