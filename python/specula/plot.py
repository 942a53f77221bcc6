"""Plots of Specula's reports with matplotlib (Debian's python3-matplotlib).

    bench_bars(rows)     the thesis-style bar chart of a bench table: prepare,
                         build and render stacked per configuration, log time axis
    sweep_pareto(rows)   time against RMSE for every sweep row, the Pareto front joined
    scaling_fit(rows)    the scaling study: render CPU seconds against triangles,
                         log-log, one series per image size with its least-squares fit

Each takes the rows of specula.bench/sweep/scaling (or the report dict with
"rows", or the JSON/CSV file `--out` wrote), draws into `ax` when given,
writes `out` (.svg or .png, atomically) when given, and returns the Figure.
Every series is an artist with gid "series:NAME" (bars: each bar "series:NAME/i"),
so an SVG names its series; a PNG lists them in its Description text.

The CLI's `--plot FILE` runs this file as a script:
    python3 plot.py bench|sweep|scaling REPORT.json|.csv OUT.svg|.png
It imports nothing from the compiled module, so it runs without it.
"""
import csv
import io
import json
import math
import os
import sys
import tempfile

STAGES = ("prepare", "build", "render")
STAGE_COLORS = {"prepare": "#8fb8de", "build": "#f4a259", "render": "#5b8e7d"}


def _pyplot():
    import matplotlib

    if not os.environ.get("MPLBACKEND") and "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _rows(data):
    if isinstance(data, (str, os.PathLike)):
        text = open(data).read()
        data = json.loads(text) if str(data).endswith(".json") else _csv_rows(text)
    if isinstance(data, dict):
        data = data["rows"]
    return list(data)


def _number(text):
    for conv in (int, float):
        try:
            return conv(text)
        except (TypeError, ValueError):
            pass
    return text


def _csv_rows(text):
    return [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(text))]


def _figure(ax, size):
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=size)
    else:
        fig = ax.figure
    return fig, ax


def save(fig, out):
    """Writes the figure to `out` (.svg or .png) through a temporary file in
    the same folder, renamed over `out`: never a half-written plot."""
    out = os.fspath(out)
    ext = os.path.splitext(out)[1].lower()
    if ext not in (".svg", ".png"):
        raise ValueError(f"{out}: a plot is written as .svg or .png")
    folder = os.path.dirname(os.path.abspath(out))
    fd, tmp = tempfile.mkstemp(prefix=".plot-", suffix=ext, dir=folder)
    os.close(fd)
    try:
        series = series_names(fig)
        meta = {"Title": fig.axes[0].get_title() if fig.axes else ""}
        if ext == ".png":
            meta["Description"] = "series: " + "; ".join(series)
        fig.savefig(tmp, format=ext[1:], metadata=meta, bbox_inches="tight", dpi=110)
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def _artists(fig):
    for ax in fig.axes:
        yield from ax.get_children()


def set_series(artist, name):
    """Names `artist` (a line, a collection, or a bar container) as series `name`."""
    patches = getattr(artist, "patches", None)
    if patches is not None:
        for i, p in enumerate(patches):
            p.set_gid(f"series:{name}/{i}")
    else:
        artist.set_gid("series:" + name)


def series_names(fig):
    """The series of a figure, in drawing order."""
    names = []
    for a in _artists(fig):
        gid = a.get_gid() or ""
        if gid.startswith("series:"):
            name = gid[len("series:"):].split("/")[0]
            if name not in names:
                names.append(name)
    return names


def _row_label(r):
    s = r.get("settings", {})
    label = r.get("label") or f"{s.get('accel')}, {s.get('threads')} threads"
    if r.get("quoted") and "thesis" not in label:
        label += " (thesis)"
    if r.get("extrapolated"):
        label += " *"
    return label


def bench_bars(data, out=None, ax=None, title=None):
    """Stacked bars of the median prepare, build and render seconds per row
    (the thesis's table 4.1 as a chart), time on a log axis so Embree's
    milliseconds and the thesis's minutes share it; the total above each bar."""
    rows = _rows(data)
    fig, ax = _figure(ax, (max(6.0, 1.1 * len(rows) + 2), 4.5))
    labels = [_row_label(r) for r in rows]
    xs = list(range(len(rows)))
    bottom = [0.0] * len(rows)
    floor = min([r["stages_s"][st]["median"] for r in rows for st in STAGES if r["stages_s"][st]["median"] > 0] or [1e-4])
    floor = floor / 3
    for st in STAGES:
        h = [max(0.0, r["stages_s"][st]["median"]) for r in rows]
        bars = ax.bar(xs, h, bottom=[b if b > 0 else floor for b in bottom], label=st, color=STAGE_COLORS[st],
                      width=0.65)
        set_series(bars, st)
        bottom = [b + v for b, v in zip(bottom, h)]
    for x, r in zip(xs, rows):
        t = r["stages_s"]["total"]["median"]
        ax.annotate(_seconds(t), (x, max(t, floor)), ha="center", va="bottom", fontsize=8, xytext=(0, 2),
                    textcoords="offset points")
    ax.set_yscale("log")
    ax.set_ylim(bottom=floor)
    ax.set_xticks(xs)
    ax.set_xticklabels(labels, rotation=25, ha="right", fontsize=8)
    ax.set_ylabel("seconds (median), log scale")
    scene = rows[0].get("scene", "") if rows else ""
    s0 = rows[0].get("settings", {}) if rows else {}
    ax.set_title(title or f"{os.path.basename(scene)}: {s0.get('width')}x{s0.get('height')}, depth {s0.get('depth')}")
    ax.legend(title="stage", fontsize=8)
    ax.grid(axis="y", which="both", alpha=0.3)
    if out:
        save(fig, out)
    return fig


def _seconds(t):
    if t >= 1:
        return f"{t:.3g} s"
    if t >= 1e-3:
        return f"{t * 1e3:.3g} ms"
    return f"{t * 1e6:.3g} us"


def pareto_rows(data):
    """The rows on the Pareto front of (time, RMSE), fastest first."""
    return sorted((r for r in _rows(data) if r.get("pareto")), key=lambda r: r["time_s"])


def _varied_label(r):
    return ", ".join(f"{k}={v}" for k, v in r.get("varied", {}).items())


def sweep_pareto(data, out=None, ax=None, title=None, annotate=True):
    """Every sweep row as a point of render time (median) against RMSE to the
    reference; the Pareto front joined as a step line."""
    rows = _rows(data)
    fig, ax = _figure(ax, (7, 4.5))
    pts = ax.scatter([r["time_s"] for r in rows], [r["rmse"] for r in rows], color="#7d8597", label="settings",
                     zorder=2)
    set_series(pts, "rows")
    front = pareto_rows(rows)
    (line,) = ax.plot([r["time_s"] for r in front], [r["rmse"] for r in front], "o-", color="#c1121f",
                      drawstyle="steps-post", label="Pareto front", zorder=3)
    set_series(line, "pareto")
    if annotate:
        for r in rows:
            ax.annotate(_varied_label(r), (r["time_s"], r["rmse"]), fontsize=7, xytext=(4, 3),
                        textcoords="offset points")
    ax.set_xscale("log")
    if all(r["rmse"] > 0 for r in rows):
        ax.set_yscale("log")
    ax.set_xlabel("render time [s] (median)")
    ax.set_ylabel("RMSE against the reference")
    ax.set_title(title or "speed against accuracy")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    if out:
        save(fig, out)
    return fig


def fit_power_law(x, y):
    """Least-squares exponent b and factor a of y = a x^b on log-log axes."""
    lx = [math.log(v) for v in x]
    ly = [math.log(v) for v in y]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((v - mx) ** 2 for v in lx)
    if n < 2 or sxx == 0:
        return 0.0, math.exp(my)
    b = sum((a - mx) * (c - my) for a, c in zip(lx, ly)) / sxx
    return b, math.exp(my - b * mx)


def scaling_fit(data, out=None, ax=None, title=None, threads=None, accel=None):
    """Render CPU seconds against triangle count on log-log axes, one series
    per image size (at one thread count and accelerator: the largest thread
    count and the first accelerator unless given), each with its fitted
    power law y = a n^b drawn dashed and b in the legend."""
    rows = _rows(data)
    threads = threads if threads is not None else max(r["threads"] for r in rows)
    accel = accel if accel is not None else rows[0]["accel"]
    rows = [r for r in rows if r["threads"] == threads and r["accel"] == accel]
    fig, ax = _figure(ax, (7, 4.5))
    sizes = sorted({(r["width"], r["height"]) for r in rows}, key=lambda s: s[0] * s[1])
    for w, h in sizes:
        pts = sorted((r["triangles"], r["render_cpu_median"]) for r in rows if (r["width"], r["height"]) == (w, h))
        pts = [(x, y) for x, y in pts if x > 0 and y > 0]
        if not pts:
            continue
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        b, a = fit_power_law(xs, ys)
        (line,) = ax.plot(xs, ys, "o", label=f"{w}x{h}: n^{b:.2f}")
        set_series(line, f"{w}x{h}")
        (fit,) = ax.plot(xs, [a * x ** b for x in xs], "--", color=line.get_color(), alpha=0.7)
        fit.set_gid(f"fit:{w}x{h}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("triangles")
    ax.set_ylabel("render CPU seconds (median, all threads)")
    ax.set_title(title or f"scaling: {accel}, {threads} threads")
    ax.legend(fontsize=8, title="image size: fitted exponent")
    ax.grid(alpha=0.3, which="both")
    if out:
        save(fig, out)
    return fig


KINDS = {"bench": bench_bars, "sweep": sweep_pareto, "scaling": scaling_fit}


def main(argv):
    if len(argv) != 4 or argv[1] not in KINDS:
        sys.stderr.write("usage: plot.py bench|sweep|scaling REPORT.json|.csv OUT.svg|.png\n")
        return 2
    KINDS[argv[1]](argv[2], out=argv[3])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
