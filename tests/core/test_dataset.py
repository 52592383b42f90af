"""The HDF5 dataset: schema attributes, round trip, compression, atomic writes."""

import h5py
import numpy as np
import pytest

from primalctl.core.dataset import SCHEMA, SCHEMA_VERSION, Dataset, DatasetWriter
from primalctl.core.generators import random_world
from primalctl.errors import DatasetError


def test_round_trip_and_schema(tmp_path):
    path = tmp_path / "d.h5"
    w = random_world(np.random.default_rng(0), 2, 16, 0.2, 5, name="w0")
    with DatasetWriter(path) as wr:
        wr.add_run({"config": {"a": 1}, "seed": 3})
        assert wr.add_world(w, {"seed": [3, 0]}) == 0
    with Dataset(path) as ds:
        assert ds.attrs["schema"] == SCHEMA and ds.attrs["schema_version"] == SCHEMA_VERSION
        r = ds.record(0)
        np.testing.assert_array_equal(r.world.obstacles, w.obstacles)
        np.testing.assert_array_equal(r.world.goals, w.goals)
        assert r.attrs["seed"] == [3, 0] and r.attrs["name"] == "w0" and r.attrs["shape"] == [16, 16]
        assert ds.runs() == [{"config": {"a": 1}, "seed": 3}]
    with h5py.File(path) as f:
        obs = f["worlds/0000000/obstacles"]
        assert obs.compression == "gzip" and obs.chunks is not None


def test_failed_write_leaves_the_original_untouched(tmp_path):
    path = tmp_path / "d.h5"
    w = random_world(np.random.default_rng(0), 2, 8, 0.1, 2)
    with DatasetWriter(path) as wr:
        wr.add_world(w, {})
    before = path.read_bytes()
    with pytest.raises(RuntimeError), DatasetWriter(path) as wr:
        wr.add_world(w, {})
        raise RuntimeError("killed")
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["d.h5"]


def test_missing_world_index_and_missing_file(tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        Dataset(tmp_path / "none.h5")
    path = tmp_path / "d.h5"
    with DatasetWriter(path) as wr:
        wr.add_world(random_world(np.random.default_rng(0), 2, 8, 0.1, 2), {})
    with Dataset(path) as ds, pytest.raises(DatasetError, match=r"world 5 is not in .* which holds 1 worlds"):
        ds.record(5)


def test_not_hdf5(tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_text("hello")
    with pytest.raises(DatasetError, match="cannot be opened as HDF5"):
        Dataset(bad)
