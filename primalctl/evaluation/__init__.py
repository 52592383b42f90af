"""Evaluation of team policies: episodes, metrics per cell, PRIMAL's test suite, the ODrM* baseline, reports.

- ``policy``: two scripted ``BatchPolicy``s (``planning.base``: whole-team actions) and the policy factories;
- ``runner`` / ``parallel``: one episode, and many episodes over worker processes;
- ``metrics``: per-episode numbers and per-cell aggregates;
- ``cells`` / ``suite``: which worlds are evaluated (one cell, a dataset, a map, PRIMAL's grid);
- ``baseline``: the expert on the same instances; ``published``: PRIMAL's published success rates;
- ``pipeline``: all of it for ``primalctl eval``; ``report``, ``plots``, ``animate``: the outputs.
"""
