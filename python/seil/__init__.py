"""seil: Simulation-augmented Equivariant Imitation Learning, from Python.

Environments, expert demonstrations, Transition-Simulation batches as torch tensors, trained
policies and the commands of the `seil` program, all running in seil's C++ core (long calls
release the GIL and stop on Ctrl-C). docs/python.md describes the API.

    import seil
    env = seil.make("block_stacking", seed=0)
    obs, info = env.reset()
    obs, reward, terminated, truncated, info = env.step(env.expert_action())
"""
import tempfile as _tempfile

# The extension's tensor conversions live in libtorch_python, which importing torch loads.
import torch as _torch

from ._seil import (  # noqa: F401
    DemoFile,
    Environment,
    Policy,
    TrainingBuffer,
    collect,
    denormalize,
    evaluation_seeds,
    make,
    normalize,
    picture,
    project,
    tasks,
    train,
    transition_simulation,
    upgrade,
)
from ._seil import _evaluate_callback, _evaluate_checkpoint

__all__ = [
    "BatchDataset",
    "DemoFile",
    "Environment",
    "Policy",
    "TrainingBuffer",
    "collect",
    "denormalize",
    "evaluate",
    "evaluation_seeds",
    "make",
    "normalize",
    "picture",
    "project",
    "tasks",
    "train",
    "transition_simulation",
    "upgrade",
]


class BatchDataset(_torch.utils.data.IterableDataset):
    """A TrainingBuffer's batches as an IterableDataset: each item is one (images, actions)
    batch, so use it with DataLoader(dataset, batch_size=None). The batches are made in C++:
    extra DataLoader workers would only repeat the same stream."""

    def __init__(self, buffer, batch_size=None, batches=None):
        self.buffer = buffer
        self.batch_size = batch_size
        self.batches = batches

    def __iter__(self):
        made = 0
        while self.batches is None or made < self.batches:
            yield self.buffer.batch(self.batch_size)
            made += 1

    def __len__(self):
        if self.batches is None:
            raise TypeError("an endless BatchDataset has no length (give batches=N)")
        return self.batches


def evaluate(checkpoint=None, policy=None, task=None, episodes=50, seed=2000003, out=None,
             workers=0, video=False, device="cpu", exclude=(), cameras=256, image_size=128,
             extent=0.6, max_steps=0):
    """Closed-loop evaluation, as `seil eval`; returns its summary (task, episodes, successes,
    success_rate, mean_steps, seconds, per_episode).

    checkpoint: a trained policy's file (or policy=seil.Policy); policy="random": the random
    floor on `task`; policy=a callable: your own policy, called with every observation
    dictionary (as Environment.observation() gives it, its 'image' of image_size pixels over
    extent metres) and returning a metric action; a callable with a begin_episode(seed) method
    has it called before each episode. exclude: initial-state seeds to skip (a callable's
    demonstrations'). out: the folder for config.json and summary.json (a checkpoint's or the
    random floor's evaluation; default a temporary one). max_steps: each episode's step limit
    (0: the task's), as `seil eval --max-steps`.
    """
    if max_steps < 0:
        raise ValueError(f"evaluate: max_steps must be 0 (the task's limit) or more, got {max_steps}")
    if isinstance(policy, Policy):
        checkpoint, policy = policy.checkpoint, None
    if callable(policy):
        if task is None:
            raise ValueError("evaluate with a callable policy needs task=")
        start = getattr(policy, "begin_episode", None)
        return _evaluate_callback(policy, task, episodes, seed, list(exclude), cameras, image_size,
                                  extent, start, max_steps)
    if (checkpoint is None) == (policy is None):
        raise ValueError("evaluate needs exactly one of checkpoint=FILE or policy=")
    with _tempfile.TemporaryDirectory(prefix="seil-eval-") as scratch:
        return _evaluate_checkpoint(checkpoint or "", policy or "", task or "", episodes, seed,
                                    out or scratch, workers, video, device, max_steps)
