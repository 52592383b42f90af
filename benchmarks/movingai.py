"""primalctl on MovingAI benchmark maps with their random scenarios, beside a classical solver (LaCAM).

    python benchmarks/movingai.py --maps DIR --lacam PATH/TO/lacam3/build/main --agents 100 200 300 500 \\
        --out movingai.csv [--eval "pibt=--policy pibt" --eval "model=--heuristic"] [--time-limit 10] [--star] \\
        [--scenario 1]

For every ``NAME.map`` in DIR with a ``NAME-random-K.scen`` beside it (K: ``--scenario``, 1 by default; another
scenario's placements are validation instances for choosing a setting) and every team size that the scenario
holds, it runs ``primalctl eval --map --scen --agents N`` once per ``--eval`` entry (a name and the options of
that policy; the step limit is ``--max-steps``, 2048 by default, so that no instance fails on a step limit
made for PRIMAL's random worlds), and the classical solver on the same instance, then prints a table and writes
one CSV row per instance and solver: solved, sum of costs, makespan, seconds (the whole command: for primalctl,
Python's start and the imports included; it runs with ``--no-plots``, as it reads only results.json) and
plan_seconds (the search and refinement alone, eval's ``mean_planning_time_s``; LaCAM's own ``comp_time``), and
each policy's median planning time and sum of costs over LaCAM's.

The classical solver is not part of this repository and nothing here fetches or builds it: ``--lacam`` points
at the binary of Kei18/lacam3 (``main``; run with ``--no-star``, its first solution, and ``-t`` seconds; with
``--star`` also as LaCAM*, which refines its solution for the whole ``-t``).
Its sum of costs is, as primalctl's, each agent's time of last arrival at its goal, summed; its solutions may
contain rotation cycles, which primalctl's collision model refuses, so its figures are a reference for a
slightly easier problem.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_EVALS = ["pibt=--policy pibt", "model=--heuristic"]


def scen_lines(scen: Path) -> int:
    return sum(1 for line in scen.read_text().splitlines()[1:] if line.strip())


def run_primalctl(map_file: Path, scen: Path, agents: int, options: list[str], max_steps: int) -> dict:
    exe = shutil.which("primalctl") or str(Path(sys.executable).with_name("primalctl"))
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        cmd = [exe, "eval", "--map", str(map_file), "--scen", str(scen), "--agents", str(agents), "--max-steps",
               str(max_steps), "--no-plots", *options, "--out", tmp]
        done = subprocess.run(cmd, capture_output=True, text=True)
        seconds = time.perf_counter() - t0
        if done.returncode != 0:
            raise SystemExit(f"primalctl eval failed on {map_file.name} with {agents} agents: {done.stderr.strip()}")
        cell = json.loads((Path(tmp) / "results.json").read_text())[0]
    solved = cell["success_rate"] == 1.0
    return {"solved": solved, "sum_of_costs": cell["mean_sum_of_costs"] if solved else None,
            "makespan": cell["mean_makespan_successful"], "seconds": round(seconds, 2),
            "plan_seconds": round(cell["mean_planning_time_s"], 3),
            "lb_sum": cell["mean_lb_sum"], "on_goal": cell["mean_on_goal_fraction"], "policy": cell["policy"]}


def run_lacam(binary: Path, map_file: Path, scen: Path, agents: int, time_limit: int, star: bool = False) -> dict:
    """lacam3 on one instance: its first solution (``--no-star``), or with ``star`` LaCAM*, refining until the
    time limit (or until it proves its solution optimal)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "result.txt"
        t0 = time.perf_counter()
        subprocess.run([str(binary), "-m", str(map_file), "-i", str(scen), "-N", str(agents), "-t", str(time_limit),
                        *([] if star else ["--no-star"]), "-o", str(out)], capture_output=True, text=True)
        seconds = time.perf_counter() - t0
        fields = dict(re.findall(r"^(\w+)=(.*)$", out.read_text(), re.M)) if out.exists() else {}
    solved = fields.get("solved") == "1"
    return {"solved": solved, "sum_of_costs": int(fields["soc"]) if solved else None,
            "makespan": int(fields["makespan"]) if solved else None, "seconds": round(seconds, 2),
            "plan_seconds": int(fields["comp_time"]) / 1000 if "comp_time" in fields else None,
            "lb_sum": int(fields["soc_lb"]) if "soc_lb" in fields else None, "on_goal": None,
            "policy": "LaCAM*" if star else "LaCAM"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", type=Path, required=True, help="folder of NAME.map + NAME-random-1.scen")
    parser.add_argument("--lacam", type=Path, required=True, help="the lacam3 binary (build/main)")
    parser.add_argument("--agents", type=int, nargs="+", default=[100, 200, 300, 500])
    parser.add_argument("--eval", action="append", default=None, help="NAME=OPTIONS of primalctl eval (repeat)")
    parser.add_argument("--max-steps", type=int, default=2048)
    parser.add_argument("--time-limit", type=int, default=10, help="seconds for LaCAM (an integer)")
    parser.add_argument("--star", action="store_true", help="also run LaCAM* (anytime, the whole time limit)")
    parser.add_argument("--scenario", type=int, default=1, help="the K of NAME-random-K.scen")
    parser.add_argument("--out", type=Path, default=Path("movingai.csv"))
    args = parser.parse_args()
    if not args.lacam.is_file():
        raise SystemExit(f"--lacam {args.lacam} is not a file; build Kei18/lacam3 outside this repository")
    evals = [e.split("=", 1) for e in (args.eval or DEFAULT_EVALS)]
    rows = []
    for map_file in sorted(args.maps.glob("*.map")):
        scen = map_file.with_name(f"{map_file.stem}-random-{args.scenario}.scen")
        if not scen.exists():
            continue
        for agents in args.agents:
            if agents > scen_lines(scen):
                continue
            results = {"LaCAM": run_lacam(args.lacam, map_file, scen, agents, args.time_limit)}
            if args.star:
                results["LaCAM*"] = run_lacam(args.lacam, map_file, scen, agents, args.time_limit, star=True)
            for name, options in evals:
                results[name] = run_primalctl(map_file, scen, agents, options.split(), args.max_steps)
            for name, r in results.items():
                rows.append({"map": map_file.stem, "agents": agents, "solver": name, **r})
            print(f"{map_file.stem:24} {agents:4} " + "  ".join(
                f"{n}: {'ok' if r['solved'] else '--'} soc {r['sum_of_costs'] or '-'} {r['seconds']}s"
                for n, r in results.items()), flush=True)
    with args.out.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"wrote {args.out}")
    for name, _ in evals:  # planning time against LaCAM's, on the instances both solved
        lacam = {(r["map"], r["agents"]): r["plan_seconds"] for r in rows
                 if r["solver"] == "LaCAM" and r["solved"] and r["plan_seconds"] is not None}
        ratios = [r["plan_seconds"] / max(lacam[r["map"], r["agents"]], 1e-3) for r in rows
                  if r["solver"] == name and r["solved"] and (r["map"], r["agents"]) in lacam]
        costs = {(r["map"], r["agents"]): r["sum_of_costs"] for r in rows if r["solver"] == "LaCAM" and r["solved"]}
        soc = [r["sum_of_costs"] / costs[r["map"], r["agents"]] for r in rows
               if r["solver"] == name and r["solved"] and (r["map"], r["agents"]) in costs]
        if ratios:
            print(f"{name}: planning time a median {statistics.median(ratios):.2f} times LaCAM's "
                  f"({min(ratios):.2f}-{max(ratios):.2f}, {len(ratios)} instances both solved); sum of costs a "
                  f"median {statistics.median(soc):.3f} times LaCAM's ({min(soc):.3f}-{max(soc):.3f})")


if __name__ == "__main__":
    main()
