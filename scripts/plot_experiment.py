#!/usr/bin/python3
"""Draws an experiment grid's figures from the CSV files `seil experiment` writes.

Reads DIR/cells.csv (one row per task, variant and demonstration count: the mean and standard
error over seeds of each run's best evaluation) and DIR/curves.csv (the mean evaluation curve
of each cell), and writes under DIR/plots/, replacing the PNGs there:

  TASK_success_vs_demos.png     best success against demonstrations, a line per variant
  TASK_demosN_convergence.png   success against training step (the paper's convergence figure)

Prints the paths it wrote, one per line. `seil experiment` runs it after every aggregation; run
it yourself to redraw the figures, or copy it to restyle them.

  scripts/plot_experiment.py DIR
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path, columns):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    for i, row in enumerate(rows):
        for name, kind in columns.items():
            if row.get(name) is None:
                sys.exit(f"{path}: row {i + 2}: no column '{name}'")
            try:
                row[name] = kind(row[name])
            except ValueError:
                sys.exit(f"{path}: row {i + 2}, column '{name}': expected {kind.__name__}, got '{row[name]}'")
    return rows


def ordered(values):
    """The distinct values in order of first appearance (the grid's order)."""
    seen = []
    for v in values:
        if v not in seen:
            seen.append(v)
    return seen


def figure(title, xlabel):
    fig, ax = plt.subplots(figsize=(8, 5), constrained_layout=True)
    ax.set_title(title, fontsize=11)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(-2, 102)
    ax.grid(True, alpha=0.3)
    return fig, ax


def save(fig, ax, path, written):
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=9)
    else:
        ax.text(0.5, 0.5, "no data yet", transform=ax.transAxes, ha="center", va="center", color="grey")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    written.append(path)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dir", help="the experiment folder (--out of seil experiment)")
    args = parser.parse_args()
    cells = read_csv(os.path.join(args.dir, "cells.csv"),
                     {"task": str, "variant": str, "demos": int, "n": int, "best_mean": float, "best_se": float})
    curves = read_csv(os.path.join(args.dir, "curves.csv"),
                      {"task": str, "variant": str, "demos": int, "step": int, "success_rate": float, "se": float})

    out = os.path.join(args.dir, "plots")
    os.makedirs(out, exist_ok=True)
    # The folder holds this grid's plots only: one left by an earlier, other grid would pass for its.
    for name in os.listdir(out):
        if name.endswith(".png"):
            os.remove(os.path.join(out, name))

    written = []
    variants = ordered(c["variant"] for c in cells)
    for task in ordered(c["task"] for c in cells):
        counts = sorted({c["demos"] for c in cells if c["task"] == task})
        fig, ax = figure(f"{task}: best success rate, mean over seeds (bars: standard error)",
                         "expert demonstrations")
        for variant in variants:
            points = [c for c in cells if c["task"] == task and c["variant"] == variant and c["n"] > 0]
            if points:
                ax.errorbar([c["demos"] for c in points], [100 * c["best_mean"] for c in points],
                            yerr=[100 * c["best_se"] for c in points], marker="o", capsize=3, label=variant)
        if len(counts) > 2 and counts[-1] >= 10 * counts[0]:  # 1, 5, 10, 100 spread out
            ax.set_xscale("log")
        ax.set_xticks(counts)
        ax.set_xticklabels([str(n) for n in counts])
        save(fig, ax, os.path.join(out, f"{task}_success_vs_demos.png"), written)

        for n in counts:
            fig, ax = figure(f"{task}, {n} demonstration{'' if n == 1 else 's'}: "
                             "success rate during training, mean over seeds", "training step")
            for variant in variants:
                points = [p for p in curves if p["task"] == task and p["variant"] == variant and p["demos"] == n]
                if points:
                    steps = [p["step"] for p in points]
                    mean = [100 * p["success_rate"] for p in points]
                    se = [100 * p["se"] for p in points]
                    line, = ax.plot(steps, mean, marker="o", markersize=3, label=variant)
                    ax.fill_between(steps, [m - s for m, s in zip(mean, se)], [m + s for m, s in zip(mean, se)],
                                    color=line.get_color(), alpha=0.15, linewidth=0)
            save(fig, ax, os.path.join(out, f"{task}_demos{n}_convergence.png"), written)
    for path in written:
        print(path)


if __name__ == "__main__":
    main()
