"""Episodes over worker processes give the same results, in the same order, as one process."""

import os

import numpy as np

from primalctl.evaluation.cells import generated_cell
from primalctl.evaluation.inference import Inference
from primalctl.evaluation.pipeline import EvalSpec, evaluate


def test_two_workers_equal_one():
    cells = [generated_cell(2, 10, 0.2, 6, 3, seed=2), generated_cell(2, 12, 0.1, 8, 2, seed=2)]
    factory = Inference(policy="shortest-path").resolved()
    runs = [evaluate(EvalSpec(factory, "shortest-path", cells, workers=w, keep_paths=-1)) for w in (1, 2)]
    assert runs[0].rows()[0].keys() == runs[1].rows()[0].keys()
    for a, b in zip(runs[0].rows(), runs[1].rows(), strict=True):
        assert {k: v for k, v in a.items() if "time" not in k} == {k: v for k, v in b.items() if "time" not in k}
    for ra, rb in zip(runs[0].records, runs[1].records, strict=True):
        np.testing.assert_array_equal(ra.paths, rb.paths)
        np.testing.assert_array_equal(ra.world.starts, rb.world.starts)


def test_workers_share_the_cores_for_the_network_threads(monkeypatch):
    from primalctl.evaluation.parallel import share_cores, worker_threads

    assert worker_threads(2, cores=2) == 1 and worker_threads(2, cores=16) == 8 and worker_threads(4, cores=2) == 1
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    share_cores(3)
    assert os.environ["OMP_NUM_THREADS"] == "3"
    monkeypatch.setenv("OMP_NUM_THREADS", "5")  # the user's own setting wins
    share_cores(1)
    assert os.environ["OMP_NUM_THREADS"] == "5"


def test_two_workers_equal_one_with_a_sampled_model():
    cells = [generated_cell(2, 10, 0.2, 6, 3, seed=2)]
    factory = Inference(heuristic=False, sample=True, temperature=2.0, lacam_refine=0).resolved()
    runs = [evaluate(EvalSpec(factory, "model", cells, workers=w, keep_paths=-1)) for w in (1, 2)]
    for ra, rb in zip(runs[0].records, runs[1].records, strict=True):
        np.testing.assert_array_equal(ra.paths, rb.paths)
