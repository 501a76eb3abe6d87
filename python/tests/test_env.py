"""seil.make and the environment: gymnasium's shapes, dtypes and episode loop."""
import numpy as np
import pytest

import seil


def test_tasks_lists_every_task():
    assert set(seil.tasks()) == {"block_stacking", "block_in_bowl", "drawer_opening", "shoe_packing", "trash_tidying"}


def test_observation_shapes_and_dtypes():
    env = seil.make("block_stacking", seed=3, cameras=64, image_size=64)
    obs, info = env.reset()
    assert isinstance(info["seed"], int)
    assert obs["depth"].shape == (2, 64, 64) and obs["depth"].dtype == np.float32
    assert obs["segments"].shape == (2, 64, 64) and obs["segments"].dtype == np.uint8
    assert obs["cloud"].ndim == 2 and obs["cloud"].shape[1] == 3 and obs["cloud"].dtype == np.float32
    assert obs["cloud_segments"].shape == (obs["cloud"].shape[0],)
    assert obs["pose"].shape == (4,) and obs["pose"].dtype == np.float64
    np.testing.assert_allclose(obs["pose"], [0.45, 0.0, 0.2, 0.0], atol=2e-3)
    assert obs["holding"] is False and 0.0 <= obs["opening"] <= 1.0
    assert obs["image"].shape == (2, 64, 64) and obs["image"].dtype == np.float32
    np.testing.assert_array_equal(env.observation()["image"], obs["image"])


def test_the_expert_solves_an_episode():
    env = seil.make("block_stacking", seed=0, cameras=64)
    env.reset(seed=11)
    terminated = truncated = False
    while not (terminated or truncated):
        action = env.expert_action()
        assert action.shape == (5,)
        obs, reward, terminated, truncated, info = env.step(action)
    assert terminated and reward == 1.0 and info["success"]
    assert 0 < env.steps <= env.max_steps
    with pytest.raises(ValueError, match="the episode is over"):
        env.step(action)


def test_reset_is_deterministic_per_seed():
    a = seil.make("block_in_bowl", cameras=64)
    b = seil.make("block_in_bowl", cameras=64)
    np.testing.assert_array_equal(a.reset(seed=5)[0]["cloud"], b.reset(seed=5)[0]["cloud"])


def test_custom_cameras():
    env = seil.make("block_stacking", cameras=[{"name": "top", "eye_W": [0.45, 0.0, 1.0], "resolution": 32}])
    obs, _ = env.reset(seed=1)
    assert obs["depth"].shape == (1, 32, 32)
    assert env.simulation["cameras"][0]["name"] == "top"


def test_render_gives_an_rgb_picture():
    env = seil.make("block_stacking", cameras=32)
    env.reset(seed=1)
    picture = env.render(width=64, height=48)
    assert picture.shape == (48, 64, 3) and picture.dtype == np.uint8 and picture.any()


def test_project_shapes_and_holding_plane():
    env = seil.make("block_stacking", cameras=64)
    obs, _ = env.reset(seed=2)
    image = seil.project(obs["cloud"], obs["pose"], opening=obs["opening"], holding=True, size=32, extent=0.3)
    assert image.shape == (2, 32, 32) and image.dtype == np.float32
    assert (image[1] == 1.0).all()
    same = seil.project(obs["cloud"], obs["pose"], opening=obs["opening"], holding=obs["holding"])
    np.testing.assert_array_equal(same, obs["image"])


def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match="unknown task 'stacking'"):
        seil.make("stacking")
    env = seil.make("block_stacking", cameras=32)
    with pytest.raises(ValueError, match="call reset"):
        env.step([1, 0, 0, 0, 0])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action .* must be 5 numbers, got 3"):
        env.step([1, 0, 0])
    with pytest.raises(ValueError, match="cloud must be an N x 3 array"):
        seil.project(np.zeros((4, 2), np.float32), [0.45, 0, 0.2, 0])
    with pytest.raises(ValueError):
        seil.project(np.zeros((0, 3), np.float32), [0.45, 0, 0.2, 0])


def test_help_and_docstrings():
    for thing in (seil.make, seil.project, seil.Environment.step, seil.TrainingBuffer.batch, seil.Policy.act,
                  seil.collect, seil.train, seil.evaluate, seil.DemoFile):
        assert thing.__doc__ and len(thing.__doc__) > 40, thing
    import pydoc

    assert "TrainingBuffer" in pydoc.render_doc(seil, renderer=pydoc.plaintext)
