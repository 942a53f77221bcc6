"""CLI progress: a bar on a terminal (a pseudo-terminal here), plain lines
otherwise, nothing with --quiet, never on stdout or in --out files."""
import json
import os
import pty
import re
import select
import subprocess

import pytest

from conftest import BINARY, MIRROR, SCENES

# Long enough to draw a few bars (OSG's plain intersection, one thread).
SLOW_RENDER = ["--width", "320", "--height", "190", "--accel", "none", "--spp", "2", "--threads", "1"]


def run_on_pty(args, delay="0", extra_env=None):
    """Runs specula with stderr on a pseudo-terminal and stdout on a pipe;
    returns (exit code, stdout, what the terminal got)."""
    master, slave = pty.openpty()
    env = dict(os.environ, OSG_NOTIFY_LEVEL="FATAL", SPECULA_PROGRESS_DELAY=delay, **(extra_env or {}))
    p = subprocess.Popen([BINARY, *map(str, args)], stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave,
                         env=env)
    os.close(slave)
    tty = b""
    while True:
        r, _, _ = select.select([master], [], [], 120)
        if not r:
            break
        try:
            chunk = os.read(master, 65536)
        except OSError:  # EIO: the child's end closed
            break
        if not chunk:
            break
        tty += chunk
    out = p.stdout.read().decode()
    p.wait()
    os.close(master)
    return p.returncode, out, tty.decode(errors="replace")


def run_piped(args, delay="0"):
    env = dict(os.environ, OSG_NOTIFY_LEVEL="FATAL", SPECULA_PROGRESS_DELAY=delay)
    return subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True, env=env)


BAR = re.compile(r"\r\x1b\[Krender \[[#.]{24}\] +\d+% \d+/\d+ tiles  [\d.:]+( s)? elapsed")


def test_render_draws_a_bar_on_a_terminal_and_keeps_stdout_clean(tmp_path):
    out_png = tmp_path / "x.png"
    rc, out, tty = run_on_pty(["render", MIRROR, "--out", out_png, *SLOW_RENDER])
    assert rc == 0, tty
    assert len(BAR.findall(tty)) >= 2, repr(tty[-500:])
    assert "ETA" in tty
    assert tty.rstrip("\r\n").endswith("\x1b[K")  # erased at the end
    assert "tiles" not in out and "\r" not in out and out.startswith(MIRROR + " -> ")
    assert open(out_png, "rb").read(4) == b"\x89PNG"


def only_warnings(tty):
    # --quiet silences the progress; the scene's warnings (differs from GL, ...) still reach stderr.
    return all(line.startswith("warning: ") for line in tty.replace("\r", "").splitlines() if line)


def test_quiet_silences_it(tmp_path):
    rc, out, tty = run_on_pty(["render", MIRROR, "--out", tmp_path / "x.png", *SLOW_RENDER, "--quiet"])
    assert rc == 0 and only_warnings(tty) and not BAR.findall(tty) and "ETA" not in tty, repr(tty[-500:])
    rc, out, tty = run_on_pty(["render", MIRROR, "--out", tmp_path / "y.png", *SLOW_RENDER, "--quiet", "--mip", "gl"])
    assert rc == 0 and tty == ""  # a render the tracer has nothing to say about: nothing at all
    rc, out, tty = run_on_pty(["bench", MIRROR, "--accel", "embree", "--threads", 1, "--repeat", 1, "--width", 32,
                               "--height", 18, "--quiet"])
    assert rc == 0 and only_warnings(tty) and not BAR.findall(tty), repr(tty[-500:])


def test_plain_lines_when_not_a_terminal(tmp_path):
    r = run_piped(["render", MIRROR, "--out", tmp_path / "x.png", *SLOW_RENDER])
    assert r.returncode == 0
    assert "\r" not in r.stderr and "\x1b" not in r.stderr
    assert re.search(r"^render: \d+% \(\d+/\d+ tiles\), [\d.]+ s elapsed", r.stderr, re.M), r.stderr
    assert re.search(r"^render: done in [\d.]+ s$", r.stderr, re.M), r.stderr
    assert "tiles" not in r.stdout


def test_a_short_job_prints_nothing(tmp_path):
    # The default delay: no progress for what ends within a second (of counting).
    r = run_piped(["render", MIRROR, "--out", tmp_path / "x.png", "--width", 16, "--height", 10], delay="1")
    assert r.returncode == 0 and "tiles" not in r.stderr and "elapsed" not in r.stderr


def test_bench_on_a_terminal_keeps_json_out_of_it(tmp_path):
    out_json = tmp_path / "b.json"
    rc, out, tty = run_on_pty(["bench", MIRROR, "--accel", "embree,kdtree", "--threads", 1, "--repeat", 2, "--width",
                               48, "--height", 28, "--out", out_json])
    assert rc == 0, tty
    assert re.search(r"bench \[[#.]{24}\] +\d+% \d+/6 runs", tty), repr(tty)
    assert "warm-up embree" in tty  # the run lines, above the bar
    report = json.load(open(out_json))  # only the report: it parses
    assert "runs" not in open(out_json).read().replace('"runs"', "")
    assert "\r" not in out and "elapsed" not in out and "| embree, 1 thread" in out


def test_sweep_scaling_and_export_pov_show_progress(tmp_path):
    rc, out, tty = run_on_pty(["sweep", MIRROR, "--vary", "spp=1,2", "--repeat", 1, "--width", 48, "--height", 28,
                               "--out", tmp_path / "s.json"])
    assert rc == 0 and re.search(r"sweep \[[#.]{24}\] +\d+% \d+/6 renders", tty), repr(tty)
    json.load(open(tmp_path / "s.json"))
    rc, out, tty = run_on_pty(["bench", "--scaling", "--triangles", "200,800", "--resolutions", "32x18", "--threads",
                               1, "--repeat", 1, "--out", tmp_path / "sc.csv"])
    assert rc == 0 and re.search(r"bench --scaling \[[#.]{24}\] +\d+% \d+/4 runs", tty), repr(tty)
    assert "elapsed" not in open(tmp_path / "sc.csv").read() and "\r" not in out
    r = run_piped(["export-pov", MIRROR, "--out", tmp_path / "m.pov"])
    assert r.returncode == 0
    assert re.search(r"^export-pov: \d+% \(\d+/\d+ triangles\)", r.stderr, re.M), r.stderr
    assert "elapsed" not in open(tmp_path / "m.pov").read()
