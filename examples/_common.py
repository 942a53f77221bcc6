"""What the examples share: the repository's paths, the command line
(--out DIR, --quick), and the import of `specula` from build/python."""
import argparse
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = os.path.join(ROOT, "scenes")
MIRROR = os.path.join(SCENES, "mirror-lights.osgt")
# The module as the build leaves it, unless PYTHONPATH already names one.
sys.path.append(os.path.join(ROOT, "build", "python"))


def arguments(description):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--out", default="out/examples", help="folder for the plots (default out/examples)")
    p.add_argument("--quick", action="store_true", help="small images and one run (what the tests use)")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    return a
