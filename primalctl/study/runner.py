"""Running the communication study: every arm's training (``primalctl train --steps``, resumed from its
checkpoint after a kill), then every arm's evaluation on each cell under each protocol (``primalctl eval``, which
resumes a killed cell itself). Each finished stage leaves a marker, so a rerun does only what is missing."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import yaml

from primalctl.config import to_dict
from primalctl.errors import PrimalError
from primalctl.study.config import Arm, StudyConfig, StudyDim, arm_config, arms, canonical, in_sweep, parse_cell


class StudyError(PrimalError):
    """The study cannot go on: an inconsistent folder, or a run that failed."""


STUDY_FILE = "study.yaml"
TIMES_FILE = "times.csv"  # in OUT/logs: job, wall seconds (one thread), exit status


def _primalctl() -> list[str]:
    exe = Path(sys.executable).with_name("primalctl")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "primalctl.cli"]


EVALUATION_KEYS = ("cells", "shields", "episodes", "eval_seed", "evaluate_sweep")  # may change between reruns


def _training_part(config: dict) -> dict:
    """The config without what only the evaluation reads: two studies that agree here train the same runs."""
    kept = {k: v for k, v in config.items() if k not in EVALUATION_KEYS}
    kept["dims"] = [{k: v for k, v in d.items() if k not in EVALUATION_KEYS} for d in config["dims"]]
    return kept


def claim_folder(out: Path, study: StudyConfig) -> None:
    """Write the study's canonical config into ``out``; refuse a folder whose runs another configuration trained
    (evaluation cells, shields, episodes and seed may change: a rerun evaluates what is missing)."""
    path = out / STUDY_FILE
    if path.exists():
        if _training_part(yaml.safe_load(path.read_text())) != _training_part(_plain(canonical(study))):
            raise StudyError(f"{out} holds a study trained with another configuration ({path}); rerun with that "
                             "config (its evaluation may differ) or give another --out")
    out.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(yaml.safe_dump(_plain(canonical(study)), sort_keys=True))
    os.replace(tmp, path)


def _plain(data):
    """Tuples as lists, as YAML gives them back."""
    if isinstance(data, dict):
        return {k: _plain(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [_plain(v) for v in data]
    return data


@dataclass(frozen=True)
class Job:
    """One subprocess of the study and the marker it leaves when it has finished."""

    name: str
    argv: list[str]
    done: Path
    log: Path


def _part(study: StudyConfig, dim: int) -> StudyDim:
    return next(p for p in study.dims if p.dim == dim)


def train_job(out: Path, study: StudyConfig, arm: Arm) -> Job:
    run = out / "runs" / arm.name
    steps = str(_part(study, arm.dim).steps)
    if (run / "checkpoint.pt").exists():
        argv = [*_primalctl(), "train", "--resume", str(run), "--steps", steps, "--device", "cpu"]
    else:
        cfg_file = out / "configs" / f"{arm.name}.yaml"
        cfg_file.parent.mkdir(parents=True, exist_ok=True)
        cfg_file.write_text(yaml.safe_dump(_plain(to_dict(arm_config(_part(study, arm.dim), arm))), sort_keys=False))
        if run.exists():  # killed before its first checkpoint: nothing in it to keep
            shutil.rmtree(run)
        argv = [*_primalctl(), "train", "--config", str(cfg_file), "--out", str(run), "--steps", steps,
                "--device", "cpu"]
    return Job(f"train {arm.name}", argv, run / "done", out / "logs" / f"train-{arm.name}.log")


def eval_dir(out: Path, arm: Arm, shield: str, cell: str) -> Path:
    side, density, agents = parse_cell(cell)
    return out / "eval" / arm.name / f"{shield}-{side}-{density:g}-{agents}"


def eval_job(out: Path, study: StudyConfig, arm: Arm, shield: str, cell: str) -> Job:
    side, density, agents = parse_cell(cell)
    target = eval_dir(out, arm, shield, cell)
    argv = [*_primalctl(), "eval", "--checkpoint", str(out / "runs" / arm.name / "checkpoint.pt"),
            "--size", str(side), "--density", str(density), "--agents", str(agents),
            "--episodes", str(study.episodes), "--seed", str(study.eval_seed), "--shield", shield,
            "--device", "cpu", "--out", str(target)]
    if shield == "lacam":
        argv += ["--lacam-refine", "0"]  # success only: LaCAM's first plans
    return Job(f"eval {arm.name} {shield} {cell}", argv, target / "results.json", out / "logs" / f"eval-{arm.name}.log")


def run_job(job: Job) -> None:
    """Run ``job`` unless its marker exists; a training run's marker is written once it has finished."""
    if job.done.exists():
        return
    job.log.parent.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    t0 = time.perf_counter()
    with open(job.log, "a") as log:
        rc = subprocess.run(job.argv, stdout=log, stderr=subprocess.STDOUT, env=env).returncode
    with open(job.log.parent / TIMES_FILE, "a") as fh:  # wall seconds of one thread, killed runs' share lost
        fh.write(f"{job.name},{time.perf_counter() - t0:.1f},{rc}\n")
    if rc != 0:
        raise StudyError(f"{job.name} failed (exit {rc}); see {job.log}, then rerun the study to resume")
    if job.name.startswith("train "):
        tmp = job.done.with_suffix(".tmp")
        tmp.write_text(json.dumps({"argv": job.argv}))
        os.replace(tmp, job.done)


def run_study(out: Path, study: StudyConfig, jobs: int = 1, on_done: Callable[[str], None] = print) -> None:
    """Train every arm, then evaluate each, ``jobs`` subprocesses at a time (one thread each)."""
    claim_folder(out, study)
    run_jobs([train_job(out, study, a) for a in training_order(study)], jobs, on_done)
    run_jobs(eval_jobs(out, study), jobs, on_done)


def eval_jobs(out: Path, study: StudyConfig) -> list[Job]:
    """Every evaluation of ``study``: each evaluated arm on each cell of its dimension under each shield."""
    return [eval_job(out, study, a, s, c) for a in evaluated(study) for s in study.shields
            for c in _part(study, a.dim).cells]


def run_jobs(todo: list[Job], at_once: int, on_done: Callable[[str], None]) -> None:
    """The jobs of ``todo`` not finished yet, ``at_once`` subprocesses at a time."""
    pending = [j for j in todo if not j.done.exists()]
    with ThreadPoolExecutor(max_workers=at_once) as pool:
        for job, _ in zip(pending, pool.map(run_job, pending), strict=True):
            on_done(f"done: {job.name}")


def finished_part(out: Path, study: StudyConfig) -> StudyConfig:
    """The part of ``study`` whose training has finished in ``out``, as a study of its own: the longest prefix of its
    seeds for which every arm at the recipe's learning rate has trained, in each dimension that has finished its
    first seed (the others left out), and the learning-rate sweep only where all of it has. What a report of a study
    still running in legs can answer (``training_order`` finishes whole seeds first)."""
    done = {a.name for a in arms(study) if (out / "runs" / a.name / "done").exists()}

    def complete(dim: int, seed: int) -> bool:
        return all(a.name in done for a in arms(study) if a.dim == dim and a.seed == seed and not in_sweep(study, a))

    dims = tuple(p for p in study.dims if complete(p.dim, study.seeds[0]))
    if not dims:
        raise StudyError(f"{out}: no dimension has finished training its first seed ({study.seeds[0]}) yet; rerun "
                         "the study to train on, and report once it has")
    seeds = []
    for seed in study.seeds:
        if not all(complete(p.dim, seed) for p in dims):
            break
        seeds.append(seed)
    sweep_done = set(study.sweep_seeds) <= set(seeds) and all(
        a.name in done for a in arms(study) if a.dim in {p.dim for p in dims} and in_sweep(study, a))
    return replace(study, dims=dims, seeds=tuple(seeds), lrs=study.lrs if sweep_done else ())


def report_finished(out: Path, study: StudyConfig, jobs: int = 1,
                    on_done: Callable[[str], None] = print) -> tuple[StudyConfig, int]:
    """Evaluate the arms of the study's finished part (``finished_part``) and return that part and the number of
    training runs it holds; training goes on untouched (a study still training may run beside it)."""
    claim_folder(out, study)
    part = finished_part(out, study)
    run_jobs(eval_jobs(out, part), jobs, on_done)
    return part, len(arms(part))


def training_order(study: StudyConfig) -> list[Arm]:
    """The arms in the order they train: seed by seed (every dimension, pred_step and prediction mode at the
    recipe's learning rate under the first seed, then under the second, ...), the learning-rate sweep last, so that
    a study stopped part-way, as one that runs in legs is, holds whole seeds of the comparison rather than every
    seed of a few arms."""
    seed_rank = {s: k for k, s in enumerate(study.seeds)}
    main = [a for a in arms(study) if not in_sweep(study, a)]
    sweep = [a for a in arms(study) if in_sweep(study, a)]
    return sorted(main, key=lambda a: seed_rank[a.seed]) + sweep  # stable: dims and pred_steps keep their order


def evaluated(study: StudyConfig) -> list[Arm]:
    """The arms evaluated: all of them with ``evaluate_sweep``, else those at their recipe's learning rate (the
    sweep answers claim 3 from the training curves)."""
    return [a for a in arms(study) if study.evaluate_sweep or not in_sweep(study, a)]
