"""`primalctl eval` end to end on tiny worlds: table, JSON, CSV, plots, saved paths, GIF, baseline, suite, errors."""

import json

import pytest
from PIL import Image
from typer.testing import CliRunner

from primalctl.cli import app
from primalctl.core.paths import validate_paths
from primalctl.core.pathsfile import count_episodes, read_episode

runner = CliRunner()
CELL_KEYS = {"success_rate", "episodes", "agents", "mean_episode_length", "mean_sum_of_costs", "dim", "size",
             "shape", "density", "source", "map", "max_steps"}


def run_eval(*args):
    return runner.invoke(app, ["eval", "--policy", "shortest-path", *map(str, args)])


def ok(res):
    assert res.exit_code == 0, res.output
    return res


def one_line_error(res, fragment):
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.output, res.output
    assert fragment in lines[0], lines[0]


def test_tiny_world_writes_table_json_csv_plots_paths_and_gif(tmp_path):
    out, paths = tmp_path / "out", tmp_path / "paths.h5"
    res = ok(run_eval("--size", 10, "--density", 0.1, "--agents", 4, "--episodes", 4, "--out", out,
                      "--save-paths", paths, "--animate", 2))
    assert "success" in res.output and "2D 10x10 d=0.10" in res.output and "PRIMAL" in res.output
    cells = json.loads((out / "results.json").read_text())
    assert isinstance(cells, list) and len(cells) == 1
    cell = cells[0]
    assert CELL_KEYS <= cell.keys()
    assert (cell["agents"], cell["episodes"], cell["size"], cell["density"]) == (4, 4, 10, 0.1)
    assert cell["policy"] == "shortest-path" and cell["primal_published_success"] == 1.0
    assert 0.0 <= cell["success_rate"] <= 1.0
    csv_lines = (out / "results.csv").read_text().splitlines()
    assert csv_lines[0].startswith("dim,shape,density,agents") and len(csv_lines) == 2
    assert len((out / "episodes.csv").read_text().splitlines()) == 5
    for png in ("success.png", "episode_length.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert count_episodes(paths) == 4
    for i in range(4):
        ep = read_episode(paths, i)
        report = validate_paths(ep.world, ep.paths, require_goals=ep.attrs["success"])
        assert report.valid, report.problem
        assert ep.attrs["policy"] == "shortest-path" and ep.paths.shape[0] == ep.attrs["steps"] + 1
    gif = Image.open(out / "animation.gif")
    assert gif.format == "GIF" and gif.n_frames > 2


def test_no_plots_writes_the_results_without_the_figures(tmp_path):
    out = tmp_path / "out"
    res = ok(run_eval("--size", 10, "--density", 0.1, "--agents", 4, "--episodes", 2, "--out", out, "--no-plots"))
    assert json.loads((out / "results.json").read_text())[0]["episodes"] == 2
    assert (out / "episodes.csv").is_file() and "png" not in res.output
    assert not list(out.glob("*.png"))


def test_3d_world_and_animation(tmp_path):
    out = tmp_path / "o3"
    ok(run_eval("--dim", 3, "--size", 5, "--density", 0.1, "--agents", 3, "--episodes", 1, "--max-steps", 12,
                "--out", out, "--animate", 1))
    cell = json.loads((out / "results.json").read_text())[0]
    assert cell["dim"] == 3 and cell["shape"] == [5, 5, 5] and cell["primal_published_success"] is None
    gif = Image.open(out / "animation.gif")
    assert gif.n_frames > 1 and gif.size[0] == 2 * gif.size[1]  # the perspective and the top view side by side


def test_odrm_baseline_beside_the_policy(tmp_path):
    out = tmp_path / "b"
    res = ok(runner.invoke(app, ["eval", "--dim", "3", "--size", "8", "--density", "0.1", "--agents", "3",
                                 "--episodes", "3", "--baseline", "odrm", "--baseline-time-limit", "2",
                                 "--out", str(out)], env={"COLUMNS": "80"}))
    table = res.output[res.output.index("primalctl eval:"):res.output.index("wrote ")]
    assert "ODrM*" in table and "SoC/LB" in table and "3D 8x8x8 d=0.10" in table
    assert all(len(line) <= 80 for line in table.splitlines()), table  # readable in a terminal, a log, a pipe
    cell = json.loads((out / "results.json").read_text())[0]
    assert cell["baseline"] == "odrm" and cell["baseline_success_rate"] == 1.0
    assert cell["baseline_mean_episode_length"] <= cell["max_steps"]
    assert cell["baseline_mean_soc_ratio"] >= 1.0


def test_suite_cut_down_to_tiny_cells(tmp_path):
    out = tmp_path / "s"
    ok(run_eval("--suite", "primal", "--suite-max-size", 10, "--suite-max-agents", 8, "--episodes", 2,
                "--max-steps", 40, "--out", out))
    cells = json.loads((out / "results.json").read_text())
    assert [(c["size"], c["density"], c["agents"]) for c in cells] == [
        (10, d, a) for d in (0.0, 0.1, 0.2, 0.3) for a in (4, 8)]
    assert all(c["primal_published_success"] is not None and c["episodes"] == 2 for c in cells)


def test_agents_alone_picks_a_world_and_says_so(tmp_path):
    res = ok(run_eval("--agents", 30, "--episodes", 1, "--max-steps", 10, "--out", tmp_path / "a"))
    assert "world chosen for 30 agents: 2D 40x40, density 0.0" in res.output
    cell = json.loads((tmp_path / "a" / "results.json").read_text())[0]
    assert cell["size"] == 40 and cell["density"] == 0.0


def test_map_and_scen(tmp_path):
    (tmp_path / "m.map").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    scen = ["version 1"] + [f"0\tm.map\t4\t3\t{sx}\t{sy}\t{gx}\t{gy}\t0"
                            for sx, sy, gx, gy in ((0, 0, 3, 2), (3, 0, 0, 2))]
    (tmp_path / "m.scen").write_text("\n".join(scen) + "\n")
    out = tmp_path / "mo"
    ok(run_eval("--map", tmp_path / "m.map", "--scen", tmp_path / "m.scen", "--agents", 2, "--out", out))
    cell = json.loads((out / "results.json").read_text())[0]
    assert cell["source"] == "map" and cell["map"] == "m.map" and cell["shape"] == [3, 4] and cell["episodes"] == 1


def test_dataset_worlds(tmp_path):
    data = tmp_path / "w.h5"
    ok(runner.invoke(app, ["gen-maps", "--size", "8", "--density", "0.1", "--agents", "3", "--count", "3",
                           "--out", str(data)]))
    out = tmp_path / "d"
    ok(run_eval("--data", data, "--out", out))
    cell = json.loads((out / "results.json").read_text())[0]
    assert cell["source"] == "dataset" and cell["episodes"] == 3 and cell["agents"] == 3


def test_two_workers_give_the_same_results(tmp_path):
    rows = []
    for w in (1, 2):
        ok(run_eval("--size", 10, "--agents", 5, "--episodes", 3, "--workers", w, "--out", tmp_path / str(w)))
        cell = json.loads((tmp_path / str(w) / "results.json").read_text())[0]
        rows.append({k: v for k, v in cell.items() if "time" not in k})
    assert rows[0] == rows[1]


@pytest.mark.parametrize("args, fragment", [
    (["--size", 5, "--density", 0.2, "--agents", 30], "30 agents do not fit on 20 free cells"),
    (["--agents", 4, "--density", 1.5, "--size", 5], "density 1.5"),
    (["--map", "x.map"], "--map needs --agents"),
    (["--data", "missing.h5"], "does not exist"),
    (["--suite", "primal", "--data", "x.h5"], "exclude each other"),
    (["--agents", 4, "--size", 6, "--baseline", "cbs"], "baseline 'cbs'"),
    (["--agents", 4, "--size", 6, "--workers", 0], "--workers 0"),
    (["--agents", 4, "--size", 6, "--collision-system", "first"], "--collision-system 'first' is not one of"),
    (["--agents", 4, "--size", 6, "--temperature", 0.5], "--temperature is for --policy model, not shortest-path"),
    (["--agents", 4, "--size", 6, "--policy", "model", "--greedy", "--temperature", 0.5],
     "--temperature 0.5 scales sampled preferences; drop --greedy"),
    (["--agents", 4, "--size", 6, "--policy", "model", "--temperature", 0], "--temperature 0.0 must be above 0"),
    (["--agents", 4, "--size", 6, "--shield", "freeze"], "--shield 'freeze' is not one of pibt, lacam, none"),
    (["--agents", 4, "--size", 6, "--shield", "pibt"], "--policy shortest-path acts without a shield"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--shield", "pibt", "--lacam-nodes", 10],
     "--lacam-nodes sets the budget of"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--shield", "lacam", "--lacam-nodes", 0], "--lacam-nodes 0"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--shield", "pibt", "--time-limit", 1],
     "--time-limit sets the budget of --shield lacam; add --shield lacam"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--time-limit", 0],
     "--time-limit 0 must be a number of seconds above 0"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--shield", "none"], "--policy pibt is shortest-path"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--shield", "pibt", "--lacam-refine", 1],
     "--lacam-refine refines the plans of --shield lacam"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--lacam-refine", -1], "--lacam-refine -1 must be between"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--lacam-samples", 65], "--lacam-samples 65 must be between"),
    (["--agents", 4, "--size", 6, "--policy", "pibt", "--checkpoint", "x.pt"], "--checkpoint is for --policy model"),
])
def test_bad_input_gives_one_line(tmp_path, args, fragment):
    one_line_error(run_eval(*args, "--out", tmp_path / "e"), fragment)
    assert not (tmp_path / "e").exists()  # a refused command leaves nothing behind, not even the folder


def test_unknown_policy_and_missing_checkpoint(tmp_path):
    res = runner.invoke(app, ["eval", "--policy", "random", "--agents", "2", "--size", "5", "--out",
                              str(tmp_path / "e")])
    one_line_error(res, "policy 'random'")
    res = runner.invoke(app, ["eval", "--checkpoint", str(tmp_path / "none.pt"), "--agents", "2", "--size", "5",
                              "--out", str(tmp_path / "e")])
    one_line_error(res, "does not exist")


def test_default_model_without_a_shipped_one_is_a_one_line_error(tmp_path):
    res = runner.invoke(app, ["eval", "--dim", "3", "--pred-step", "3", "--agents", "2", "--size", "5",
                              "--out", str(tmp_path / "e")])
    one_line_error(res, "ships no model for 3D with pred_step 3")


@pytest.mark.parametrize(("dim", "extra"), [("2", ["--no-heuristic"]), ("3", []), ("2", [])])
@pytest.mark.parametrize("pred", ["0", "2"])
def test_shipped_models_run_by_default(tmp_path, dim, pred, extra):
    res = runner.invoke(app, ["eval", "--dim", dim, "--pred-step", pred, "--agents", "3", "--size", "8",
                              "--episodes", "2", *extra, "--out", str(tmp_path / "e")])
    assert res.exit_code == 0, res.output
    cell = json.loads((tmp_path / "e" / "results.json").read_text())[0]
    assert ("heuristic channels" in cell["policy"]) == (dim == "2" and not extra), cell["policy"]


def test_sampled_policy_says_so_in_its_name(tmp_path):
    names = {}
    for extra in (["--greedy"], [], ["--temperature", "0.5"]):
        out = tmp_path / str(len(extra))
        res = runner.invoke(app, ["eval", "--agents", "3", "--size", "8", "--episodes", "2", "--no-bf16", *extra,
                                  "--out", str(out)])
        assert res.exit_code == 0, res.output
        names[len(extra)] = json.loads((out / "results.json").read_text())[0]["policy"]
    model = "PRIMAL + heuristic channels (primal-2d-pred0-heuristic.pt"
    lacam = "LaCAM + LNS 1000, guide paths +5"
    assert names == {1: f"{model}), {lacam}", 0: f"{model}, sampled), {lacam}",
                     2: f"{model}, sampled at temperature 0.5), {lacam}"}
    res = runner.invoke(app, ["eval", "--agents", "3", "--size", "8", "--episodes", "1", "--bf16", "--out",
                              str(tmp_path / "b")])
    assert res.exit_code == 0, res.output
    assert json.loads((tmp_path / "b" / "results.json").read_text())[0]["policy"] == f"{model}, sampled, bf16), {lacam}"


def test_heuristic_flag_names_its_shipped_file_and_refuses_checkpoints_without_the_channels(tmp_path):
    from primalctl.shipped import shipped_model_path

    assert shipped_model_path(2, 2, heuristic=True).name == "primal-2d-pred2-heuristic.pt"
    assert shipped_model_path(2, 2).name == "primal-2d-pred2.pt"
    assert shipped_model_path(3, 2, True, 11, intent=True).name == "primal-3d-pred2-heuristic-intent-view11.pt"
    assert shipped_model_path(3, 0, heuristic=True).is_file()  # the 3D one with heuristic channels ships
    res = runner.invoke(app, ["eval", "--dim", "3", "--pred-step", "2", "--heuristic", "--agents", "2", "--size", "5",
                              "--out", str(tmp_path / "e")])
    one_line_error(res, "ships no model for 3D with pred_step 2 with heuristic channels")
    res = runner.invoke(app, ["eval", "--checkpoint", str(shipped_model_path(2, 0)), "--heuristic", "--agents", "2",
                              "--size", "5", "--out", str(tmp_path / "e")])
    one_line_error(res, "was trained without heuristic channels")
    res = run_eval("--heuristic", "--agents", 2, "--size", 5, "--out", tmp_path / "e")
    one_line_error(res, "--heuristic is for --policy model")


def test_view_flag_picks_a_shipped_model_by_its_view_side(tmp_path):
    from primalctl.shipped import shipped_model_path

    assert shipped_model_path(3, 0, heuristic=True, view=11).name == "primal-3d-pred0-heuristic-view11.pt"
    assert shipped_model_path(3, 0, heuristic=True, view=7) == shipped_model_path(3, 0, heuristic=True)  # defaults
    assert shipped_model_path(2, 0, view=11) == shipped_model_path(2, 0)
    for pred in ("0", "2"):  # the paper's 11^3 view, 3D PRIMAL and PRIMALc
        out = tmp_path / f"v{pred}"
        res = runner.invoke(app, ["eval", "--dim", "3", "--pred-step", pred, "--heuristic", "--view", "11",
                                  "--agents", "3", "--size", "8", "--episodes", "2", "--out", str(out)])
        assert res.exit_code == 0, res.output
        policy = json.loads((out / "results.json").read_text())[0]["policy"]
        assert f"primal-3d-pred{pred}-heuristic-view11.pt" in policy, policy
    res = runner.invoke(app, ["eval", "--dim", "3", "--heuristic", "--view", "13", "--agents", "2", "--size", "5",
                              "--out", str(tmp_path / "e")])
    one_line_error(res, "with heuristic channels and a 13-cell view")
    res = runner.invoke(app, ["eval", "--view", "4", "--agents", "2", "--size", "5", "--out", str(tmp_path / "e")])
    one_line_error(res, "--view 4 must be an odd side")
    res = runner.invoke(app, ["eval", "--checkpoint", str(shipped_model_path(2, 0)), "--view", "7", "--agents", "2",
                              "--size", "5", "--out", str(tmp_path / "e")])
    one_line_error(res, "was trained with view side 11, not --view 7; leave out --view")
    res = run_eval("--policy", "pibt", "--view", 11, "--agents", 2, "--size", 5, "--out", tmp_path / "e")
    one_line_error(res, "--view is for --policy model")


def test_corrupt_checkpoint_is_a_one_line_error(tmp_path):
    bad = tmp_path / "checkpoint.pt"
    bad.write_bytes(b"not a checkpoint at all")
    res = runner.invoke(app, ["eval", "--checkpoint", str(bad), "--agents", "2", "--size", "5",
                              "--out", str(tmp_path / "e")])
    one_line_error(res, str(bad))


def test_a_checkpoint_brings_its_pred_step_dim_view_and_heuristic_channels(tmp_path):
    """With --checkpoint, the options left out take what it was trained with: a PRIMALc checkpoint runs without
    --pred-step, a 3D one draws 3D worlds without --dim (generated and the suite alike) and takes a 3D dataset."""
    from primalctl.shipped import shipped_model_path

    tiny = ["--agents", "3", "--episodes", "1", "--shield", "none"]
    ok(runner.invoke(app, ["eval", "--checkpoint", str(shipped_model_path(2, 2, heuristic=True)), "--size", "6",
                           *tiny, "--out", str(tmp_path / "p2")]))
    cell = json.loads((tmp_path / "p2" / "results.json").read_text())[0]
    assert cell["policy"].startswith("PRIMALc + heuristic channels (primal-2d-pred2-heuristic.pt"), cell["policy"]
    ok(runner.invoke(app, ["eval", "--checkpoint", str(shipped_model_path(3, 2, heuristic=True, view=11)),
                           "--size", "5", "--max-steps", "12", *tiny, "--out", str(tmp_path / "d3")]))
    cell = json.loads((tmp_path / "d3" / "results.json").read_text())[0]
    assert cell["dim"] == 3 and cell["shape"] == [5, 5, 5], cell
    assert "primal-3d-pred2-heuristic-view11.pt" in cell["policy"]
    data = tmp_path / "w3.h5"
    ok(runner.invoke(app, ["gen-maps", "--dim", "3", "--size", "5", "--agents", "2", "--count", "1",
                           "--out", str(data)]))
    ok(runner.invoke(app, ["eval", "--checkpoint", str(shipped_model_path(3, 0)), "--data", str(data),
                           "--shield", "none", "--max-steps", "12", "--out", str(tmp_path / "data3")]))
    assert json.loads((tmp_path / "data3" / "results.json").read_text())[0]["dim"] == 3
    ok(runner.invoke(app, ["eval", "--checkpoint", str(shipped_model_path(3, 0)), "--suite", "primal",
                           "--suite-max-size", "10", "--suite-max-agents", "4", "--episodes", "1", "--max-steps", "12",
                           "--shield", "none", "--out", str(tmp_path / "suite3")]))
    cells = json.loads((tmp_path / "suite3" / "results.json").read_text())
    assert [c["shape"] for c in cells] == [[10, 10, 10]] * 4


@pytest.mark.parametrize("model, args, fragment", [
    ((2, 2, True, None), ["--pred-step", "0"], "was trained with pred_step 2, not --pred-step 0; leave out "
                                               "--pred-step (eval reads it from the checkpoint) or give another"),
    ((3, 0, False, None), ["--dim", "2", "--pred-step", "2"], "was trained for 3D with pred_step 0, not --dim 2 "
                                                              "--pred-step 2; leave out --dim and --pred-step"),
    ((2, 0, True, None), ["--no-heuristic"], "was trained with heuristic channels, not --no-heuristic"),
    ((2, 0, False, None), ["--heuristic"], "was trained without heuristic channels, not --heuristic"),
    ((3, 0, True, 11), ["--view", "7"], "was trained with view side 11, not --view 7"),
    ((3, 0, False, None), ["--map", "maze-33x33"], "was trained for 3D, not the 2D worlds of --map maze-33x33.map; "
                                                   "give 3D worlds or another checkpoint"),
])
def test_an_option_contradicting_the_checkpoint_is_refused_in_one_line_leaving_nothing(tmp_path, model, args,
                                                                                        fragment):
    from primalctl.shipped import shipped_model_path

    ckpt = shipped_model_path(*model)
    res = runner.invoke(app, ["eval", "--checkpoint", str(ckpt), "--agents", "3", *args,
                              *(["--size", "5"] if "--map" not in args else []), "--episodes", "1",
                              "--out", str(tmp_path / "e")])
    one_line_error(res, f"{ckpt} {fragment}")
    assert not (tmp_path / "e").exists()


def test_dim_contradicting_the_worlds_of_a_map_is_refused(tmp_path):
    res = run_eval("--dim", 3, "--map", "maze-33x33", "--agents", 2, "--out", tmp_path / "e")
    one_line_error(res, "--dim 3 contradicts the 2D worlds of --map maze-33x33.map; leave out --dim")
    assert not (tmp_path / "e").exists()


class FakeModels:
    """Stands in for primalctl.models.policy (records load_policy's arguments, checks the prediction channels)
    and primalctl.models.checkpoint (every checkpoint observes ``spec``)."""

    def __init__(self, fail=None, spec=None):
        from primalctl.core.observation import ObservationSpec

        self.calls, self.fail = [], fail
        self.spec = spec or ObservationSpec(dim=2, view_size=11, pred_steps=2)

    def observation_of(self, path):
        return self.spec

    @staticmethod
    def Acting(sample, temperature, bf16):  # noqa: N802 (stands in for the class)
        from types import SimpleNamespace

        return SimpleNamespace(sample=sample, temperature=temperature, bf16=bf16)

    def load_policy(self, checkpoint, *, dim, pred_step, device, heuristic, view=None, acting):
        from primalctl.planning.shield import DistanceRanker

        self.calls.append((checkpoint, dim, pred_step, device, acting.sample, acting.bf16, heuristic,
                           acting.temperature))
        if self.fail:
            raise self.fail
        models = self

        class Checked(DistanceRanker):
            name = "fake-model"
            observes = True  # reads the observation (LaCAM observes each configuration, passes no obs)

            def preferences(self, env, obs, info):
                models.channels = env.observer.view.shape[1]
                return super().preferences(env, obs, info)

        return Checked()


def install_fake(monkeypatch, fake):
    import sys
    import types

    module = types.ModuleType("primalctl.models.policy")
    module.load_policy, module.Acting = fake.load_policy, fake.Acting
    module.native_bf16 = lambda device: True  # a device that runs bfloat16 natively
    checkpoint = types.ModuleType("primalctl.models.checkpoint")
    checkpoint.observation_of = fake.observation_of
    monkeypatch.setitem(sys.modules, "primalctl.models", types.ModuleType("primalctl.models"))
    monkeypatch.setitem(sys.modules, "primalctl.models.policy", module)
    monkeypatch.setitem(sys.modules, "primalctl.models.checkpoint", checkpoint)


def test_model_policy_gets_its_options_and_the_prediction_channels(tmp_path, monkeypatch):
    fake = FakeModels()
    install_fake(monkeypatch, fake)
    ckpt = tmp_path / "checkpoint.pt"
    ckpt.write_bytes(b"weights")
    res = runner.invoke(app, ["eval", "--checkpoint", str(ckpt), "--pred-step", "2", "--device", "cpu", "--sample",
                              "--temperature", "0.5", "--bf16", "--size", "8", "--agents", "3",
                              "--episodes", "1", "--out", str(tmp_path / "m")])
    ok(res)
    assert fake.calls == [(ckpt, 2, 2, "cpu", True, True, False, 0.5)]
    assert fake.channels == 4 + 2
    policy = json.loads((tmp_path / "m" / "results.json").read_text())[0]["policy"]
    assert policy == "fake-model, LaCAM + LNS 1000, guide paths +5"
    ok(runner.invoke(app, ["eval", "--size", "8", "--agents", "3", "--episodes", "1", "--dim", "3",
                           "--out", str(tmp_path / "m3")]))
    # sampled, and in bfloat16 where the device runs it natively (the fake's does), under the shield by default
    assert fake.calls[-1] == (None, 3, 0, "auto", True, True, False, 1.0)
    ok(runner.invoke(app, ["eval", "--size", "8", "--agents", "3", "--episodes", "1", "--heuristic",
                           "--out", str(tmp_path / "mh")]))
    assert fake.calls[-1] == (None, 2, 0, "auto", True, True, True, 1.0)


def test_unreadable_checkpoint_is_one_line_naming_it(tmp_path, monkeypatch):
    install_fake(monkeypatch, FakeModels(fail=RuntimeError("invalid load key, 'n'.\nmore detail")))
    bad = tmp_path / "checkpoint.pt"
    bad.write_bytes(b"not a checkpoint at all")
    res = runner.invoke(app, ["eval", "--checkpoint", str(bad), "--agents", "2", "--size", "5",
                              "--out", str(tmp_path / "e")])
    one_line_error(res, f"checkpoint {bad} cannot be loaded (RuntimeError: invalid load key")


def test_collision_system_is_applied_and_reported(tmp_path):
    rows = {}
    for system in ("block_both", "priority"):
        ok(run_eval("--size", 8, "--density", 0.0, "--agents", 24, "--episodes", 3, "--collision-system", system,
                    "--out", tmp_path / system))
        rows[system] = json.loads((tmp_path / system / "results.json").read_text())[0]
        assert rows[system]["collision_system"] == system
    # 24 shortest-path agents on 8x8 contest cells all the time; letting one of them through refuses fewer
    assert rows["priority"]["collisions_per_agent_step"] < rows["block_both"]["collisions_per_agent_step"]
    # without a shield the default is PRIMAL's protocol, one agent at a time
    ok(run_eval("--size", 8, "--density", 0.0, "--agents", 24, "--episodes", 3, "--out", tmp_path / "default"))
    row = json.loads((tmp_path / "default" / "results.json").read_text())[0]
    assert row["collision_system"] == "sequential"
    assert row["collisions_per_agent_step"] < rows["block_both"]["collisions_per_agent_step"]


@pytest.mark.parametrize("policy, shield, workers", [("pibt", "lacam", "2"), ("model", "pibt", "1")])
def test_the_shield_works_with_workers_paths_animations_the_baseline_maps_and_datasets(tmp_path, policy, shield,
                                                                                      workers):
    """Under each shield: on a shipped map, with workers, the ODrM* baseline, saved paths and an animation; then on
    a dataset's worlds; no move is ever refused, and the saved paths pass the independent validator."""
    from primalctl.core.paths import validate_paths
    from primalctl.core.pathsfile import count_episodes, read_episode

    out, paths = tmp_path / "map", tmp_path / "paths.h5"
    ok(runner.invoke(app, ["eval", "--policy", policy, "--shield", shield, "--map", "maze-33x33", "--agents", "8",
                           "--episodes", "2", "--workers", workers, "--baseline", "odrm", "--animate", "1",
                           "--save-paths", str(paths), "--out", str(out)]))
    cell = json.loads((out / "results.json").read_text())[0]
    stage = "LaCAM + LNS 1000" if shield == "lacam" else "PIBT shield"
    assert cell["policy"].endswith(f"{stage}, guide paths +5"), cell["policy"]
    assert cell["collisions_per_agent_step"] == 0 and cell["baseline_success_rate"] is not None
    assert (out / "animation.gif").exists() and count_episodes(paths) == 2
    episode = read_episode(paths, 1)
    assert validate_paths(episode.world, episode.paths, require_goals=False).valid
    data = tmp_path / "w.h5"
    ok(runner.invoke(app, ["gen-maps", "--size", "8", "--agents", "6", "--count", "2", "--out", str(data)]))
    ok(runner.invoke(app, ["eval", "--policy", policy, "--shield", shield, "--data", str(data),
                           "--out", str(tmp_path / "d")]))
    assert json.loads((tmp_path / "d" / "results.json").read_text())[0]["episodes"] == 2


def test_save_paths_may_go_into_the_new_output_folder_but_not_a_missing_one(tmp_path):
    out = tmp_path / "new"
    ok(run_eval("--policy", "pibt", "--size", 8, "--agents", 3, "--episodes", 1, "--out", out,
                "--save-paths", out / "paths.h5"))
    assert (out / "paths.h5").is_file()
    res = run_eval("--policy", "pibt", "--size", 8, "--agents", 3, "--episodes", 1, "--out", tmp_path / "b",
                   "--save-paths", tmp_path / "missing" / "paths.h5")
    one_line_error(res, "folder")
    assert not (tmp_path / "b").exists()  # nothing written before the error


def test_refinement_keeps_every_episode_s_success_and_never_raises_its_cost(tmp_path):
    """--lacam-refine shortens plans LaCAM found and touches nothing else: episode by episode, the same worlds are
    solved, at a sum of costs no higher, and lower somewhere on crowded worlds."""
    import csv

    rows = {}
    for refine in ("0", "50"):
        out = tmp_path / refine
        ok(run_eval("--policy", "pibt", "--size", 10, "--density", 0.3, "--agents", 16, "--episodes", 8,
                    "--seed", 3, "--lacam-refine", refine, "--out", out))
        with (out / "episodes.csv").open() as f:
            rows[refine] = list(csv.DictReader(f))
    assert [r["success"] for r in rows["0"]] == [r["success"] for r in rows["50"]]
    pairs = [(int(a["sum_of_costs"]), int(b["sum_of_costs"])) for a, b in zip(rows["0"], rows["50"], strict=True)
             if a["success"] == "True"]
    assert pairs and all(after <= before for before, after in pairs)
    assert any(after < before for before, after in pairs)


@pytest.mark.parametrize("args, fragment", [
    ([], "PRIMALc + heuristic channels (primal-2d-pred2-heuristic.pt"),  # PRIMAL's test: the model chosen for it
    (["--pred-step", "0"], "(primal-2d-pred0-heuristic.pt"),  # an option chooses the model: the one it names
    (["--no-heuristic"], "(primal-2d-pred0.pt"),
    (["--dim", "3", "--max-steps", "8"], "(primal-3d-pred2-heuristic-view11.pt"),  # 3D: the 11^3 PRIMALc
    (["--dim", "3", "--max-steps", "8", "--pred-step", "0"], "(primal-3d-pred0.pt"),
])
def test_primals_own_test_runs_the_shipped_model_chosen_for_it_unless_an_option_chooses(tmp_path, args, fragment):
    res = runner.invoke(app, ["eval", "--size", "5", "--agents", "2", "--episodes", "1", "--shield", "none",
                              *args, "--out", str(tmp_path / "e")])
    ok(res)
    policy = json.loads((tmp_path / "e" / "results.json").read_text())[0]["policy"]
    assert fragment in policy, policy


@pytest.mark.parametrize("args, fragment", [([], "(primal-2d-pred0-heuristic.pt"),
                                            (["--dim", "3"], "(primal-3d-pred0.pt")])
def test_the_shielded_default_keeps_its_own_model(tmp_path, args, fragment):
    ok(runner.invoke(app, ["eval", "--size", "5", "--agents", "2", "--episodes", "1", "--lacam-refine", "0", *args,
                           "--out", str(tmp_path / "e")]))
    policy = json.loads((tmp_path / "e" / "results.json").read_text())[0]["policy"]
    assert fragment in policy, policy


def test_a_config_file_sets_the_inference_flags_override_it_and_the_written_one_reruns_it(tmp_path):
    config = tmp_path / "pibt.yaml"
    config.write_text("policy: pibt\nshield: pibt\n")
    worlds = ["--size", "8", "--density", "0.2", "--agents", "6", "--episodes", "3", "--seed", "4"]
    ok(runner.invoke(app, ["eval", "--config", config, *worlds, "--out", tmp_path / "a"]))
    written = (tmp_path / "a" / "inference.yaml").read_text()
    assert "policy: pibt" in written and "shield: pibt" in written and "lacam_refine: 0" in written
    ok(runner.invoke(app, ["eval", "--config", config, "--shield", "lacam", "--lacam-refine", "5", *worlds,
                           "--out", tmp_path / "b"]))
    overridden = (tmp_path / "b" / "inference.yaml").read_text()
    assert "policy: pibt" in overridden and "shield: lacam" in overridden and "lacam_refine: 5" in overridden
    ok(runner.invoke(app, ["eval", "--config", tmp_path / "b" / "inference.yaml", *worlds, "--out", tmp_path / "c"]))
    assert (tmp_path / "c" / "inference.yaml").read_text() == overridden
    def plans(run):  # every column but the time per step
        import csv

        with open(tmp_path / run / "episodes.csv") as f:
            return [{k: v for k, v in row.items() if k != "mean_step_time_ms"} for row in csv.DictReader(f)]

    assert plans("c") == plans("b") and len(plans("b")) == 3  # three episodes


@pytest.mark.parametrize("text, fragment", [
    ("polcy: pibt\n", "polcy: unknown key"),
    ("lacam_nodes: many\n", "lacam_nodes: expected an integer"),
    ("- pibt\n", "must hold a mapping"),
    ("shield: lacam\nprogress_rule: nope\n", "--progress-rule 'nope' is not one of"),
])
def test_a_bad_config_file_is_one_line_and_leaves_nothing(tmp_path, text, fragment):
    config = tmp_path / "bad.yaml"
    config.write_text(text)
    res = runner.invoke(app, ["eval", "--config", config, "--size", "6", "--agents", "2", "--out", tmp_path / "out"])
    one_line_error(res, fragment)
    assert not (tmp_path / "out").exists()


def test_eval_says_when_a_world_has_no_plan_and_ends_it_at_once(tmp_path):
    """Two agents on a strip of two cells must swap, which the collision model forbids: LaCAM proves that no plan
    exists, and eval says so, ends the episode at its first step and marks it in episodes.csv."""
    (tmp_path / "strip.map").write_text("type octile\nheight 1\nwidth 2\nmap\n..\n")
    (tmp_path / "strip.scen").write_text("version 1\n0\tstrip.map\t2\t1\t0\t0\t1\t0\t1\n"
                                         "0\tstrip.map\t2\t1\t1\t0\t0\t0\t1\n")
    res = runner.invoke(app, ["eval", "--map", str(tmp_path / "strip.map"), "--scen", str(tmp_path / "strip.scen"),
                              "--agents", "2", "--policy", "pibt", "--out", str(tmp_path / "out")])
    ok(res)
    assert "1 episode has no plan under the collision model" in " ".join(res.output.split())
    row = (tmp_path / "out" / "episodes.csv").read_text().splitlines()[1]
    assert row.endswith(",True") and ",False," in row  # not solved, and no plan
    cell = json.loads((tmp_path / "out" / "results.json").read_text())[0]
    assert cell["no_plan_episodes"] == 1 and cell["success_rate"] == 0.0
