"""The evaluation's own error: a one-line message for ``primalctl eval``."""

from __future__ import annotations

from primalctl.errors import PrimalError


class EvaluationError(PrimalError):
    """An evaluation cannot run as asked (missing policy, no expert paths for a world, bad outputs)."""
