"""``primalctl bench``: the project's speed benchmarks (medians over repeats, peers side by side)."""

from __future__ import annotations

from typing import Annotated

import typer

from primalctl.commands._common import console, print_json, reports_errors
from primalctl.tables import compact_table

bench_app = typer.Typer(help="Speed benchmarks; each prints a table, or one JSON object with --json.",
                        no_args_is_help=True)


@bench_app.command("env")
@reports_errors
def bench_env(
    dim: Annotated[int, typer.Option(help="2 or 3.")] = 2,
    agents: Annotated[int, typer.Option(help="Agents in the team.")] = 1000,
    size: Annotated[int, typer.Option(help="World side.")] = 256,
    density: Annotated[float, typer.Option(help="Obstacle density.")] = 0.2,
    steps: Annotated[int, typer.Option(help="Steps per repeat.")] = 100,
    repeats: Annotated[int, typer.Option(help="Repeats; the median is reported.")] = 5,
    seed: Annotated[int, typer.Option(help="Seed of the world and the random actions.")] = 0,
    peers: Annotated[bool, typer.Option(help="Also measure POGEMA (2D) in the same run.")] = True,
    pogema_python: Annotated[str | None, typer.Option(
        help="Python of a virtual environment with pogema==1.4.0 (see `make peers`).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Environment speed: agent-steps per second with random actions and full observations."""
    from primalctl.bench.env_bench import BenchWorld, run_env_bench
    from primalctl.config import load_config
    from primalctl.core.env_config import EnvConfig

    load_config(EnvConfig, {"dim": dim, "num_agents": agents, "size": size, "density": density})
    result = run_env_bench(BenchWorld(dim, agents, size, density, seed), steps, repeats, peers, pogema_python)
    if as_json:
        print_json(result)
        return
    table = compact_table(f"bench env: {dim}D, {agents} agents, {size}^{dim}, density {density}",
                          ["", "agent-steps/s", "ms/step", "reset s"])
    table.add_row("primalctl", f"{result['agent_steps_per_s']:,.0f}", f"{result['ms_per_step']:.3f}",
                  f"{result['reset_s']:.3f}")
    peer = result.get("pogema")
    if peer and peer.get("available"):
        table.add_row(f"POGEMA {peer['version']}", f"{peer['agent_steps_per_s']:,.0f}", f"{peer['ms_per_step']:.3f}",
                      f"{peer['reset_s']:.3f}")
    console.print(table)
    if "ratio_vs_pogema" in result:
        console.print(f"primalctl / POGEMA: {result['ratio_vs_pogema']:.1f}x")
    elif peer:
        console.print(f"POGEMA not measured: {peer['reason']}")


@bench_app.command("expert")
@reports_errors
def bench_expert(
    quick: Annotated[bool, typer.Option(help="Only a small subset of the sets.")] = False,
    inflation: Annotated[float, typer.Option(help="Heuristic inflation.")] = 2.0,
    time_limit: Annotated[float, typer.Option(help="Seconds per instance.")] = 10.0,
    seed: Annotated[int, typer.Option(help="Seed of the instances.")] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """ODrM* expert on PRIMAL-like random worlds (goals in the start's region), single process."""
    from primalctl.expert.bench import run_expert_bench

    result = run_expert_bench(quick=quick, seed=seed, inflation=inflation, time_limit=time_limit)
    if as_json:
        print_json(result)
        return
    table = compact_table(f"bench expert: inflation {inflation}, limit {time_limit} s, single process",
                          ["set", "solved", "total s", "median ms", "od_mstar3*\nsolved / s"])
    for row in result["sets"]:
        ref = OD_MSTAR3_REFERENCE.get(row["set"])
        table.add_row(row["set"], f"{row['solved']}/{row['instances']}", f"{row['total_time_s']:.3f}",
                      f"{1e3 * row['median_time_s']:.2f}", f"{ref[0]} / {ref[1]}" if ref else "-")
    console.print(table)
    console.print("* od_mstar3 (C++, PRIMAL repository) as measured on this machine kind on other instances of the "
                  "same sets (shared/reference/README.md); benchmarks/expert_vs_reference.py runs both side by side.")


# Reference figures (solved, total seconds) from shared/reference/README.md, for orientation only.
OD_MSTAR3_REFERENCE = {
    "20x20 d0.2 n8": (20, 0.04), "20x20 d0.2 n16": (20, 0.13), "40x40 d0.2 n16": (20, 0.36),
    "40x40 d0.1 n32": (20, 0.93), "40x40 d0.2 n64": (10, 0.89), "40x40 d0.3 n32": (10, 0.35),
    "80x80 d0.1 n128": (10, 8.5), "80x80 d0.2 n256": (10, 17.3), "160x160 d0.0 n512": (0, 171),
}


def _cases_table(title: str, rows: list[dict], columns: list[str]):
    table = compact_table(title, [c.replace("_", "\n", 1) if len(c) > 8 else c for c in columns], left=0)
    for r in rows:
        table.add_row(*(f"{r[c]:,.1f}" if isinstance(r[c], float) else str(r[c]) for c in columns))
    return table


@bench_app.command("train")
@reports_errors
def bench_train(
    device: Annotated[str, typer.Option(help="auto, cpu or cuda.")] = "cpu",
    updates: Annotated[int, typer.Option(help="Timed updates per case (after one warm-up).")] = 3,
    quick: Annotated[bool, typer.Option(help="Small rollouts only (a smoke run).")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Training samples (agent-steps) per second: 2D/3D, small/paper presets, pred_step 0 and 2."""
    from primalctl.bench.model_bench import run_train_bench

    result = run_train_bench(device=device, updates=updates, quick=quick)
    if as_json:
        print_json(result)
        return
    console.print(_cases_table(f"bench train ({result['device']}, {result['torch_threads']} threads; matrix "
                               f"products at {result['matmul_gflops']:.0f} GFLOP/s)", result["cases"],
                               ["dim", "preset", "pred_step", "workers", "agents", "samples_per_s",
                                "gradient_samples_per_s", "mflop_per_sample", "gradient_gflops"]))


@bench_app.command("eval")
@reports_errors
def bench_eval(
    device: Annotated[str, typer.Option(help="auto, cpu or cuda.")] = "cpu",
    agents: Annotated[int, typer.Option(help="Team size.")] = 1000,
    steps: Annotated[int, typer.Option(help="Timed steps per case (median reported).")] = 10,
    quick: Annotated[bool, typer.Option(help="Only the small 2D cases.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Milliseconds per whole environment step (inference included) for a team of 1000 agents."""
    from primalctl.bench.model_bench import run_eval_bench

    result = run_eval_bench(device=device, agents=agents, steps=steps, quick=quick)
    if as_json:
        print_json(result)
        return
    table = compact_table(f"bench eval: {agents} agents, {result['device']}, medians",
                          ["world", "network", "shield", "reset\nms", "step\nms", "net\nms", "shield\nms"], left=3)
    for r in result["cases"]:
        net = f"{r['preset']} p{r['pred_step']}" + (" h" if r["heuristic"] else "") + f" v{r['view']}" + (
            " bf16" if r["precision"] == "bf16" else "")
        shield_ms = "-" if r["shield_ms"] is None else f"{r['shield_ms']:.2f}"
        table.add_row(r["world"], net, r["shield"], f"{r['reset_ms']:,.0f}", f"{r['ms_per_step']:,.1f}",
                      f"{r['inference_ms']:,.1f}", shield_ms)
    console.print(table)
    console.print("network: preset, pred_step (p), heuristic channels (h), view side (v); budgets: 50 ms per step "
                  "(small p0), 150 ms (small p2), 5 ms for the shield")


@bench_app.command("plan")
@reports_errors
def bench_plan(
    agents: Annotated[list[int] | None, typer.Option(help="Team sizes (repeat). \\[default: 1000 and 10000]")] = None,
    episodes: Annotated[int, typer.Option(help="Worlds per team size (median reported).")] = 3,
    seed: Annotated[int, typer.Option(help="Seed of the worlds.")] = 0,
    rounds: Annotated[int, typer.Option(help="Refinement rounds (eval's --lacam-refine).")] = 1000,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Seconds of eval --policy pibt's planning per episode, stage by stage: distance maps, LaCAM's search (native,
    shortest-path preferences) and the refinement of its plan, on the world eval picks for each team size."""
    from primalctl.bench.plan_bench import run_plan_bench
    from primalctl.errors import PrimalError

    teams = tuple(agents or (1000, 10000))
    if episodes < 1 or rounds < 0 or min(teams) < 1:
        raise PrimalError("--episodes and --agents must be at least 1, --rounds at least 0")
    result = run_plan_bench(teams, episodes, seed, rounds)
    if as_json:
        print_json(result)
        return
    table = compact_table("bench plan: eval --policy pibt, medians per episode",
                          ["agents", "world", "step\nlimit", "solved", "maps\ns", "guide\ns", "search\ns", "nodes",
                           "refine\ns", "refined\nSoC"], left=2)
    for r in result["cases"]:
        table.add_row(f"{r['agents']:,}", r["world"], str(r["max_steps"]), f"{r['solved']}/{r['episodes']}",
                      f"{r['reset_s']:.2f}", f"{r['guide_s']:.2f}", f"{r['search_s']:.2f}", f"{r['nodes']:,.0f}",
                      f"{r['refine_s']:.2f}",
                      f"{r['refined_soc']:.3f}")
    console.print(table)
    console.print(f"maps: reset and distance maps; guide: the guide paths; refine: {rounds} rounds of LNS; refined "
                  "SoC: after over before")
