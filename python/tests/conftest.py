"""Shared fixtures: one tiny demonstration file per test process (two block-stacking
demonstrations seen by 64-pixel cameras) and the `seil` program the comparisons run."""
import os
import pathlib
import subprocess

import pytest

import seil

SOURCE_DIR = pathlib.Path(os.environ.get("SEIL_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


def seil_binary():
    binary = os.environ.get("SEIL_BINARY") or str(pathlib.Path(seil.__file__).resolve().parents[2] / "seil")
    if not os.path.exists(binary):
        pytest.skip(f"the seil program is not built ({binary})")
    return binary


def run_seil(*args):
    """Runs the command-line program; returns the completed process (output captured)."""
    return subprocess.run([seil_binary(), *map(str, args)], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="session")
def demos(tmp_path_factory):
    out = tmp_path_factory.mktemp("collect")
    seil.collect("block_stacking", 2, 0, str(out), camera_resolution=64, workers=1)
    return str(out / "demos.h5")
