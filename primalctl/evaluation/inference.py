"""What eval plans with, as one frozen, typed config: the policy and every option of its inference, each default
written here once. ``Inference(...).resolved()`` checks the options together (one-line ``EvaluationError``s) and
fills in the defaults; a resolved Inference is also the picklable factory worker processes build their policy
from (``inference()``), and its canonical form, with the checkpoint's content hash, is what a resumed evaluation
must match (``fingerprint``). ``eval --config FILE`` reads its options from YAML (``options_from_yaml``; the flags given
override them), and eval writes the resolved one beside its results (``write_yaml``), which ``--config`` reruns."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, replace
from pathlib import Path

from primalctl.config import load_config, read_yaml, to_dict
from primalctl.errors import ConfigError
from primalctl.evaluation.errors import EvaluationError
from primalctl.planning.lacam import LACAM_NODES, LACAM_RESTART_NODES, NODES_STEPS, SearchBudget
from primalctl.planning.rules import rule_names

POLICIES = ("model", "pibt", "shortest-path")
DEFAULT_SHIELD = "lacam"  # for the model and PIBT (docs/results.md: why)
LACAM_REFINE = 1000  # rounds of large neighbourhood search on a plan LaCAM found (docs/results.md: why)
MAX_REFINE = 1_000_000
MAX_SAMPLES = 64  # --lacam-samples: PIBT runs per successor at most
GUIDE_MARGIN = 5  # --guide-margin: steps a guide path may exceed the agent's distance (docs/evaluation.md: why)
SCORES = ("all", "contested")  # --score: which agents the network scores under a shield
DEFAULT_SCORE = "all"  # docs/evaluation.md: why


@dataclass(frozen=True)
class Inference:
    """eval's policy and its inference options (None: the default, which ``resolved`` fills in).

    ``policy``: 'model' (a trained network: ``checkpoint``, or the shipped model for ``dim``, ``pred_step``,
    ``heuristic`` and ``view``), 'pibt' (shortest-path preferences under the shield) or 'shortest-path' (greedy
    steps, no shield). ``shield``: 'lacam' for the model and PIBT, 'none' for shortest-path. ``sample``: on
    under a shield (the network's draws break PIBT's ties at random, as PIBT's own order does), off without.
    ``heuristic``: the shipped 2D model with heuristic channels, PRIMAL's observation in 3D (with a checkpoint:
    whatever it observes). ``lacam_nodes`` and ``time_limit``: the LaCAM search's budget (configurations, and
    seconds per episode: with ``time_limit`` alone the clock alone bounds it); ``lacam_refine``: rounds of
    refinement on the plan it finds; ``lacam_samples``: PIBT runs per successor configuration, the cheapest kept
    (LaCAM3's Monte-Carlo configuration generation; 1: one); ``refine_time_limit``: seconds after which the
    refinement stops, its rounds done or not (None: its rounds alone); ``lacam_restart``: configurations of the
    search's first try before it restarts with other priorities and twice as many (0: no restarts);
    ``progress_rule``: a rule of ``planning.rules`` the search applies to every configuration it generates (None:
    none); ``guide_margin``: under a shield, the guide paths' margin (``planning.shield.lay_guide``: on a cell of
    its guide path an agent prefers the path's next move; -1: no guide paths). ``bf16``: the network in bfloat16;
    by default on under a shield where the device runs bfloat16 natively (``models.policy.native_bf16``: there the
    network breaks the ties of a distance-first order, and its plans solve what float32's do in less time,
    docs/evaluation.md), off without one (PRIMAL's test acts on the argmax, which bfloat16's rounding moves).
    ``score``: under a shield, 'all' (the network scores every agent at every configuration) or 'contested' (only
    the agents its order can move: another agent in view, or a first choice the shortest-path order and the guide
    path leave open; ``planning.shielded.DistanceGuided``); a network with prediction maps scores all."""

    policy: str = "model"
    dim: int = 2
    checkpoint: str | None = None
    pred_step: int = 0
    heuristic: bool | None = None
    view: int | None = None
    sample: bool | None = None
    temperature: float = 1.0
    bf16: bool | None = None
    device: str = "cpu"
    shield: str | None = None
    lacam_nodes: int | None = None
    time_limit: float | None = None
    lacam_refine: int | None = None
    lacam_samples: int | None = None
    refine_time_limit: float | None = None
    lacam_restart: int | None = None
    progress_rule: str | None = None
    guide_margin: int | None = None
    score: str | None = None

    @property
    def budget(self) -> SearchBudget:
        """The LaCAM search's budget: the default node budget where neither bound is given (growing with the step
        limit: ``SearchBudget.grows``), none where only the time limit is."""
        if self.time_limit is None:
            return SearchBudget(grows=True) if self.lacam_nodes is None else SearchBudget(self.lacam_nodes)
        return SearchBudget(self.lacam_nodes, self.time_limit)

    def _shield(self) -> str:
        """The shield given, or the default one for the policy: none for shortest-path steps, else LaCAM."""
        return self.shield or ("none" if self.policy == "shortest-path" else DEFAULT_SHIELD)

    def resolved(self) -> Inference:
        """The options checked together and every default filled in, or a one-line error naming the option."""
        problem = self._problem()
        if problem is not None:
            raise EvaluationError(problem)
        model = self.policy == "model"
        shield = self._shield()
        sample = model and (shield != "none" if self.sample is None else self.sample)
        if self.temperature != 1.0 and not sample:
            raise EvaluationError(f"--temperature {self.temperature:g} scales sampled preferences; drop --greedy "
                                  "(greedy ranks have no temperature)")
        heuristic = model and (self.dim == 2 and self.checkpoint is None if self.heuristic is None else self.heuristic)
        refine = (LACAM_REFINE if self.lacam_refine is None else self.lacam_refine) if shield == "lacam" else 0
        samples = (1 if self.lacam_samples is None else self.lacam_samples) if shield == "lacam" else 1
        restart = LACAM_RESTART_NODES if self.lacam_restart is None else self.lacam_restart
        restart = restart if shield == "lacam" else 0
        guide = (GUIDE_MARGIN if self.guide_margin is None else self.guide_margin) if shield != "none" else -1
        bf16 = bool(self.bf16)
        if self.bf16 is None and model and shield != "none":  # torch is imported only for a network
            from primalctl.models.policy import native_bf16

            bf16 = native_bf16(self.device)
        score = (DEFAULT_SCORE if self.score is None else self.score) if model and shield != "none" else None
        return replace(self, shield=shield, sample=sample, heuristic=heuristic, lacam_refine=refine, bf16=bf16,
                       lacam_samples=samples, lacam_restart=restart, guide_margin=guide, score=score,
                       checkpoint=None if self.checkpoint is None else str(self.checkpoint))

    def _problem(self) -> str | None:
        from primalctl.planning.shield import SHIELDS

        if self.policy not in POLICIES:
            return f"--policy {self.policy!r} is not one of {', '.join(POLICIES)}"
        if self.pred_step < 0:
            return f"--pred-step {self.pred_step} must be 0 (PRIMAL) or more (PRIMALc)"
        model = self.policy == "model"
        for flag, given in (("--checkpoint", self.checkpoint is not None), ("--heuristic", self.heuristic),
                            ("--sample", self.sample), ("--temperature", self.temperature != 1.0),
                            ("--bf16", self.bf16), ("--view", self.view is not None),
                            ("--score", self.score is not None)):
            if not model and given:
                return f"{flag} is for --policy model, not {self.policy}"
        if self.view is not None and self.checkpoint is not None:
            return ("--view picks a shipped model; a --checkpoint observes the view it was trained with: drop one "
                     "of them")
        if self.view is not None and not (self.view >= 3 and self.view % 2 == 1):
            return f"--view {self.view} must be an odd side of at least 3 (the agent at its centre)"
        if not self.temperature > 0:
            return f"--temperature {self.temperature} must be above 0 (1: the policy's own probabilities)"
        if self.shield is not None and self.shield not in SHIELDS:
            return f"--shield {self.shield!r} is not one of {', '.join(SHIELDS)}"
        if self.policy == "shortest-path" and self.shield is not None:
            return ("--policy shortest-path acts without a shield; --policy pibt is the same preferences under the "
                     "shield")
        if self.policy == "pibt" and self.shield == "none":
            return ("--policy pibt is shortest-path preferences under the shield; without one it is --policy "
                     "shortest-path")
        return self._shield_options_problem() or self._budget_problem(self._shield())

    def _shield_options_problem(self) -> str | None:
        if self.score is not None and self.score not in SCORES:
            return f"--score {self.score!r} is not one of {', '.join(SCORES)}"
        if self.score is not None and self._shield() == "none":
            return "--score picks the agents a shield's network scores; there is no shield here (drop --score)"
        if self.guide_margin is not None and self._shield() == "none":
            return "--guide-margin sets the guide paths of a shield's preferences; there is no shield here"
        if self.guide_margin is not None and self.guide_margin < -1:
            return (f"--guide-margin {self.guide_margin} must be -1 (no guide paths) or a number of steps (default "
                    f"{GUIDE_MARGIN})")
        return None

    def _budget_problem(self, shield: str) -> str | None:
        what = {"--lacam-nodes": "sets the budget", "--time-limit": "sets the budget",
                "--lacam-refine": "refines the plans", "--lacam-samples": "sets the configuration generation",
                "--refine-time-limit": "bounds the refinement", "--lacam-restart": "restarts the search",
                "--progress-rule": "is a rule"}
        for flag, value in (("--lacam-nodes", self.lacam_nodes), ("--time-limit", self.time_limit),
                            ("--lacam-refine", self.lacam_refine), ("--lacam-samples", self.lacam_samples),
                            ("--refine-time-limit", self.refine_time_limit),
                            ("--lacam-restart", self.lacam_restart), ("--progress-rule", self.progress_rule)):
            if value is not None and shield != "lacam":
                return f"{flag} {what[flag]} of --shield lacam; add --shield lacam"
        if self.progress_rule is not None and self.progress_rule not in rule_names():
            return (f"--progress-rule {self.progress_rule!r} is not one of {', '.join(rule_names())} "
                     "(primalctl/planning/rules/)")
        if self.lacam_nodes is not None and self.lacam_nodes < 1:
            return f"--lacam-nodes {self.lacam_nodes} must be at least 1 (default {LACAM_NODES})"
        if self.time_limit is not None and not 0 < self.time_limit < math.inf:
            return (f"--time-limit {self.time_limit:g} must be a number of seconds above 0 (leave it out: "
                     "--lacam-nodes alone bounds the search)")
        if self.lacam_refine is not None and not 0 <= self.lacam_refine <= MAX_REFINE:
            return (f"--lacam-refine {self.lacam_refine} must be between 0 (off) and {MAX_REFINE:,} rounds "
                     f"(default {LACAM_REFINE})")
        if self.refine_time_limit is not None and not 0 < self.refine_time_limit < math.inf:
            return (f"--refine-time-limit {self.refine_time_limit:g} must be a number of seconds above 0 (leave it "
                    "out: --lacam-refine's rounds alone bound the refinement)")
        if self.refine_time_limit is not None and self.lacam_refine == 0:
            return "--refine-time-limit bounds the refinement, which --lacam-refine 0 turns off: drop one of them"
        if self.lacam_restart is not None and self.lacam_restart < 0:
            return (f"--lacam-restart {self.lacam_restart} must be 0 (no restarts) or a number of configurations "
                    f"(default {LACAM_RESTART_NODES})")
        if self.lacam_samples is not None and not 1 <= self.lacam_samples <= MAX_SAMPLES:
            return f"--lacam-samples {self.lacam_samples} must be between 1 and {MAX_SAMPLES} PIBT runs (default 1)"
        return None

    def __call__(self):
        """The policy (``evaluation.policy.build_policy``), built in whichever process calls it."""
        from primalctl.evaluation.policy import build_policy

        return build_policy(self)

    def fingerprint(self) -> dict:
        """What decides this inference's actions: its options, the search budget as it binds, and for a model the
        checkpoint's (or the shipped model's) content hash (``journal``: a resumed evaluation must be the same)."""
        from primalctl.evaluation.journal import file_digest
        from primalctl.shipped import shipped_model_path

        options = dataclasses.asdict(self)
        budget = self.budget
        options["lacam_nodes"], options["time_limit"] = budget.nodes, budget.seconds
        if budget.grows:  # the default budget per NODES_STEPS steps of the step limit
            options["lacam_nodes_steps"] = NODES_STEPS
        if options["lacam_samples"] in (None, 1):  # one PIBT run, as before the option: older journals resume
            del options["lacam_samples"]
        if options["refine_time_limit"] is None:
            del options["refine_time_limit"]
        if options["guide_margin"] in (None, -1):  # no guide paths, as before the option: older journals resume
            del options["guide_margin"]
        if options["score"] in (None, "all"):  # every agent scored, as before the option: older journals resume
            del options["score"]
        if options["lacam_restart"] in (None, 0):  # one search, as before the option: older journals resume
            del options["lacam_restart"]
        if self.policy == "model":
            path = Path(self.checkpoint) if self.checkpoint is not None else shipped_model_path(
                self.dim, self.pred_step, bool(self.heuristic), self.view)
            options["checkpoint"] = file_digest(path) if path.is_file() else str(path)
        return {"inference": options}


def options_from_yaml(path: str | Path) -> dict:
    """The options a YAML file of eval's inference sets (its keys are ``Inference``'s fields), checked as training's
    config is: an unknown key or a wrong type is a one-line error naming the file and the key. Only the keys the
    file holds: the others keep eval's defaults, and a flag given on the command line overrides any of them."""
    data = read_yaml(path)
    try:
        load_config(Inference, data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    return data


def write_yaml(inference: Inference, path: Path) -> Path:
    """``inference`` (resolved: every option explicit) as the YAML ``options_from_yaml`` reads."""
    import yaml

    path.write_text("# eval's inference for these results: primalctl eval --config THIS_FILE reruns it\n"
                    + yaml.safe_dump(to_dict(inference), sort_keys=False))
    return path
