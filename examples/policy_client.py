#!/usr/bin/python3
"""A robot's side of `seil serve`, in Python: connect, read the metadata, send observations, get actions.

Run with Debian's /usr/bin/python3 (python3-websockets, python3-msgpack, no numpy needed):

    /usr/bin/python3 examples/policy_client.py --url ws://127.0.0.1:8000 --steps 3

Each request here carries a made-up fused cloud (a flat table with one block) in the server's input
frame; a real robot sends its own cloud, or the depth images of its calibrated cameras
(docs/robot.md, "Serving"). Prints one JSON line per reply.
"""
import argparse
import asyncio
import json
import struct
import sys

import msgpack
import websockets


def ndarray(data, dtype, shape):
    """A numpy array in openpi's msgpack form, without numpy."""
    return {b"__ndarray__": True, b"data": data, b"dtype": dtype, b"shape": list(shape)}


def from_ndarray(obj):
    dtype, data = obj["dtype"], obj["data"]
    code = {"<f4": "f", "<f8": "d"}[dtype]
    return list(struct.unpack("<%d%s" % (len(data) // struct.calcsize(code), code), data))


def example_cloud():
    """A 0.4 m square table top at z = 0 with a 4 cm block: points every 5 mm, (N, 3) float32."""
    points = []
    for i in range(81):
        for j in range(81):
            x, y = 0.25 + i * 0.005, -0.2 + j * 0.005
            z = 0.04 if abs(x - 0.45) <= 0.02 and abs(y - 0.05) <= 0.02 else 0.0
            points.append((x, y, z))
    data = b"".join(struct.pack("<3f", *p) for p in points)
    return ndarray(data, "<f4", (len(points), 3))


async def main(args):
    # openpi's client settings: no compression, no size limit.
    async with websockets.connect(args.url, compression=None, max_size=None) as ws:
        metadata = msgpack.unpackb(await ws.recv())
        print(json.dumps({"metadata": {k: metadata[k] for k in ("method", "task", "frame", "inputs")}}))
        request = {
            "pose": ndarray(struct.pack("<4d", 0.45, 0.0, 0.1, 0.0), "<f8", (4,)),
            "opening": 1.0,
            "holding": False,
            "cloud": example_cloud(),
        }
        await ws.send(msgpack.packb({"__ctrl__": "episode_start", "seed": 7}))
        await ws.recv()
        for _ in range(args.steps):
            await ws.send(msgpack.packb(request))
            reply = await ws.recv()
            if isinstance(reply, str):  # the server names what was wrong in a text frame
                sys.exit("server error: " + reply)
            reply = msgpack.unpackb(reply)
            print(json.dumps({
                "action": from_ndarray(reply["action"]),
                "action_normalized": from_ndarray(reply["action_normalized"]),
                "server_timing": reply["server_timing"],
            }))
        if args.bad_request:
            await ws.send(msgpack.packb({"pose": [0.45, 0.0], "opening": 1.0, "holding": False}))
            print(json.dumps({"error": await ws.recv()}))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--url", default="ws://127.0.0.1:8000")
    parser.add_argument("--steps", type=int, default=1)
    parser.add_argument("--bad-request", action="store_true", help="also send a malformed request")
    asyncio.run(main(parser.parse_args()))
