#!/usr/bin/python3
"""Batches per second from Python (TrainingBuffer.batch: torch tensors over the C++ buffer's
memory) against the C++ buffer filling the same batches alone, as `seil bench` times
batch_ms; the difference is what Python costs. Repeats interleave the two.

    PYTHONPATH=build/python /usr/bin/python3 examples/bench.py
"""
import argparse
import statistics
import tempfile
import time

import torch

import seil


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="a demonstration file (default: collect one block_stacking demonstration)")
    parser.add_argument("--method", default="seil")
    parser.add_argument("--protocol", default="paper", help="paper: 128 x 128 images, as batch_ms")
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--batches", type=int, default=50, help="batches per timing")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    scratch = tempfile.TemporaryDirectory(prefix="seil-bench-")
    data = args.data or seil.collect("block_stacking", 1, 0, scratch.name, workers=1)["file"]
    buffer = seil.TrainingBuffer(data, method=args.method, protocol=args.protocol, seed=0)
    print(f"{len(buffer)} samples, {buffer.image_size} x {buffer.image_size} images, batches of {args.size}, "
          f"torch threads {torch.get_num_threads()}")

    def python_seconds():
        buffer.batch(args.size)
        start = time.perf_counter()
        for _ in range(args.batches):
            images, actions = buffer.batch(args.size)
        return (time.perf_counter() - start) / args.batches

    cpp, python = [], []
    for _ in range(args.repeats):
        cpp.append(buffer._cpp_batch_seconds(args.size, args.batches))
        python.append(python_seconds())
    c, p = statistics.median(cpp), statistics.median(python)
    print(f"C++ fill_batch: {1000 * c:.2f} ms per batch ({1 / c:.1f} batches/s); runs "
          + ", ".join(f"{1000 * t:.2f}" for t in cpp))
    print(f"Python batch(): {1000 * p:.2f} ms per batch ({1 / p:.1f} batches/s); runs "
          + ", ".join(f"{1000 * t:.2f}" for t in python))
    print(f"Python overhead: {100 * (p / c - 1):+.1f} % of a batch")


if __name__ == "__main__":
    main()
