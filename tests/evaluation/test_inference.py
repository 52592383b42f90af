"""eval's inference config: ``Inference.resolved`` fills in each default (written once, in
``evaluation.inference``) and refuses a contradiction in one line; a resolved Inference is the factory and its
fingerprint."""

import pickle

import pytest

from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.inference import DEFAULT_SHIELD, LACAM_REFINE, Inference
from primalctl.planning.lacam import LACAM_NODES, SearchBudget


def test_the_defaults_are_filled_in_once():
    model = Inference().resolved()
    assert (model.shield, model.sample, model.heuristic, model.lacam_refine) == (DEFAULT_SHIELD, True, True,
                                                                                 LACAM_REFINE)
    assert model.budget == SearchBudget(LACAM_NODES, None, grows=True)
    assert Inference(dim=3).resolved().heuristic is False  # 3D: PRIMAL's observation
    unshielded = Inference(shield="none").resolved()
    assert (unshielded.sample, unshielded.lacam_refine) == (False, 0)  # greedy, nothing to refine
    path = Inference(policy="shortest-path").resolved()
    assert (path.shield, path.sample, path.heuristic) == ("none", False, False)
    assert Inference(shield="lacam", time_limit=2.0).resolved().budget == SearchBudget(None, 2.0)
    assert model.resolved() == model  # resolving twice changes nothing
    assert (model.score, unshielded.score, path.score) == ("all", None, None)  # a shield's network scores everyone
    assert "score" not in model.fingerprint()["inference"]  # as before the option: older journals resume
    assert Inference(score="contested").resolved().fingerprint()["inference"]["score"] == "contested"


@pytest.mark.parametrize("native", [True, False])
def test_bf16_by_default_under_a_shield_where_the_device_runs_it_natively(monkeypatch, native):
    import primalctl.models.policy as models

    monkeypatch.setattr(models, "native_bf16", lambda device: native)
    assert Inference().resolved().bf16 is native  # the network breaks the shield's ties
    assert Inference(shield="pibt").resolved().bf16 is native
    assert Inference(shield="none").resolved().bf16 is False  # PRIMAL's test acts on the argmax
    assert Inference(policy="pibt").resolved().bf16 is False  # no network
    assert Inference(bf16=False).resolved().bf16 is False and Inference(bf16=True, shield="none").resolved().bf16


@pytest.mark.parametrize("options, message", [
    ({"policy": "pibt", "bf16": True}, "--bf16 is for --policy model, not pibt"),
    ({"policy": "astar"}, "--policy 'astar' is not one of model, pibt, shortest-path"),
    ({"policy": "pibt", "checkpoint": "x.pt"}, "--checkpoint is for --policy model, not pibt"),
    ({"policy": "pibt", "shield": "none"}, "without one it is --policy shortest-path"),
    ({"policy": "shortest-path", "shield": "pibt"}, "acts without a shield"),
    ({"shield": "pibt", "lacam_nodes": 10}, "--lacam-nodes sets the budget of --shield lacam"),
    ({"shield": "none", "lacam_refine": 5}, "--lacam-refine refines the plans of --shield lacam"),
    ({"lacam_nodes": 0}, "--lacam-nodes 0 must be at least 1"),
    ({"time_limit": float("inf")}, "--time-limit inf must be a number of seconds above 0"),
    ({"lacam_refine": -1}, "--lacam-refine -1 must be between 0"),
    ({"lacam_samples": 0}, "--lacam-samples 0 must be between 1 and 64"),
    ({"refine_time_limit": 0.0}, "--refine-time-limit 0 must be a number of seconds above 0"),
    ({"refine_time_limit": 1.0, "lacam_refine": 0}, "which --lacam-refine 0 turns off"),
    ({"shield": "pibt", "refine_time_limit": 1.0}, "--refine-time-limit bounds the refinement of --shield lacam"),
    ({"shield": "pibt", "lacam_samples": 4}, "--lacam-samples sets the configuration generation of --shield lacam"),
    ({"view": 4}, "--view 4 must be an odd side"),
    ({"view": 11, "checkpoint": "x.pt"}, "drop one of them"),
    ({"temperature": 0.0}, "--temperature 0.0 must be above 0"),
    ({"shield": "none", "temperature": 2.0}, "drop --greedy"),
    ({"pred_step": -1}, "--pred-step -1 must be 0"),
    ({"shield": "wall"}, "--shield 'wall' is not one of"),
    ({"policy": "shortest-path", "guide_margin": 5}, "there is no shield here"),
    ({"shield": "none", "guide_margin": 5}, "there is no shield here"),
    ({"policy": "pibt", "guide_margin": -2}, "--guide-margin -2 must be -1"),
    ({"policy": "pibt", "score": "contested"}, "--score is for --policy model, not pibt"),
    ({"shield": "none", "score": "contested"}, "there is no shield here (drop --score)"),
    ({"score": "some"}, "--score 'some' is not one of all, contested"),
])
def test_a_contradiction_is_one_line(options, message):
    with pytest.raises(EvaluationError, match=message.replace("(", r"\(").replace(")", r"\)")) as err:
        Inference(**options).resolved()
    assert "\n" not in str(err.value)


def test_a_resolved_inference_is_a_picklable_factory_with_its_fingerprint():
    pibt = Inference(policy="pibt", lacam_nodes=300).resolved()
    assert pickle.loads(pickle.dumps(pibt)) == pibt
    assert pibt().name.startswith("PIBT (shortest-path preferences), LaCAM")
    assert pibt().name.endswith("guide paths +5")
    plain = Inference(policy="pibt", guide_margin=-1).resolved()
    assert "guide" not in plain().name and "guide_margin" not in plain.fingerprint()["inference"]
    assert Inference(policy="pibt").resolved().fingerprint()["inference"]["guide_margin"] == 5
    shipped = Inference().resolved().fingerprint()["inference"]
    assert len(shipped["checkpoint"]) == 64  # the shipped model's content hash, not its path
    assert pibt.fingerprint() != Inference(policy="pibt").resolved().fingerprint()


def test_a_progress_rule_is_one_module_and_one_value():
    """``planning.rules`` lists its modules; the deadlock rule runs in eval's search and shows in the name; a
    name that is no module is refused with the list."""
    from primalctl.planning.rules import rule_names

    assert "deadlock" in rule_names()
    ruled = Inference(policy="pibt", progress_rule="deadlock").resolved()
    policy = ruled()
    assert policy.name == "PIBT (shortest-path preferences), LaCAM (deadlock) + LNS 1000, guide paths +5"
    assert [type(r).__name__ for r in policy.rules] == ["Deadlock"]
    assert ruled.fingerprint() != Inference(policy="pibt").resolved().fingerprint()
    with pytest.raises(EvaluationError, match="--progress-rule 'dead' is not one of deadlock"):
        Inference(progress_rule="dead").resolved()
    with pytest.raises(EvaluationError, match="--progress-rule is a rule of --shield lacam"):
        Inference(shield="pibt", progress_rule="deadlock").resolved()
