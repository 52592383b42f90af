"""How many threads primalctl's native kernels may use (today: the distance maps of ``MAPFEnv.goal_distances``).

``PRIMALCTL_THREADS`` decides when set; otherwise ``OMP_NUM_THREADS`` (the convention the project's runs and
eval's worker processes already use to share the cores out: ``OMP_NUM_THREADS=1`` means one thread here too);
otherwise every core this process may run on. The kernels' results never depend on the count.
"""

from __future__ import annotations

import os

from primalctl.errors import ConfigError

THREADS_VAR = "PRIMALCTL_THREADS"


def native_threads(environ: dict[str, str] | None = None) -> int:
    """The thread count for native kernels, from ``environ`` (default ``os.environ``), at least 1."""
    env = os.environ if environ is None else environ
    for name in (THREADS_VAR, "OMP_NUM_THREADS"):
        value = env.get(name, "").strip()
        if not value:
            continue
        if not value.isdigit() or int(value) < 1:
            raise ConfigError(f"{name}={value!r} must be a whole number of threads, at least 1 (or unset)")
        return int(value)
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
