#!/usr/bin/python3
"""A PyTorch model of your own, trained on seil's Transition-Simulation batches and evaluated
closed loop by seil's evaluator, which calls it with every observation.

    PYTHONPATH=build/python /usr/bin/python3 examples/train_my_model.py --steps 2000
"""
import argparse
import tempfile

import torch
from torch import nn

import seil


class MyCNN(nn.Module):
    """A plain CNN: the 2-channel observation image in, the normalised action out."""

    def __init__(self):
        super().__init__()
        self.features = nn.Sequential(
            nn.Conv2d(2, 16, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(16, 32, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(32, 64, 3, padding=1), nn.ReLU(), nn.AdaptiveAvgPool2d(1), nn.Flatten())
        self.head = nn.Sequential(nn.Linear(64, 64), nn.ReLU(), nn.Linear(64, 5), nn.Tanh())

    def forward(self, images):
        return self.head(self.features(images))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="a demonstration file (default: collect --demos of --task)")
    parser.add_argument("--task", default="block_stacking")
    parser.add_argument("--demos", type=int, default=5)
    parser.add_argument("--cameras", type=int, default=256, help="camera resolution of a new collection")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    scratch = tempfile.TemporaryDirectory(prefix="seil-example-")
    data = args.data or seil.collect(args.task, args.demos, args.seed, scratch.name,
                                     camera_resolution=args.cameras)["file"]
    demos = seil.DemoFile(data)
    buffer = seil.TrainingBuffer(data, method="cnn_bc_ts", demos=args.demos, seed=args.seed)
    print(f"{len(buffer)} samples ({buffer.counts}) from {buffer.demos} demonstrations")

    torch.manual_seed(args.seed)
    model = MyCNN()
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    batches = seil.BatchDataset(buffer, batch_size=args.batch, batches=args.steps)
    for step, (images, actions) in enumerate(torch.utils.data.DataLoader(batches, batch_size=None), 1):
        loss = nn.functional.mse_loss(model(images), actions)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        if step % 100 == 0 or step == args.steps:
            print(f"step {step}/{args.steps}: loss {loss.item():.4f}")

    model.eval()
    limits = demos.header["action_limits"]

    def policy(observation):
        with torch.no_grad():
            u = model(torch.from_numpy(observation["image"])[None])[0].numpy()
        return seil.denormalize(u, **limits)

    observation = buffer.config["buffer"]["observation"]
    summary = seil.evaluate(policy=policy, task=demos.task, episodes=args.episodes, seed=args.seed + 1000003,
                            exclude=demos.header["seeds"],
                            cameras=demos.header["env_args"]["env_kwargs"]["simulation"]["cameras"][0]["resolution"],
                            image_size=observation["size_px"], extent=observation["extent_m"])
    print(f"{summary['successes']}/{summary['episodes']} successes ({100 * summary['success_rate']:.0f} %)")


if __name__ == "__main__":
    main()
