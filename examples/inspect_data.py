#!/usr/bin/python3
"""One step of a demonstration file: its depth cameras, fused cloud and the policy's image
(as `seil inspect` draws it), plotted with matplotlib if it is installed, else described.

    PYTHONPATH=build/python /usr/bin/python3 examples/inspect_data.py DEMOS.h5 --episode 0 --step 5
"""
import argparse

import seil


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data")
    parser.add_argument("--episode", type=int, default=0)
    parser.add_argument("--step", type=int, default=0)
    parser.add_argument("--out", default="observation.png", help="the figure's file")
    args = parser.parse_args()

    demos = seil.DemoFile(args.data)
    episode = demos.episode(args.episode)
    obs = demos.observation(args.episode, args.step)
    action = episode["actions_normalized"][min(args.step, len(episode["actions"]) - 1)]
    print(f"{demos.task}: episode {args.episode} of {len(demos)} ({len(episode['actions'])} steps), step {args.step}")
    print(f"pose {obs['pose'].round(3)}, opening {obs['opening']:.2f}, holding {obs['holding']}, "
          f"{len(obs['cloud'])} points, action {action.round(2)}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return
    cameras = len(obs["depth"])
    figure, axes = plt.subplots(1, cameras + 2, figsize=(4 * (cameras + 2), 4))
    for c in range(cameras):
        axes[c].imshow(obs["depth"][c], cmap="viridis")
        axes[c].set_title(f"camera {c} depth (m)")
    cloud = obs["cloud"]
    axes[cameras].scatter(cloud[:, 1], cloud[:, 0], c=cloud[:, 2], s=1, cmap="viridis")
    axes[cameras].set(title="fused cloud from above", xlabel="y (m)", ylabel="x (m)", aspect="equal")
    axes[cameras].invert_xaxis()
    axes[cameras + 1].imshow(seil.picture(obs["image"], action=action, max_depth=obs["pose"][2] + 0.02))
    axes[cameras + 1].set_title("policy image and action")
    for ax in list(axes[:cameras]) + [axes[cameras + 1]]:
        ax.axis("off")
    figure.tight_layout()
    figure.savefig(args.out)
    print(f"figure: {args.out}")


if __name__ == "__main__":
    main()
