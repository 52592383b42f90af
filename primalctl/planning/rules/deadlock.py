"""LaGAT's deadlock detection (Jain et al., AAAI 2026) as a progress rule of the LaCAM search
(``eval --progress-rule deadlock``).

An agent off its goal that stands in a new configuration where it stood in one of the ``DEPTH`` configurations
above its parent on the path, with the same agents around it, is stuck there; in that configuration it ranks its
moves distance first from now on (PIBT's order, which keeps PIBT's progress rule; the configurations below keep the
policy's order), and the configuration's successors are generated afresh, also where the re-ordering leaves its
ranks as they were. The search then goes on from the configurations whose stuck agents grew, the farthest back
first.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np

from primalctl.planning.shield import distance_first

DEPTH = 3  # configurations up the path a deadlock is looked for in (LaGAT's default)


class Deadlock:
    def after(self, search: Any, child: Any, top: Any) -> list[Any]:
        """The configurations above ``top`` whose stuck agents grew with ``child``, nearest first."""
        grew, around, ancestor = [], None, top.parent
        for _ in range(DEPTH):
            if ancestor is None:
                break
            same = (child.cells == ancestor.cells) & (child.cells != search.goals)
            if ancestor.stuck is not None:
                same &= ~ancestor.stuck
            if same.any():
                around = search.neighbourhood(child.cells) if around is None else around
                theirs = search.neighbourhood(ancestor.cells)  # the occupancy now stands at the ancestor
                same[same] = (around[same] == theirs[same]).all(axis=1)
            if same.any():
                ancestor.prefs = np.where(same[:, None], distance_first(search.env, ancestor.prefs), ancestor.prefs)
                ancestor.stuck = same if ancestor.stuck is None else ancestor.stuck | same
                ancestor.tree = deque([()])
                grew.append(ancestor)
            ancestor = ancestor.parent
        return grew


RULE = Deadlock
