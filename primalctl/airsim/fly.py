"""Fly a FlightPlan in a running AirSim / Cosys-AirSim simulator, in lock-step.

Every drone gets API control and is armed; all take off together and climb to their start cells. Then, per
timestep, every drone that changes cell is sent its next vehicle-local waypoint at once, and the step ends
when all have arrived (checked against the reported position) and at least one step duration has passed, so
waiting drones keep waiting. At the end (or on any failure) every drone lands and API control is released;
a failure is raised after that, naming the drone and the step.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from primalctl.airsim.client import ClientFactory, close_client, make_client, one_line, probe, reachable
from primalctl.airsim.errors import FlightError
from primalctl.airsim.plan import DronePlan, FlightPlan

CONTROL_TIMEOUT = 120.0  # seconds for takeoff and landing requests
TAKEOFF_HEIGHT = 3.0  # metres SimpleFlight climbs on takeoff


@dataclass(frozen=True)
class FlightEvent:
    """What the flight is doing, for a progress view: phase is takeoff, step, land or done."""

    phase: str
    step: int
    num_steps: int
    moving: tuple[str, ...] = ()


@dataclass(frozen=True)
class FlightResult:
    steps: int  # timesteps flown after the climb to the starts
    moves: int  # moveToPosition requests sent
    seconds: float


class _Failure(Exception):
    def __init__(self, drone: str, step: int, what: str, reason: str) -> None:
        super().__init__(reason)
        self.drone, self.step, self.what, self.reason = drone, step, what, reason


def default_step_timeout(plan: FlightPlan) -> float:
    return 3.0 * plan.step_duration + 10.0


def fly(
    plan: FlightPlan,
    host: str = "127.0.0.1",
    port: int = 41451,
    *,
    step_timeout: float | None = None,
    connect_timeout: float = 3.0,
    tolerance: float | None = None,
    progress: Callable[[FlightEvent], None] | None = None,
    client_factory: ClientFactory | None = None,
) -> FlightResult:
    """Fly ``plan``; raise SimulatorUnreachable, ClientNotInstalled or FlightError with one-line messages."""
    factory = client_factory or make_client
    probe(host, port, connect_timeout, factory)
    timeout = float(step_timeout or default_step_timeout(plan))
    clients = _Clients(
        factory(host, port, timeout),
        factory(host, port, climb_timeout(plan, timeout)),
        factory(host, port, CONTROL_TIMEOUT),
    )
    flight = _Flight(
        plan, clients, timeout, tolerance if tolerance is not None else 0.4 * plan.frame.cell_size, progress
    )
    try:
        return flight.run()
    except _Failure as failure:
        landed = flight.land_all()
        raise FlightError(
            _describe(failure, plan, landed, reachable(host, port, connect_timeout, factory))
        ) from None
    except BaseException:
        flight.land_all()
        raise
    finally:
        for client in (clients.mover, clients.climber, clients.control):
            close_client(client)


@dataclass(frozen=True)
class _Clients:
    """One connection per timeout: lock-step moves, the climb to the starts, takeoff and landing."""

    mover: Any
    climber: Any
    control: Any


def climb_timeout(plan: FlightPlan, step_timeout: float) -> float:
    """The climb from takeoff height (about 3 m) to the start cells may be far longer than one step."""
    highest = max((abs(float(d.local[0, 2])) for d in plan.drones), default=0.0)
    return step_timeout + (highest + TAKEOFF_HEIGHT) / plan.velocity


def _describe(failure: _Failure, plan: FlightPlan, landed: list[str], connected: bool) -> str:
    where = f"{failure.drone} at step {failure.step} of {plan.num_steps - 1}"
    if not connected:
        return (
            f"lost the connection to the simulator while {failure.what} ({where}: {failure.reason}); "
            "the drones could not be landed; restart the simulator and fly again"
        )
    others = f"landed {len(landed)} of {len(plan.drones)} drones"
    if failure.step < 0:
        return (
            f"{failure.drone} failed while {failure.what} ({failure.reason}); {others}; copy the exported "
            "settings.json into place and restart the simulator"
        )
    return (
        f"{failure.drone} failed while {failure.what} (step {failure.step}: {failure.reason}); {others}; "
        "check the scene for obstacles at that cell or raise --step-timeout"
    )


class _Flight:
    def __init__(
        self,
        plan: FlightPlan,
        clients: _Clients,
        timeout: float,
        tolerance: float,
        progress: Callable[[FlightEvent], None] | None,
    ) -> None:
        self.plan, self.clients = plan, clients
        self.mover, self.control = clients.mover, clients.control
        self.timeout, self.tolerance = timeout, tolerance
        self.progress = progress or (lambda event: None)
        self.moves = 0

    def emit(self, phase: str, step: int = -1, moving: tuple[str, ...] = ()) -> None:
        self.progress(FlightEvent(phase, step, self.plan.num_steps, moving))

    def run(self) -> FlightResult:
        start = time.monotonic()
        self.prepare()
        for t in range(self.plan.num_steps):
            self.step(t)
        landed = self.land_all()
        if len(landed) < len(self.plan.drones):
            missing = [d.name for d in self.plan.drones if d.name not in landed]
            raise FlightError(
                f"the flight ended but {', '.join(missing)} did not confirm landing; check the simulator"
            )
        self.emit("done", self.plan.num_steps - 1)
        return FlightResult(self.plan.num_steps - 1, self.moves, time.monotonic() - start)

    def prepare(self) -> None:
        for d in self.plan.drones:
            self.call(d, -1, "enabling API control", lambda n=d.name: self.control.enableApiControl(True, n))
            self.call(d, -1, "arming", lambda n=d.name: self.control.armDisarm(True, n))
        self.emit("takeoff")
        futures = [(d, self.control.takeoffAsync(vehicle_name=d.name)) for d in self.plan.drones]
        for d, future in futures:
            self.call(d, -1, "taking off", future.get)

    def step(self, t: int) -> None:
        """Send every moving drone its step-t waypoint, then wait for all of them and the step duration."""
        begin = time.monotonic()
        moving = [d for d in self.plan.drones if d.moves_at(t)]
        client = self.clients.climber if t == 0 else self.mover  # the climb to the starts may take long
        futures = [(d, self.send(client, d, t)) for d in moving]
        what = "climbing to its start cell" if t == 0 else "flying to its next cell"
        for d, future in futures:
            if self.call(d, t, what, future.get) is False:
                raise _Failure(d.name, t, what, "the simulator cancelled or timed out the move")
        for d in moving:
            self.check_arrival(d, t, what)
        self.emit("step", t, tuple(d.name for d in moving))
        rest = self.plan.step_duration - (time.monotonic() - begin)
        if t > 0 and rest > 0:
            time.sleep(rest)

    def send(self, client: Any, d: DronePlan, t: int) -> Any:
        x, y, z = (float(v) for v in d.local[t])
        limit = climb_timeout(self.plan, self.timeout) if t == 0 else self.timeout
        self.moves += 1
        return client.moveToPositionAsync(
            x, y, z, float(self.plan.velocity), timeout_sec=float(limit), vehicle_name=d.name
        )

    def check_arrival(self, d: DronePlan, t: int, what: str) -> None:
        state = self.call(d, t, what, lambda: self.mover.getMultirotorState(vehicle_name=d.name))
        p = state.kinematics_estimated.position
        miss = float(np.linalg.norm(np.array([p.x_val, p.y_val, p.z_val], dtype=float) - d.local[t]))
        if not miss <= self.tolerance:
            raise _Failure(
                d.name, t, what, f"it is {miss:.2f} m from its waypoint, tolerance {self.tolerance:g} m"
            )

    def call(self, d: DronePlan, t: int, what: str, request: Callable[[], Any]) -> Any:
        try:
            return request()
        except Exception as err:  # noqa: BLE001 - RPC errors come as several unrelated types
            raise _Failure(d.name, t, what, one_line(err)) from None

    def land_all(self) -> list[str]:
        """Land every drone and release API control; return the names that confirmed landing."""
        self.emit("land", self.plan.num_steps - 1)
        futures = []
        for d in self.plan.drones:
            try:
                futures.append((d, self.control.landAsync(vehicle_name=d.name)))
            except Exception:  # noqa: BLE001 - keep landing the others
                pass
        landed = [d.name for d, future in futures if _settles(future)]
        for d in self.plan.drones:
            _quietly(lambda n=d.name: self.control.armDisarm(False, n))
            _quietly(lambda n=d.name: self.control.enableApiControl(False, n))
        return landed


def _settles(future: Any) -> bool:
    try:
        return future.get() is not False
    except Exception:  # noqa: BLE001
        return False


def _quietly(request: Callable[[], Any]) -> None:
    try:
        request()
    except Exception:  # noqa: BLE001 - releasing control is best effort after landing
        pass
