"""Export a training run's checkpoint as a small inference-only model (what primalctl/models/shipped/ holds).

    python benchmarks/learning/export.py RUN/checkpoint.pt OUT.pt [--goal-clip C]

--goal-clip C: the model observes goal distances clipped at C view sides (world.goal_clip; docs/training.md),
for instance to keep a model trained on small worlds within the distances it saw when it plans in large ones.
"""

from __future__ import annotations

import argparse

from primalctl.models.checkpoint import export_model, network_from, read_checkpoint


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--goal-clip", type=float, default=None, help="view sides; 0 removes a clip")
    args = ap.parse_args()
    out = export_model(args.src, args.dst, goal_clip=args.goal_clip)
    network_from(read_checkpoint(out), what=str(out))  # it loads as eval will load it
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
