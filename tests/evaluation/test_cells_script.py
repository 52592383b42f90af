"""benchmarks/suite/cells.sh: one eval per cell, skipping finished cells and cells another run has claimed."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).parents[2] / "benchmarks" / "suite" / "cells.sh"


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_runs_each_open_cell_once_and_leaves_claimed_and_finished_ones(tmp_path):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "primalctl"  # stands in for `primalctl eval`: records its call, writes results.json
    fake.write_text('#!/usr/bin/env bash\nwhile [ $# -gt 0 ]; do [ "$1" = --out ] && out=$2; shift; done\n'
                    'mkdir -p "$out"; echo "[]" > "$out/results.json"; echo "$out" >> "$CALLS"\n')
    fake.chmod(0o755)
    out = tmp_path / "grid"
    (out / "s20-d0.0-n8").mkdir(parents=True)
    (out / "s20-d0.0-n8" / "results.json").write_text("[]")  # finished earlier
    (out / "s40-d0.0-n4.running").mkdir()  # claimed by another cells.sh
    calls = tmp_path / "calls"
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "CALLS": str(calls)}
    subprocess.run(["bash", str(SCRIPT), str(out), "20 40", "0.0", "4 8"], env=env, check=True, capture_output=True)
    ran = sorted(Path(line).name for line in calls.read_text().split())
    assert ran == ["s20-d0.0-n4", "s40-d0.0-n8"]
    assert sorted(p.name for p in out.iterdir()) == ["s20-d0.0-n4", "s20-d0.0-n8", "s40-d0.0-n4.running",
                                                     "s40-d0.0-n8"]  # its own claims are released
