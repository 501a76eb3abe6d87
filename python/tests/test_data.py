"""Demonstration files, the projection against `seil inspect`, and training batches as tensors."""
import json
import pathlib
import zlib

import numpy as np
import pytest
import torch

import seil
from conftest import SOURCE_DIR, run_seil


def test_demo_file_arrays(demos):
    f = seil.DemoFile(demos)
    assert f.task == "block_stacking" and len(f) == f.episodes == 2
    steps = f.steps
    assert steps.dtype == np.int64 and (steps > 0).all()
    e = f.episode(1)
    t = steps[1]
    assert e["success"] and isinstance(e["seed"], int)
    assert e["actions"].shape == (t, 5) and e["actions"].dtype == np.float64
    assert e["actions_normalized"].shape == (t, 5) and np.abs(e["actions_normalized"]).max() <= 1.0
    assert e["poses"].shape == (t + 1, 4) and e["opening"].shape == (t + 1,) and e["holding"].dtype == bool
    np.testing.assert_array_equal(f.actions(0), f[0]["actions"])
    cloud = f.cloud(0, 3)
    assert cloud.ndim == 2 and cloud.shape[1] == 3 and cloud.dtype == np.float32
    assert len(f.clouds(0)) == steps[0] + 1
    assert f.header["seeds"] == [f[0]["seed"], f[1]["seed"]]
    with pytest.raises(IndexError):
        f.episode(2)


def test_the_checksum_block_is_what_docs_datasets_md_says(demos, tmp_path):
    data = pathlib.Path(demos).read_bytes()
    block = b"seil demonstration file checksum 1\ncrc32 %08x\nsize %d\n" % (zlib.crc32(data[512:]), len(data))
    assert data[:512] == block.ljust(512, b"\0") and data[512:516] == b"\x89HDF"
    assert seil.DemoFile(demos).header["checksum_verified"] is True
    # A byte changed after the block: refused, naming the file, before anything is decoded.
    damaged = tmp_path / "damaged.h5"
    damaged.write_bytes(data[:-1] + bytes([data[-1] ^ 1]))
    with pytest.raises(ValueError, match="damaged.h5: damaged: the CRC-32 of its bytes is"):
        seil.DemoFile(str(damaged))


def test_a_file_without_a_checksum_is_refused_until_upgraded(tmp_path):
    old = str(SOURCE_DIR / "fuzz" / "corpus" / "demo_file" / "block_in_bowl_32px.h5")
    with pytest.raises(ValueError, match=r"has no checksum .*`seil upgrade .*block_in_bowl_32px.h5 NEW.h5`"):
        seil.DemoFile(old)
    out = str(tmp_path / "demos.h5")
    assert seil.upgrade(old, out) == {"demos": 1, "total_steps": 29, "had_checksum": False, "written": True}
    f = seil.DemoFile(out)
    assert f.header["checksum_verified"] is True and f.steps.tolist() == [29]
    assert seil.upgrade(out, out)["written"] is False
    with pytest.raises(FileNotFoundError, match="missing.h5"):
        seil.upgrade(str(tmp_path / "missing.h5"), out)
    damaged = str(SOURCE_DIR / "tests" / "data" / "hdf5_damaged_attribute_message.h5")
    with pytest.raises(ValueError, match="hdf5_damaged_attribute_message.h5: "):
        seil.upgrade(damaged, str(tmp_path / "from_damaged.h5"))
    assert not (tmp_path / "from_damaged.h5").exists() and not (tmp_path / "from_damaged.h5.partial").exists()


def test_collect_returns_the_summary(tmp_path):
    summary = seil.collect("block_in_bowl", 1, 4, str(tmp_path), camera_resolution=32, workers=1)
    assert summary["episodes"] == 1 and summary["task"] == "block_in_bowl"
    assert json.loads((tmp_path / "summary.json").read_text()) == summary


def test_project_equals_the_image_seil_inspect_draws(demos, tmp_path):
    episode, step = 0, 5
    out = tmp_path / "inspect"
    r = run_seil("inspect", "--data", demos, "--episode", episode, "--step", step, "--out", out, "--rotations", 1)
    assert r.returncode == 0, r.stderr
    import matplotlib.image

    drawn = np.round(matplotlib.image.imread(str(out / "observation.png"))[..., :3] * 255).astype(np.uint8)
    f = seil.DemoFile(demos)
    e = f.episode(episode)
    image = seil.project(f.cloud(episode, step), e["poses"][step], opening=e["opening"][step],
                         holding=bool(e["holding"][step]))
    picture = seil.picture(image, action=e["actions_normalized"][step], max_depth=e["poses"][step][2] + 0.02)
    np.testing.assert_array_equal(picture, drawn)
    np.testing.assert_array_equal(f.observation(episode, step)["image"], image)


def test_batch_shapes_and_dtypes(demos):
    buffer = seil.TrainingBuffer(demos, method="seil", demos=1, seed=3)
    assert len(buffer) > 0 and buffer.demos == 1 and buffer.counts["simulated"] > 0
    images, actions = buffer.batch(8)
    n = buffer.image_size
    assert images.shape == (8, 2, n, n) and images.dtype == torch.float32
    assert actions.shape == (8, 5) and actions.dtype == torch.float32
    assert actions.abs().max() <= 1.0
    assert buffer.batch()[0].shape[0] == buffer.batch_size


def test_a_batch_from_python_equals_the_cpp_buffers_batch_of_the_same_seed(demos):
    buffer = seil.TrainingBuffer(demos, method="seil", seed=9)
    reference = seil._seil._reference_batches(demos, "seil", "cpu", 0, 9, 16, 3)
    kept = []
    for images, actions in reference:
        got_images, got_actions = buffer.batch(16)
        np.testing.assert_array_equal(got_images.numpy(), images)
        np.testing.assert_array_equal(got_actions.numpy(), actions)
        kept.append(got_images)  # held tensors keep their memory: the next batch gets another
    assert len({t.data_ptr() for t in kept}) == 3
    for (images, _), held in zip(reference, kept):
        np.testing.assert_array_equal(held.numpy(), images)


def test_tensors_cross_without_copies(demos):
    t = torch.zeros(3, 4)
    seil._seil._fill(t, 2.5)
    assert (t == 2.5).all()
    view = t[1]
    seil._seil._fill(view, -1.0)
    assert (t[1] == -1.0).all() and (t[0] == 2.5).all()
    # A batch's tensors are the buffer's memory: once dropped, the next batch is filled there.
    buffer = seil.TrainingBuffer(demos, method="cnn_bc", seed=1)
    images, actions = buffer.batch(4)
    address = images.data_ptr()
    as_numpy = images.numpy()
    assert as_numpy.__array_interface__["data"][0] == address
    del images, actions, as_numpy
    assert buffer.batch(4)[0].data_ptr() == address


def test_batches_as_an_iterable_dataset(demos):
    buffer = seil.TrainingBuffer(demos, method="cnn_bc", seed=1)
    dataset = seil.BatchDataset(buffer, batch_size=4, batches=3)
    assert isinstance(dataset, torch.utils.data.IterableDataset)
    batches = list(torch.utils.data.DataLoader(dataset, batch_size=None))
    assert len(batches) == 3 and batches[0][0].shape == (4, 2, buffer.image_size, buffer.image_size)


def test_buffer_settings(demos):
    paper = seil.TrainingBuffer(demos, method="cnn_bc", protocol="paper", demos=1)
    assert paper.image_size == 128
    small = seil.TrainingBuffer(demos, method="cnn_bc", config={"buffer": {"observation": {"size_px": 32}}})
    assert small.image_size == 32 and small.config["method"] == "cnn_bc"
    with pytest.raises(ValueError, match="unknown method 'nope'"):
        seil.TrainingBuffer(demos, method="nope")
    with pytest.raises(ValueError, match="demos 5 but the file holds 2"):
        seil.TrainingBuffer(demos, demos=5)


def test_transition_simulation_of_one_step(demos):
    f = seil.DemoFile(demos)
    ts = seil.transition_simulation(f, 0, 4, breadth=3, depth=2, seed=5, image_size=64)
    samples = ts["samples"]
    assert len(samples) == 1 + 3 * 2 and samples[0]["origin"] == "expert"
    assert {s["origin"] for s in samples[1:]} <= {"simulated", "balanced"}
    counts = ts["counts"]
    assert counts["expert"] == 1 and counts["simulated"] + counts["balanced"] == 6
    np.testing.assert_array_equal(samples[0]["image"], f.observation(0, 4, image_size=64)["image"])
    np.testing.assert_allclose(samples[0]["action"], f.episode(0)["actions_normalized"][4])
    assert all(s["image"].shape == (2, 64, 64) and np.abs(s["action"]).max() <= 1.0 for s in samples)
    again = seil.transition_simulation(f, 0, 4, breadth=3, depth=2, seed=5, image_size=64)
    np.testing.assert_array_equal(again["samples"][3]["pose"], samples[3]["pose"])
    with pytest.raises(IndexError):
        seil.transition_simulation(f, 0, 10000)


def test_transition_simulation_carries_a_held_object_only_with_holding(demos):
    f = seil.DemoFile(demos)
    holding = f.episode(0)["holding"]
    # A step in the middle of the carry: held before and after, so nothing is grasped or released.
    step = next(t for t in range(1, len(holding) - 1) if holding[t - 1] and holding[t] and holding[t + 1])
    carried = seil.transition_simulation(f, 0, step, breadth=4, seed=3, image_size=64)
    refused = seil.transition_simulation(f, 0, step, breadth=4, seed=3, image_size=64, holding=False)
    assert refused["counts"]["rejected_holding"] == 4 and refused["counts"]["simulated"] == 0
    assert carried["counts"]["rejected_holding"] == 0 and carried["counts"]["simulated"] > 0
    simulated = [s for s in carried["samples"] if s["origin"] == "simulated"]
    assert all(s["holding"] and s["image"].shape == (2, 64, 64) for s in simulated)
    # Each simulated pose is a new one, so the carried cube gives each its own image.
    assert not np.array_equal(simulated[0]["image"], carried["samples"][0]["image"])


def test_a_pause_gets_no_simulated_samples_unless_min_motion_is_0(demos):
    f = seil.DemoFile(demos)
    actions = f.episode(0)["actions_normalized"]
    # A step of a millimetre or two, the gripper command unchanged: the expert's pause.
    pause = next(t for t in range(1, len(actions))
                 if np.abs(actions[t, 1:]).max() < 0.2 and actions[t, 0] == actions[t - 1, 0])
    left = seil.transition_simulation(f, 0, pause, breadth=4, seed=3, image_size=64)
    assert len(left["samples"]) == 1 and left["counts"]["pauses"] == 1
    every = seil.transition_simulation(f, 0, pause, breadth=4, seed=3, image_size=64, min_motion=0)
    assert len(every["samples"]) == 5 and every["counts"]["pauses"] == 0
    buffer = seil.TrainingBuffer(demos, method="seil")
    c = buffer.counts
    assert c["pauses"] > 0 and len(buffer) == 5 * c["expert"] - 4 * c["pauses"]
