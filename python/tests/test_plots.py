"""specula.plot and the CLI's --plot: valid SVG/PNG files with the expected series."""
import json
import os
import re
import struct
import xml.etree.ElementTree as ET
import zlib

import pytest

from conftest import MIRROR, cli, cli_error


def svg_elements(path):
    """{series: number of drawn elements} of an SVG: its <g id="series:NAME[/i]">
    groups (plot.py sets the gids), in order."""
    root = ET.parse(path).getroot()  # a parse error fails the test: not valid XML
    assert root.tag.endswith("svg")
    found = {}
    for g in root.iter():
        gid = g.get("id") or ""
        if gid.startswith("series:"):
            name = gid[len("series:"):].split("/")[0]
            found[name] = found.get(name, 0) + 1
    return found


def svg_series(path):
    return list(svg_elements(path))


def png_info(path):
    """(width, height, text chunks) of a PNG, checking the signature and every chunk's CRC."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks, texts = 8, [], {}
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(kind + body) == crc, kind
        chunks.append(kind)
        if kind == b"tEXt":
            k, v = body.split(b"\0", 1)
            texts[k.decode()] = v.decode("latin-1")
        pos += 12 + n
    assert chunks[0] == b"IHDR" and chunks[-1] == b"IEND" and b"IDAT" in chunks
    w, h = struct.unpack(">II", data[16:24])
    return w, h, texts


@pytest.fixture(scope="module")
def bench_report(tmp_path_factory):
    p = tmp_path_factory.mktemp("bench") / "bench.json"
    cli("bench", MIRROR, "--accel", "embree,kdtree", "--threads", "1", "--repeat", 1, "--width", 48, "--height", 28,
        "--with-thesis", "--quiet", "--out", p)
    return json.load(open(p))


@pytest.fixture(scope="module")
def sweep_report(tmp_path_factory):
    p = tmp_path_factory.mktemp("sweep") / "sweep.json"
    cli("sweep", MIRROR, "--vary", "mip=off,aniso", "--vary", "spp=1,2", "--repeat", 1, "--width", 48, "--height", 28,
        "--quiet", "--out", p)
    return json.load(open(p))


def test_bench_bars_has_one_series_per_stage(bench_report, tmp_path):
    from specula import plot

    svg, png = tmp_path / "b.svg", tmp_path / "b.png"
    plot.bench_bars(bench_report, out=svg)
    assert svg_series(svg) == ["prepare", "build", "render"]
    plot.bench_bars(bench_report["rows"], out=png)
    w, h, texts = png_info(png)
    assert w > 300 and h > 200
    assert texts["Description"] == "series: prepare; build; render"
    # One bar per row in each series.
    assert svg_elements(svg) == {st: len(bench_report["rows"]) for st in ("prepare", "build", "render")}


def test_sweep_pareto_has_the_rows_and_the_front(sweep_report, tmp_path):
    from specula import plot

    svg = tmp_path / "s.svg"
    plot.sweep_pareto(sweep_report, out=svg)
    assert svg_series(svg) == ["rows", "pareto"]
    front = plot.pareto_rows(sweep_report)
    assert front and all(r["pareto"] for r in front)
    assert [r["time_s"] for r in front] == sorted(r["time_s"] for r in front)


def test_scaling_fit_has_one_series_per_image_size(specula, tmp_path):
    from specula import plot

    rows = specula.scaling(triangles=[200, 800, 3200], resolutions=[(32, 18), (48, 27)], threads=[1], repeat=1)
    svg = tmp_path / "f.svg"
    plot.scaling_fit(rows, out=svg)
    assert svg_series(svg) == ["32x18", "48x27"]
    b, a = plot.fit_power_law([1, 10, 100], [3, 30, 300])
    assert b == pytest.approx(1) and a == pytest.approx(3)


def test_a_plot_is_written_whole_or_not_at_all(bench_report, tmp_path):
    from specula import plot

    with pytest.raises(ValueError, match="as .svg or .png"):
        plot.bench_bars(bench_report, out=tmp_path / "b.pdf")
    assert os.listdir(tmp_path) == []


def test_cli_plot_of_bench_sweep_and_scaling(tmp_path):
    cli("bench", MIRROR, "--accel", "embree", "--threads", 1, "--repeat", 1, "--width", 32, "--height", 18, "--quiet",
        "--plot", tmp_path / "bench.svg")
    assert svg_series(tmp_path / "bench.svg") == ["prepare", "build", "render"]
    cli("sweep", MIRROR, "--vary", "spp=1,2", "--repeat", 1, "--width", 32, "--height", 18, "--quiet", "--plot",
        tmp_path / "sweep.png")
    assert png_info(tmp_path / "sweep.png")[2]["Description"] == "series: rows; pareto"
    r = cli("bench", "--scaling", "--triangles", "200,800", "--resolutions", "32x18", "--threads", 1, "--repeat", 1,
            "--quiet", "--plot", tmp_path / "scaling.svg")
    assert svg_series(tmp_path / "scaling.svg") == ["32x18"]
    assert "<svg" not in r.stdout and "<?xml" not in r.stdout
    assert sorted(os.listdir(tmp_path)) == ["bench.svg", "scaling.svg", "sweep.png"]  # no temporary left


def test_cli_plot_refuses_a_bad_path_before_measuring(tmp_path):
    msg = cli_error("bench", MIRROR, "--repeat", 1, "--plot", tmp_path / "table.pdf")
    assert msg == f"--plot {tmp_path / 'table.pdf'}: the plot is written as .svg or .png"
    msg = cli_error("sweep", MIRROR, "--vary", "spp=1,2", "--plot", tmp_path / "no-folder" / "s.svg")
    assert "no-folder" in msg
    env = dict(os.environ, SPECULA_PYTHON="/nonexistent/python3")
    r = cli("bench", MIRROR, "--plot", tmp_path / "t.svg", check=False, env=env)
    assert r.returncode == 1 and "needs /nonexistent/python3 with matplotlib" in r.stderr
    assert os.listdir(tmp_path) == []
