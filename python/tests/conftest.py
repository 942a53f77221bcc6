"""Shared set-up of the Python tests (run by CTest: `ctest -R Python`, with
PYTHONPATH=build/python, SPECULA_BINARY and SPECULA_SOURCE_DIR set)."""
import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.environ.get("SPECULA_SOURCE_DIR", os.path.dirname(os.path.dirname(HERE)))
BINARY = os.environ.get("SPECULA_BINARY", os.path.join(SOURCE_DIR, "build", "specula"))
SCENES = os.path.join(SOURCE_DIR, "scenes")
MIRROR = os.path.join(SCENES, "mirror-lights.osgt")
# Small renders: the machine is shared.
SMALL = dict(width=64, height=38)


def cli(*args, check=True, env=None, **kw):
    """Runs `specula ARGS`; returns the CompletedProcess (text)."""
    env = dict(env or os.environ, OSG_NOTIFY_LEVEL="FATAL")
    r = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True, env=env, **kw)
    if check and r.returncode != 0:
        raise AssertionError(f"specula {' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}")
    return r


def cli_json(*args):
    return json.loads(cli(*args).stdout)


def cli_error(*args):
    """The message of `specula VERB: error: MESSAGE` (exit code 1)."""
    r = cli(*args, check=False)
    assert r.returncode == 1, (r.returncode, r.stderr)
    line = [l for l in r.stderr.splitlines() if ": error: " in l][-1]
    return line.split(": error: ", 1)[1]


@pytest.fixture(scope="session")
def specula():
    import specula as module

    return module


@pytest.fixture(scope="session")
def mirror_scene(specula):
    return specula.load(MIRROR)
