"""A local stand-in for AirSim's RPC server: msgpack-rpc over TCP on 127.0.0.1, recording every call.

It speaks the requests cosysairsim's MultirotorClient sends ([0, msgid, method, params] in, [1, msgid,
error, result] out) for the calls a flight makes: ping, enableApiControl, armDisarm, takeoff,
moveToPosition, getMultirotorState, land. Slow calls answer after a simulated flight time, from a timer,
so several drones move at once. Positions are vehicle-local NED, as in AirSim. The server stops itself
after ``lifetime`` seconds at the latest.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from dataclasses import dataclass, field

import msgpack

TAKEOFF_Z = -3.0  # SimpleFlight climbs about 3 m on takeoff


@dataclass
class Call:
    seq: int
    time: float
    method: str
    args: list


@dataclass
class Vehicle:
    position: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    api: bool = False
    armed: bool = False


class FakeAirSim:
    def __init__(
        self, vehicles: list[str], *, stuck: str = "", silent: str = "", lifetime: float = 20.0
    ) -> None:
        self.vehicles = {name: Vehicle() for name in vehicles}
        self.stuck, self.silent = stuck, silent  # stuck: answers but never moves; silent: never answers moves
        self.calls: list[Call] = []
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._deadline = time.monotonic() + lifetime
        self._listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._listener.bind(("127.0.0.1", 0))
        self._listener.listen(8)
        self._listener.settimeout(0.05)
        self.port = self._listener.getsockname()[1]
        self._threads: list[threading.Thread] = []

    def __enter__(self) -> FakeAirSim:
        self._spawn(self._accept_loop)
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def stop(self) -> None:
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=2.0)
        self._listener.close()

    def _running(self) -> bool:
        return not self._stop.is_set() and time.monotonic() < self._deadline

    def _spawn(self, target, *args) -> None:
        thread = threading.Thread(target=target, args=args, daemon=True)
        self._threads.append(thread)
        thread.start()

    def _accept_loop(self) -> None:
        while self._running():
            try:
                conn, _ = self._listener.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            self._spawn(self._serve, conn)

    def _serve(self, conn: socket.socket) -> None:
        conn.settimeout(0.05)
        unpacker = msgpack.Unpacker(raw=False)
        send_lock = threading.Lock()
        with conn:
            while self._running():
                try:
                    data = conn.recv(65536)
                except TimeoutError:
                    continue
                except OSError:
                    return
                if not data:
                    return
                unpacker.feed(data)
                for message in unpacker:
                    self._request(conn, send_lock, message)

    def _request(self, conn: socket.socket, send_lock: threading.Lock, message: list) -> None:
        _, msgid, method, params = message
        with self._lock:
            self.calls.append(Call(len(self.calls), time.monotonic(), method, list(params)))
        handler = getattr(self, "rpc_" + method, None)
        try:
            if handler is None:
                raise LookupError(f"rpc method {method} not found")
            result, delay = handler(*params)
        except Exception as err:  # the error travels back to the client, as rpclib does
            self._reply(conn, send_lock, msgid, str(err), None)
            return
        if delay is None:
            return  # never answers
        if delay <= 0:
            self._reply(conn, send_lock, msgid, None, result() if callable(result) else result)
            return
        timer = threading.Timer(
            delay, lambda: self._reply(conn, send_lock, msgid, None, result() if callable(result) else result)
        )
        timer.daemon = True
        timer.start()

    def _reply(self, conn, send_lock, msgid, error, result) -> None:
        payload = msgpack.packb([1, msgid, error, result], use_bin_type=True)
        with send_lock:
            try:
                conn.sendall(payload)
            except OSError:
                pass

    def _vehicle(self, name: str) -> Vehicle:
        if name not in self.vehicles:
            raise KeyError(
                f"Vehicle API for '{name}' is not available. "
                "This could either because this is simulation-only API or this vehicle does not exist"
            )
        return self.vehicles[name]

    def _moved(self, vehicle: Vehicle, target: list, velocity: float):
        distance = math.dist(vehicle.position, target)

        def arrive() -> bool:
            vehicle.position = list(target)
            return True

        return arrive, distance / max(velocity, 1e-6)

    # --- the RPC methods (names and argument order as cosysairsim sends them) ---
    def rpc_ping(self):
        return True, 0

    def rpc_enableApiControl(self, is_enabled, vehicle_name):
        self._vehicle(vehicle_name).api = bool(is_enabled)
        return None, 0

    def rpc_armDisarm(self, arm, vehicle_name):
        self._vehicle(vehicle_name).armed = bool(arm)
        return True, 0

    def rpc_takeoff(self, timeout_sec, vehicle_name):
        vehicle = self._vehicle(vehicle_name)
        if not (vehicle.api and vehicle.armed):
            raise RuntimeError("vehicle is not armed or not under API control")
        return self._moved(vehicle, [vehicle.position[0], vehicle.position[1], TAKEOFF_Z], 10.0)

    def rpc_moveToPosition(
        self,
        x,
        y,
        z,
        velocity,
        timeout_sec,
        drivetrain,
        yaw_mode,
        lookahead,
        adaptive_lookahead,
        vehicle_name,
    ):
        vehicle = self._vehicle(vehicle_name)
        if vehicle_name == self.silent:
            return None, None
        if vehicle_name == self.stuck:
            return True, 0.01
        return self._moved(vehicle, [x, y, z], velocity)

    def rpc_getMultirotorState(self, vehicle_name):
        x, y, z = self._vehicle(vehicle_name).position
        state = {
            "kinematics_estimated": {"position": {"x_val": x, "y_val": y, "z_val": z}},
            "landed_state": int(z < -0.1),
        }
        return state, 0

    def rpc_land(self, timeout_sec, vehicle_name):
        vehicle = self._vehicle(vehicle_name)
        return self._moved(vehicle, [vehicle.position[0], vehicle.position[1], 0.0], 20.0)

    # --- what the tests read ---
    def named(self, method: str) -> list[Call]:
        with self._lock:
            return [c for c in self.calls if c.method == method]

    def methods(self) -> list[str]:
        with self._lock:
            return [c.method for c in self.calls]
