"""Every example runs (--quick) and writes its plot."""
import os
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR
from test_plots import png_info, svg_series

EXAMPLES = {
    "tweak_light.py": ("tweak_light.png", None),
    "explain_pixel.py": ("explain_pixel.svg", ["R", "G", "B"]),
    "thesis_table.py": ("thesis_table.svg", ["prepare", "build", "render"]),
    "sweep_pareto.py": ("sweep_pareto.svg", ["rows", "pareto"]),
}


def test_every_example_is_tested():
    found = {f for f in os.listdir(os.path.join(SOURCE_DIR, "examples")) if f.endswith(".py") and not f.startswith("_")}
    assert found == set(EXAMPLES)


@pytest.mark.parametrize("script", sorted(EXAMPLES))
def test_example_runs_and_writes_its_plot(script, tmp_path):
    plot, series = EXAMPLES[script]
    r = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "examples", script), "--quick", "--out", str(tmp_path)],
                       capture_output=True, text=True, env=dict(os.environ, OSG_NOTIFY_LEVEL="FATAL"), timeout=300)
    assert r.returncode == 0, r.stderr
    path = tmp_path / plot
    assert ("wrote " + str(path)) in r.stdout
    if plot.endswith(".svg"):
        assert svg_series(path) == series
    else:
        w, h, _ = png_info(path)
        assert w > 500 and h > 100
