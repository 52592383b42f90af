"""How many threads primalctl's native kernels may use (today: the distance maps of ``MAPFEnv.goal_distances``).

``PRIMALCTL_THREADS`` decides when set; otherwise ``OMP_NUM_THREADS`` (the convention the project's runs and
eval's worker processes already use to share the cores out: ``OMP_NUM_THREADS=1`` means one thread here too;
of an OpenMP list such as ``4,2`` the first level counts, and a value OpenMP would not take is ignored, it is
not primalctl's variable); otherwise every core this process may run on. The kernels' results never depend
on the count.
"""

from __future__ import annotations

import os

from primalctl.errors import ConfigError

THREADS_VAR = "PRIMALCTL_THREADS"


def native_threads(environ: dict[str, str] | None = None) -> int:
    """The thread count for native kernels, from ``environ`` (default ``os.environ``), at least 1."""
    env = os.environ if environ is None else environ
    own = env.get(THREADS_VAR, "").strip()
    if own:
        if not own.isdigit() or int(own) < 1:
            raise ConfigError(f"{THREADS_VAR}={own!r} must be a whole number of threads, at least 1 (or unset)")
        return int(own)
    omp = env.get("OMP_NUM_THREADS", "").split(",")[0].strip()
    if omp.isdigit() and int(omp) >= 1:
        return int(omp)
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
