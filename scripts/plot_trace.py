#!/usr/bin/python3
"""Plots the gripper's height over each episode of evaluations, one panel per evaluation.

Reads the trace.csv that `seil eval --trace` writes and draws z against the step for every
episode: thin where the gripper holds nothing, thick while it holds an object, a dot where a
successful episode ends, a cross where a failed one runs out of steps. It also prints, per
evaluation, how far the failed episodes got: their grasps and releases (the holding flag's
rises and falls), the sub-tasks of a pick-and-place task.

  scripts/plot_trace.py --out FIG.png LABEL=EVAL_DIR [LABEL=EVAL_DIR ...] [--ceiling Z]
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_eval(path):
    trace, summary = os.path.join(path, "trace.csv"), os.path.join(path, "summary.json")
    try:
        with open(trace) as f:
            rows = list(csv.DictReader(f))
        with open(summary) as f:
            outcome = [e["success"] for e in json.load(f)["per_episode"]]
    except OSError as e:
        sys.exit(f"{e.filename}: {e.strerror}")
    except (KeyError, json.JSONDecodeError) as e:
        sys.exit(f"{summary}: not a summary of seil eval ({e})")
    episodes = {}
    for i, r in enumerate(rows):
        try:
            episodes.setdefault(int(r["episode"]), []).append((int(r["step"]), float(r["z_m"]), r["holding"] == "1"))
        except (KeyError, ValueError) as e:
            sys.exit(f"{trace}: row {i + 2}: not a seil eval trace ({e})")
    return episodes, outcome


def grasps_and_releases(steps):
    held = [s[2] for s in steps]
    grasps = sum(1 for a, b in zip(held, held[1:]) if b and not a)
    releases = sum(1 for a, b in zip(held, held[1:]) if a and not b)
    return grasps, releases


def print_stages(label, episodes, outcome):
    """One line per (grasps, releases) reached by failed episodes, with their count."""
    reached = {}
    for e, steps in sorted(episodes.items()):
        if e < len(outcome) and outcome[e]:
            continue
        key = grasps_and_releases(steps)
        reached.setdefault(key, []).append(len(steps))
    wins = sum(1 for o in outcome if o)
    print(f"{label}: {wins}/{len(outcome)} successes; failed episodes by grasps and releases:")
    for (g, r), lengths in sorted(reached.items()):
        print(f"  {g} grasps, {r} releases: {len(lengths)} episodes, {sum(lengths) / len(lengths):.0f} steps on average")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--ceiling", type=float, default=0.25, help="the workspace's top, drawn dashed (m)")
    parser.add_argument("evals", nargs="+", help="LABEL=EVAL_DIR, a folder of seil eval --trace")
    args = parser.parse_args()
    panels = []
    for item in args.evals:
        label, sep, path = item.partition("=")
        if not sep:
            sys.exit(f"{item}: expected LABEL=EVAL_DIR")
        panels.append((label, *read_eval(path)))
        print_stages(*panels[-1])
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 3.6), sharey=True, squeeze=False)
    for ax, (label, episodes, outcome) in zip(axes[0], panels):
        for e, steps in sorted(episodes.items()):
            colour = "tab:green" if e < len(outcome) and outcome[e] else "tab:red"
            t = [s[0] for s in steps]
            z = [s[1] for s in steps]
            ax.plot(t, z, color=colour, lw=0.8, alpha=0.6)
            held = [(s[0], s[1]) if s[2] else (s[0], float("nan")) for s in steps]
            ax.plot([h[0] for h in held], [h[1] for h in held], color=colour, lw=2.2, alpha=0.8)
            ax.plot(t[-1], z[-1], "o" if colour == "tab:green" else "x", color=colour)
        ax.axhline(args.ceiling, color="grey", ls="--", lw=0.8)
        wins = sum(1 for o in outcome if o)
        ax.set_title(f"{label}: {wins}/{len(outcome)} successes", fontsize=10)
        ax.set_xlabel("step")
    axes[0][0].set_ylabel("gripper height z (m); thick: holding")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
