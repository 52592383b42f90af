"""Progress rules: stages the LaCAM search (``planning.lacam.LacamSearch``) applies to every configuration it
generates. A rule is one module here, ``primalctl/planning/rules/<name>.py``, whose ``RULE`` is a
``ProgressRule`` factory (a class or function taking no arguments); eval runs it with ``--progress-rule <name>``
(``Inference.progress_rule``). ``deadlock`` is LaGAT's deadlock detection."""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from primalctl.planning.lacam import LacamSearch


class ProgressRule(Protocol):
    """What a rule does with a configuration ``child`` the search has just generated from ``top`` (both
    ``planning.lacam`` nodes): it may change the ranks or the constraints of configurations on the path, and returns
    those to search on from, nearest first (pushed on the search's stack in that order)."""

    def after(self, search: LacamSearch, child: Any, top: Any) -> list[Any]: ...


def rule_names() -> list[str]:
    """The rules this installation has: the modules of this package."""
    return sorted(m.name for m in pkgutil.iter_modules([str(Path(__file__).parent)]))


def progress_rule(name: str) -> ProgressRule:
    """A new rule of the module ``name`` (one of ``rule_names``)."""
    if name not in rule_names():
        raise ValueError(f"no progress rule {name!r}; the rules are {', '.join(rule_names())}")
    return importlib.import_module(f"{__name__}.{name}").RULE()
