"""Fly small episodes through the real cosysairsim client against the loopback stand-in server."""

import json
import socket
import time

import numpy as np
import pytest

pytest.importorskip("cosysairsim")

from primalctl.airsim import FlightError, GridFrame, SimulatorUnreachable, export_airsim  # noqa: E402
from primalctl.airsim.fly import fly  # noqa: E402
from tests.airsim.fake_airsim import FakeAirSim  # noqa: E402
from tests.airsim.scenes import lanes_3d  # noqa: E402

NAMES = ["Drone1", "Drone2", "Drone3"]


@pytest.fixture
def exported(tmp_path):
    world, paths = lanes_3d()
    result = export_airsim(world, paths, tmp_path / "out", velocity=20.0)  # 0.1 s steps
    settings = json.loads((tmp_path / "out" / "settings.json").read_text())
    return result, paths, settings


def _moves_by_step(sim, plan):
    """Each recorded moveToPosition with its plan step (a drone's k-th move is its k-th moving step)."""
    steps = {d.name: [t for t in range(plan.num_steps) if d.moves_at(t)] for d in plan.drones}
    seen = dict.fromkeys(steps, 0)
    out = []
    for call in sim.named("moveToPosition"):
        name = call.args[-1]
        out.append((steps[name][seen[name]], name, call))
        seen[name] += 1
    return out


def test_flies_a_3d_episode_in_lock_step_in_vehicle_local_frames(exported):
    result, paths, settings = exported
    plan = result.plan
    events = []
    with FakeAirSim(NAMES) as sim:
        flown = fly(plan, "127.0.0.1", sim.port, step_timeout=3.0, progress=events.append)
    assert (
        flown.steps == 3 and flown.moves == 3 + 2 + 3 + 3
    )  # the climb, then every cell change (Drone2 waits at step 1)

    # every drone was put under API control and armed before any takeoff, and all took off
    methods = sim.methods()
    first_takeoff = methods.index("takeoff")
    assert {c.args[1] for c in sim.named("enableApiControl") if c.seq < first_takeoff and c.args[0]} == set(
        NAMES
    )
    assert {c.args[1] for c in sim.named("armDisarm") if c.seq < first_takeoff and c.args[0]} == set(NAMES)
    assert sorted(c.args[1] for c in sim.named("takeoff")) == NAMES

    moves = _moves_by_step(sim, plan)
    assert {name for _, name, _ in moves} == set(NAMES)
    spawns = {name: np.array([v["X"], v["Y"], v["Z"]]) for name, v in settings["Vehicles"].items()}
    frame = GridFrame(3)
    for step, name, call in moves:
        x, y, z, velocity = call.args[:4]
        assert all(type(v) is float for v in (x, y, z, velocity))
        n = NAMES.index(name)
        # local = world - spawn, with the spawn the simulator read from settings.json
        assert np.allclose([x, y, z], frame.to_ned(paths[step, n]) - spawns[name])
        assert velocity == 20.0

    # lock-step: all step-t moves are sent together, before any step-(t+1) move
    for t in range(plan.num_steps - 1):
        now = [c.seq for s, _, c in moves if s == t]
        later = [c.seq for s, _, c in moves if s == t + 1]
        assert max(now) < min(later)
        assert max(now) - min(now) == len(now) - 1  # no other call in between: sent at once

    # the waiting drone got no move at step 1 (it holds), and no two drones share a cell at any step
    assert not [1 for s, name, _ in moves if s == 1 and name == "Drone2"]
    held = {}
    for t in range(plan.num_steps):
        for s, name, call in moves:
            if s == t:
                held[name] = frame.to_cell(np.array(call.args[:3]) + spawns[name])
        cells = {tuple(c) for c in held.values()}
        assert len(cells) == len(NAMES), f"two drones sent to one cell at step {t}"

    # landing at the end, then control released; nothing moves after the first land
    first_land = methods.index("land")
    assert "moveToPosition" not in methods[first_land:]
    assert sorted(c.args[1] for c in sim.named("land")) == NAMES
    released = {c.args[1] for c in sim.named("enableApiControl") if c.seq > first_land and not c.args[0]}
    assert released == set(NAMES)
    assert all(v.position[2] == 0.0 for v in sim.vehicles.values())
    assert [e.phase for e in events][0] == "takeoff" and events[-1].phase == "done"


def test_a_drone_that_never_arrives_is_named_after_the_others_land(exported):
    result, _, _ = exported
    with FakeAirSim(NAMES, stuck="Drone2") as sim:
        with pytest.raises(FlightError) as err:
            fly(result.plan, "127.0.0.1", sim.port, step_timeout=3.0)
    message = str(err.value)
    # Drone2's start cell is at takeoff height and it waits at step 1: its first real move is at step 2
    assert message.startswith(
        "Drone2 failed while flying to its next cell (step 2: it is 2.00 m from its waypoint"
    )
    assert "landed 3 of 3 drones" in message and "\n" not in message
    assert sorted(c.args[1] for c in sim.named("land")) == NAMES


def test_a_move_that_times_out_names_the_drone_and_step(exported):
    result, _, _ = exported
    with FakeAirSim(NAMES, silent="Drone3") as sim:
        start = time.monotonic()
        with pytest.raises(FlightError, match=r"^Drone3 failed while climbing .*Request timed out"):
            fly(result.plan, "127.0.0.1", sim.port, step_timeout=2.0)
    assert time.monotonic() - start < 10.0
    assert {c.args[1] for c in sim.named("land")} == set(NAMES)


def test_simulator_not_reachable_is_one_line_within_seconds(exported):
    result, _, _ = exported
    with socket.socket() as s:  # a loopback port with nobody listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    start = time.monotonic()
    with pytest.raises(SimulatorUnreachable) as err:
        fly(result.plan, "127.0.0.1", port, connect_timeout=2.0)
    assert time.monotonic() - start < 5.0
    assert f"no AirSim simulator answered at 127.0.0.1:{port}" in str(err.value)
    assert "\n" not in str(err.value)


def test_missing_vehicles_in_the_simulator_point_to_settings_json(exported):
    result, _, _ = exported
    with FakeAirSim(["Drone1"]) as sim:
        with pytest.raises(FlightError, match=r"^Drone2 failed while enabling API control .*settings\.json"):
            fly(result.plan, "127.0.0.1", sim.port)


def test_live_progress_view_follows_the_flight(exported):
    import io

    from rich.console import Console

    from primalctl.airsim.progress import live_progress

    result, _, _ = exported
    out = io.StringIO()
    with FakeAirSim(NAMES) as sim:
        with live_progress(result.plan, Console(file=out, width=100, force_terminal=False)) as on_event:
            fly(result.plan, "127.0.0.1", sim.port, step_timeout=3.0, progress=on_event)
    assert "4/4" in out.getvalue() and "landed" in out.getvalue()
