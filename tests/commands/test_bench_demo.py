"""`primalctl bench env` and `primalctl demo` run end to end (speed is measured, never asserted)."""

import json

from typer.testing import CliRunner

from primalctl.cli import app

runner = CliRunner()


def test_bench_env_json_has_the_measurement():
    res = runner.invoke(app, ["bench", "env", "--agents", "20", "--size", "16", "--steps", "5", "--repeats", "2",
                              "--no-peers", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["agents"] == 20 and data["agent_steps_per_s"] > 0 and len(data["repeat_s"]) == 2


def test_bench_env_3d_table():
    res = runner.invoke(app, ["bench", "env", "--dim", "3", "--agents", "10", "--size", "8", "--steps", "3",
                              "--repeats", "1"])
    assert res.exit_code == 0, res.output
    assert "agent-steps/s" in res.output


def test_bench_env_bad_density():
    res = runner.invoke(app, ["bench", "env", "--density", "2"])
    assert res.exit_code == 2 and "density" in res.output


def test_demo_runs_end_to_end_and_its_summary_fits_80_columns(tmp_path):
    import csv
    import re

    res = runner.invoke(app, ["demo", "--out", str(tmp_path / "demo")], env={"COLUMNS": "80"})
    assert res.exit_code == 0, res.output
    table = res.output[res.output.index("demo: the same worlds"):res.output.index("shipped model solved")]
    assert "ODrM* expert" in table and all(len(line) <= 80 for line in table.splitlines()), table
    demo = tmp_path / "demo"
    line = " ".join(res.output.split())  # the summary line, unwrapped
    found = re.search(r"shipped model solved (\d)/8 worlds, expert (\d)/8, baseline (\d)/8", line)
    assert found, res.output
    rows = list(csv.DictReader((demo / "demo-worlds.csv").open()))
    assert len(rows) == 8  # the line counts what the per-world file says
    assert int(found[1]) == sum(r["shipped_success"] == "1" for r in rows)
    assert int(found[2]) == sum(r["expert"] == "solved" for r in rows) == 8
    assert int(found[3]) == sum(r["baseline_success"] == "1" for r in rows)
    assert "animation " in line and (demo / "animation.gif").stat().st_size > 0
    assert (demo / "worlds-2d.h5").exists() and (demo / "worlds-3d.h5").exists()
    assert (demo / "airsim-3d" / "settings.json").exists()


def test_train_bench_measures_samples_per_second():
    from primalctl.bench.model_bench import run_train_bench

    result = run_train_bench(device="cpu", updates=1, quick=True, cases=[(2, "small", 0), (3, "small", 2)])
    assert [c["dim"] for c in result["cases"]] == [2, 3]
    assert all(c["samples_per_s"] > 0 for c in result["cases"])
    assert all(c["gradient_samples_per_s"] > 0 and c["gradient_gflops"] > 0 for c in result["cases"])
    assert result["matmul_gflops"] > 0
    # a 3D view of the same side costs more per sample than a 2D one (7^3 against 11^2 cells, 3^3 kernels)
    assert result["cases"][1]["mflop_per_sample"] > result["cases"][0]["mflop_per_sample"]


def test_gradient_ceiling_counts_flops_per_sample():
    """The FLOPs per sample of the gradient step do not depend on the batch's shape (each sample costs the same),
    and are those of the forward pass and its backward: more than twice the forward's alone."""
    import torch
    from torch.utils.flop_counter import FlopCounterMode

    from primalctl.bench.model_bench import gradient_ceiling
    from primalctl.config import load_config
    from primalctl.models.checkpoint import spec_of
    from primalctl.models.config import ModelConfig, TrainConfig
    from primalctl.models.network import build_network

    cfg = load_config(TrainConfig, {"dim": 2, "world": {"view_size": 7}})
    net = build_network(spec_of(cfg), ModelConfig("small"))
    a = gradient_ceiling(net, 2, 3, torch.device("cpu"), 1)
    b = gradient_ceiling(net, 4, 5, torch.device("cpu"), 1)
    assert abs(a["mflop_per_sample"] - b["mflop_per_sample"]) < 1e-9 * a["mflop_per_sample"] + 1e-12
    with torch.no_grad(), FlopCounterMode(display=False) as fwd:
        net.forward_sequence(torch.rand(2, 3, net.spec.channels, 7, 7), torch.rand(2, 3, net.spec.goal_size),
                             net.initial_state(3))
    assert a["mflop_per_sample"] > 2 * fwd.get_total_flops() / 6 / 1e6


def test_eval_bench_json():
    res = runner.invoke(app, ["bench", "eval", "--agents", "20", "--steps", "2", "--quick", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["benchmark"] == "eval" and data["cases"][0]["agents"] == 20
    assert all(c["ms_per_step"] > 0 for c in data["cases"])


def test_eval_bench_times_the_heuristic_channels():
    # the network is built for the heuristic channels' extra view planes, so a case whose environment
    # left them out would fail in the first forward pass instead of timing it
    import torch

    from primalctl.bench.model_bench import EvalCase, eval_case

    row = eval_case(EvalCase(2, "small", 2, heuristic=True), 12, 16, 0.1, 2, torch.device("cpu"))
    assert row["heuristic"] is True and row["pred_step"] == 2
    assert row["reset_ms"] > 0 and row["ms_per_step"] >= row["inference_ms"] > 0


def test_plan_bench_times_search_and_refinement_apart():
    res = runner.invoke(app, ["bench", "plan", "--agents", "30", "--agents", "60", "--episodes", "2", "--json"])
    assert res.exit_code == 0, res.output
    cases = json.loads(res.output)["cases"]
    assert [c["agents"] for c in cases] == [30, 60]
    for c in cases:
        assert c["solved"] == 2 and c["episodes"] == 2 and c["nodes"] >= c["steps"] > 0
        assert c["search_s"] > 0 and c["refine_s"] > 0 and 0 < c["refined_soc"] <= 1.0


def test_plan_bench_refuses_an_empty_team():
    res = runner.invoke(app, ["bench", "plan", "--agents", "0"])
    assert res.exit_code != 0 and "--agents must be at least 1" in res.output
