"""The examples run, at tiny sizes."""
import os
import subprocess
import sys

from conftest import SOURCE_DIR


def run_example(name, *args, cwd=None):
    r = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / name), *map(str, args)], capture_output=True,
                       text=True, timeout=300, cwd=cwd, env=dict(os.environ))
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_train_my_model(demos):
    out = run_example("train_my_model.py", "--data", demos, "--demos", 2, "--steps", 3, "--batch", 8, "--episodes", 1)
    assert "step 3/3" in out and "successes" in out


def test_inspect_data(demos, tmp_path):
    out = run_example("inspect_data.py", demos, "--step", 3, "--out", tmp_path / "figure.png")
    assert "block_stacking" in out
    assert (tmp_path / "figure.png").stat().st_size > 0


def test_bench(demos):
    out = run_example("bench.py", "--data", demos, "--protocol", "cpu", "--size", 8, "--batches", 2, "--repeats", 1)
    assert "Python overhead" in out
