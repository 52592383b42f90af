"""Tables the command line prints: compact enough for an 80-column terminal, a CI log or a pipe.

One space between columns and none at the edges, a rule under the header, headers that may take two lines
(``"ms\\n/step"``) so that short columns stay short; units belong in the header, wide detail in the CSV files.
"""

from __future__ import annotations

from rich import box
from rich.table import Table


def compact_table(title: str | None, columns: list[str], left: int = 1, show_header: bool = True) -> Table:
    """A table with these column headers; the first ``left`` columns are left-aligned, the others right."""
    table = Table(title=title, title_justify="left", box=box.SIMPLE_HEAD, padding=(0, 0), pad_edge=False,
                  show_edge=False, show_header=show_header)
    for i, name in enumerate(columns):
        table.add_column(name, justify="left" if i < left else "right")
    return table
