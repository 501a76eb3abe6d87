"""A checkpoint trained by `seil train` acts from Python as in `seil eval`; seil.train and
seil.evaluate return the commands' summaries."""
import json

import numpy as np
import pytest
import torch

import seil
from conftest import run_seil


@pytest.fixture(scope="module")
def checkpoint(demos, tmp_path_factory):
    out = tmp_path_factory.mktemp("train")
    r = run_seil("train", "--data", demos, "--method", "cnn_bc", "--steps", 2, "--eval-episodes", 0, "--out", out)
    assert r.returncode == 0, r.stderr
    return str(out / "last.ckpt")


def test_policy_shapes(checkpoint, demos):
    policy = seil.Policy.load(checkpoint)
    assert policy.task == "block_stacking" and policy.method == "cnn_bc" and policy.step == 2
    n = policy.image_size
    actions = policy.actions(torch.zeros(3, 2, n, n))
    assert actions.shape == (3, 5) and actions.dtype == torch.float32 and actions.abs().max() <= 1.0
    action = policy.act(seil.DemoFile(demos).observation(0, 0))
    assert action.shape == (5,) and action.dtype == np.float64
    with pytest.raises(ValueError, match=f"images must be B x 2 x {n} x {n}, got 3 x 1 x {n} x {n}"):
        policy.actions(torch.zeros(3, 1, n, n))


def test_acts_as_in_seil_eval(checkpoint, tmp_path):
    episodes, seed = 1, 77
    r = run_seil("eval", "--checkpoint", checkpoint, "--episodes", episodes, "--seed", seed, "--workers", 1,
                 "--out", tmp_path / "eval")
    assert r.returncode == 0, r.stderr
    cli = json.loads((tmp_path / "eval" / "summary.json").read_text())

    policy = seil.Policy.load(checkpoint)
    env = seil.make(policy.task, cameras=policy.simulation["cameras"])
    ours = []
    for episode_seed in seil.evaluation_seeds(episodes, seed, exclude=policy.demo_seeds):
        obs, _ = env.reset(seed=episode_seed)
        policy.begin_episode(episode_seed)
        terminated = truncated = False
        while not (terminated or truncated):
            obs, _, terminated, truncated, _ = env.step(policy.act(obs))
        ours.append({"seed": episode_seed, "success": bool(terminated), "steps": env.steps})
    assert ours == cli["per_episode"]


def test_a_python_policy_through_the_evaluator():
    calls = []

    class Still:
        def __call__(self, obs):
            calls.append(obs["image"].shape)
            return [1.0, 0.0, 0.0, 0.02, 0.0]

        def begin_episode(self, seed):
            calls.append(seed)

    summary = seil.evaluate(policy=Still(), task="block_stacking", episodes=1, seed=5, cameras=32, image_size=32)
    assert summary["episodes"] == 1 and summary["successes"] == 0
    assert calls[0] == seil.evaluation_seeds(1, 5)[0]
    assert calls[1] == (2, 32, 32) and len(calls) == 1 + summary["per_episode"][0]["steps"]

    short = seil.evaluate(policy=Still(), task="block_stacking", episodes=1, seed=5, cameras=32, image_size=32,
                          max_steps=3)
    assert short["per_episode"][0]["steps"] == 3

    def broken(obs):
        raise RuntimeError("my policy failed")

    with pytest.raises(RuntimeError, match="my policy failed"):
        seil.evaluate(policy=broken, task="block_stacking", episodes=1, cameras=32)


def test_random_floor_as_in_seil_eval(tmp_path):
    r = run_seil("eval", "--policy", "random", "--task", "block_stacking", "--episodes", 1, "--seed", 3,
                 "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    summary = seil.evaluate(policy="random", task="block_stacking", episodes=1, seed=3)
    assert summary["per_episode"] == json.loads((tmp_path / "summary.json").read_text())["per_episode"]

    limited = seil.evaluate(policy="random", task="block_stacking", episodes=2, seed=3, out=str(tmp_path / "short"),
                            max_steps=2)
    assert all(e["steps"] <= 2 for e in limited["per_episode"])
    assert json.loads((tmp_path / "short" / "config.json").read_text())["max_steps"] == 2
    with pytest.raises(ValueError, match="max_steps must be 0"):
        seil.evaluate(policy="random", task="block_stacking", episodes=1, max_steps=-1)


def test_train_returns_its_summary(demos, tmp_path):
    summary = seil.train(demos, str(tmp_path), method="cnn_bc", steps=1, eval_episodes=0, demos=1, seed=4)
    assert summary["method"] == "cnn_bc" and summary["steps"] == 1 and summary["demos"] == 1
    assert json.loads((tmp_path / "summary.json").read_text())["steps"] == 1
    assert seil.Policy.load(str(tmp_path / "last.ckpt")).step == 1
