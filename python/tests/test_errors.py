"""seil's failures as Python exceptions with the command line's messages, and Ctrl-C."""
import os
import signal
import threading
import time

import pytest

import seil
from conftest import run_seil


def test_messages_are_the_command_lines(tmp_path):
    r = run_seil("collect", "--task", "stacking", "--episodes", 1, "--out", tmp_path / "cli")
    assert r.returncode != 0
    with pytest.raises(ValueError) as error:
        seil.collect("stacking", 1, 0, str(tmp_path / "py"))
    assert str(error.value) in r.stderr


def test_missing_files_raise_file_not_found(tmp_path):
    missing = str(tmp_path / "missing.h5")
    for call in (lambda: seil.DemoFile(missing), lambda: seil.TrainingBuffer(missing),
                 lambda: seil.Policy.load(str(tmp_path / "missing.ckpt")),
                 lambda: seil.train(missing, str(tmp_path / "run"), steps=1)):
        with pytest.raises(FileNotFoundError, match="missing"):
            call()


def test_a_damaged_file_is_a_value_error(tmp_path):
    damaged = tmp_path / "damaged.h5"
    damaged.write_bytes(b"not an HDF5 file")
    with pytest.raises(ValueError, match="damaged.h5"):
        seil.DemoFile(str(damaged))


def test_ctrl_c_interrupts_a_long_call(tmp_path):
    before = signal.getsignal(signal.SIGINT)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    start = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt, match="interrupted"):
            seil.collect("block_stacking", 10000, 0, str(tmp_path), camera_resolution=32, workers=1)
    finally:
        timer.cancel()
    assert time.monotonic() - start < 20
    assert not (tmp_path / "demos.h5").exists()
    # Python's own handler is back, and seil works on.
    assert signal.getsignal(signal.SIGINT) is before
    assert seil.collect("block_stacking", 1, 0, str(tmp_path / "after"), camera_resolution=32)["episodes"] == 1


def test_ctrl_c_interrupts_a_python_policy_evaluation():
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            seil.evaluate(policy=lambda obs: [1, 0, 0, 0, 0], task="block_stacking", episodes=1000, cameras=32)
    finally:
        timer.cancel()
