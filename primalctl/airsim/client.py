"""Making and probing AirSim RPC clients (cosysairsim, imported lazily) with bounded timeouts.

cosysairsim's client (msgpack-rpc over TCP) has one timeout per client, counted in whole seconds while it
waits; a request times out after about ``timeout_value + 1`` seconds. ``make_client`` takes seconds.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from primalctl.airsim.errors import ClientNotInstalled, SimulatorUnreachable

ClientFactory = Callable[[str, int, float], Any]


def make_client(host: str, port: int, timeout: float) -> Any:
    """A cosysairsim MultirotorClient whose requests give up after about ``timeout`` seconds."""
    try:
        import cosysairsim
    except ImportError as err:
        raise ClientNotInstalled(
            f"the AirSim client is missing ({err.name}); "
            'pip install "primalctl[airsim]" (it brings cosysairsim)'
        ) from None
    return cosysairsim.MultirotorClient(ip=host, port=int(port), timeout_value=max(1, math.ceil(timeout) - 1))


def close_client(client: Any) -> None:
    """Close the client's connection, whatever state it is in."""
    rpc = getattr(client, "client", None)
    try:
        if rpc is not None:
            rpc.close()
    except Exception:  # noqa: BLE001 - closing a broken connection must not hide the real error
        pass


def probe(host: str, port: int, timeout: float, factory: ClientFactory = make_client) -> None:
    """Ping the simulator; raise SimulatorUnreachable within about ``timeout`` seconds if none answers."""
    client = None
    try:
        client = factory(host, port, timeout)
        client.ping()
    except ClientNotInstalled:
        raise
    except Exception as err:  # noqa: BLE001 - any transport failure means "not reachable"
        raise SimulatorUnreachable(
            f"no AirSim simulator answered at {host}:{port} within {timeout:g} s ({one_line(err)}); "
            "start it with the exported settings.json, or check --host and --port"
        ) from None
    finally:
        if client is not None:
            close_client(client)


def reachable(host: str, port: int, timeout: float, factory: ClientFactory = make_client) -> bool:
    try:
        probe(host, port, timeout, factory)
    except SimulatorUnreachable:
        return False
    return True


def one_line(err: BaseException) -> str:
    text = " ".join(str(err).split()) or type(err).__name__
    return text if len(text) <= 160 else text[:157] + "..."
