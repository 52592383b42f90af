"""Copy a checkpoint with its training weights in place of its weight average (``ema_decay``), so that the
average and the weights it averages can be evaluated side by side on the same worlds.

Usage: python benchmarks/learning/training_weights.py RUN/checkpoint.pt OUT.pt
Then:  primalctl eval --checkpoint OUT.pt ...   (and --checkpoint RUN/checkpoint.pt for the average)
"""

from __future__ import annotations

import sys

import torch

from primalctl.models.checkpoint import read_checkpoint


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    payload = read_checkpoint(argv[0])
    if payload.get("ema") is None:
        print(f"{argv[0]} has no weight average (trained with ema_decay 0); evaluate it as it is", file=sys.stderr)
        return 1
    payload.pop("ema")
    payload.pop("ema_updates", None)
    torch.save(payload, argv[1])
    print(f"wrote {argv[1]} (training weights of {argv[0]})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
