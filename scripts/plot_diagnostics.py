#!/usr/bin/python3
"""Plots the training diagnostics of equivariant runs side by side.

Reads each run's diagnostics.jsonl (written by `seil train --diagnose-every N`) and draws,
against the training step: the share of the final features' energy that (dx, dy) can read
(their standard-irrep part), the dead ReLU channels of the last stage, the head's gradient
norms on its vector and p_open weights, and the loss of the planar move (dx and dy); and,
per stage, the share of each stage's maps that is not symmetric under the group.

  scripts/plot_diagnostics.py --out FIG.png LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--stage-step N]
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_run(path):
    file = os.path.join(path, "diagnostics.jsonl")
    try:
        with open(file) as f:
            records = [json.loads(line) for line in f if line.strip()]
    except OSError as e:
        sys.exit(f"{file}: {e.strerror}")
    except json.JSONDecodeError as e:
        sys.exit(f"{file}: not JSON lines ({e})")
    if not records:
        sys.exit(f"{file}: no records")
    return records


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--stage-step", type=int, default=500, help="the step of the per-stage panel")
    parser.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    args = parser.parse_args()
    runs = []
    for item in args.runs:
        label, sep, path = item.partition("=")
        if not sep:
            sys.exit(f"{item}: expected LABEL=RUN_DIR")
        runs.append((label, read_run(path)))

    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5), constrained_layout=True)
    panels = [
        (axes[0][0], "final features: standard-irrep share (what dx, dy read)", True,
         lambda r: r["features"]["standard_share"]),
        (axes[0][1], "last stage: dead ReLU channels", False, lambda r: r["stages"][-1]["dead_channels"]),
        (axes[0][2], "head gradient norm: vector (solid) and p_open (dashed)", True, lambda r: r["head_grad"]["vector"]),
        (axes[1][0], "loss of the planar move: (dx + dy) / 2", False, lambda r: (r["loss"]["dx"] + r["loss"]["dy"]) / 2),
        (axes[1][1], "loss of dz (solid) and p_open (dashed)", False, lambda r: r["loss"]["dz"]),
    ]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (label, records) in enumerate(runs):
        colour = colours[i % len(colours)]
        steps = [r["step"] for r in records]
        for ax, _, _, value in panels:
            ax.plot(steps, [value(r) for r in records], color=colour, label=label, linewidth=1.2)
        axes[0][2].plot(steps, [r["head_grad"]["p_open"] for r in records], color=colour, linestyle="--",
                        linewidth=0.8)
        axes[1][1].plot(steps, [r["loss"]["p_open"] for r in records], color=colour, linestyle="--", linewidth=0.8)
        at = min(records, key=lambda r: abs(r["step"] - args.stage_step))
        if "asymmetric_share" not in at["stages"][0]:
            continue  # written before the stage shares were recorded
        stages = range(1, len(at["stages"]) + 1)
        axes[1][2].plot(stages, [s["asymmetric_share"] for s in at["stages"]], color=colour, marker="o", label=label)
    for ax, title, log, _ in panels:
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("training step")
        if log:
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
    axes[1][2].set_title(f"share of each stage's maps not symmetric under D4 (step {args.stage_step})", fontsize=10)
    axes[1][2].set_xlabel("stage (7: the 1 x 1 features the head reads)")
    axes[1][2].set_yscale("log")
    axes[1][2].grid(alpha=0.3)
    axes[0][0].legend(fontsize=9)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
