"""`primalctl bench train` of two checkouts, side by side in one run: the small presets' whole updates (rollout
collection and the gradient step), run in turn, one checkout then the other, ``--rounds`` times, so that both
meet the same load; medians and the ratio of the medians.

    python benchmarks/train_side_by_side.py --before ../old-checkout [--rounds 3] [--updates 3] [--json OUT]

Each checkout runs with its own ``.venv/bin/python`` (``make install`` in it first). The cases are
``primalctl bench train``'s small ones: 2D and 3D, pred_step 0 and 2, 4 workers x 8 agents x 32-step rollouts.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

CASES = [(2, "small", 0), (2, "small", 2), (3, "small", 0), (3, "small", 2)]

PROBE = """
import json, sys
from primalctl.bench.model_bench import run_train_bench
res = run_train_bench(updates={updates}, cases=[tuple(c) for c in json.loads(sys.argv[1])])
print(json.dumps([[c["dim"], c["preset"], c["pred_step"], c["samples_per_s"]] for c in res["cases"]]))
"""


def bench(tree: Path, updates: int) -> dict[tuple, float]:
    python = tree / ".venv" / "bin" / "python"
    if not python.exists():
        sys.exit(f"{tree}: no .venv/bin/python; run `make install` there first")
    out = subprocess.run([str(python), "-c", PROBE.format(updates=updates), json.dumps(CASES)], cwd=tree,
                         check=True, capture_output=True, text=True).stdout
    return {tuple(row[:3]): row[3] for row in json.loads(out.strip().splitlines()[-1])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, required=True, help="the other checkout (built)")
    ap.add_argument("--after", type=Path, default=Path(__file__).resolve().parents[1], help="default: this one")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--updates", type=int, default=3, help="timed updates per case and round")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    runs: dict[str, list[dict[tuple, float]]] = {"before": [], "after": []}
    for r in range(args.rounds):
        for name in ("before", "after"):
            runs[name].append(bench(getattr(args, name), args.updates))
            print(f"round {r + 1}/{args.rounds} {name}: "
                  + ", ".join(f"{d}D p{p} {v:.0f}" for (d, _, p), v in runs[name][-1].items()), file=sys.stderr)
    rows = []
    print("| dim | preset | pred_step | before, agent-steps/s | after | after / before |")
    print("|---|---|---|---|---|---|")
    for case in map(tuple, CASES):
        b = statistics.median(run[case] for run in runs["before"])
        a = statistics.median(run[case] for run in runs["after"])
        rows.append({"dim": case[0], "preset": case[1], "pred_step": case[2], "before": b, "after": a,
                     "ratio": a / b, "before_runs": [run[case] for run in runs["before"]],
                     "after_runs": [run[case] for run in runs["after"]]})
        print(f"| {case[0]} | {case[1]} | {case[2]} | {b:,.0f} | {a:,.0f} | {a / b:.2f} |")
    if args.json:
        args.json.write_text(json.dumps({"before": str(args.before), "after": str(args.after),
                                         "rounds": args.rounds, "cases": rows}, indent=1))


if __name__ == "__main__":
    main()
