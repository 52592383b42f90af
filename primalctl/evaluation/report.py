"""The evaluation's text outputs: a rich table, ``results.json`` (a list of cells), ``results.csv``,
``episodes.csv`` (one row per episode) and the ``--save-paths`` trajectories file."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

from rich.table import Table

from primalctl.core.pathsfile import write_episodes
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.pipeline import CellResult, EvalResult
from primalctl.tables import compact_table


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.0f}%"


def _num(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def results_table(result: EvalResult, title: str = "primalctl eval") -> Table:
    """Cells as rows; policy, baseline and PRIMAL's published success side by side, within 80 columns
    (the episodes go to the title when every cell has as many; the rest of the figures are in results.csv)."""
    has_base = any(c.baseline_summary for c in result.cells)
    has_pub = any(c.published is not None for c in result.cells)
    episodes = {c.summary["episodes"] for c in result.cells}
    same = len(episodes) == 1
    if same:
        title += f"; {episodes.pop()} episode{'s' if result.cells[0].summary['episodes'] != 1 else ''} per cell"
    columns = ["world", "agents", *([] if same else ["eps"]), "success", "steps", "SoC\n/LB", "on\ngoal",
               "ms\n/step"]
    if has_base:
        base = {"odrm": "ODrM*"}.get(result.cells[0].baseline_name or "", "baseline")
        columns += [f"{base}\nsuccess", f"{base}\nSoC/LB"]
    if has_pub:
        columns.append("PRIMAL\npub.")
    table = compact_table(title, columns)
    for c in result.cells:
        s = c.summary
        row = [c.cell.label().rsplit(" n=", 1)[0], str(c.cell.agents), *([] if same else [str(s["episodes"])]),
               _pct(s["success_rate"]), _num(s["mean_episode_length"]), _num(s["mean_soc_ratio"], 2),
               _pct(s["mean_on_goal_fraction"]), _num(s["mean_step_time_ms"], 1)]
        if has_base:
            b = c.baseline_summary or {}
            row += [_pct(b.get("success_rate")), _num(b.get("mean_soc_ratio"), 2)]
        if has_pub:
            row.append(_pct(c.published))
        table.add_row(*row)
    return table


def cell_line(index: int, total: int, c: CellResult, loaded: bool = False) -> str:
    """One line for a finished cell: its world, success, the baseline's and PRIMAL's published success."""
    s = c.summary
    parts = [f"cell {index + 1}/{total} {c.cell.label()}: success {_pct(s['success_rate'])}",
             f"on goal {_pct(s['mean_on_goal_fraction'])}"]
    if c.baseline_summary:
        parts.append(f"{c.baseline_name} {_pct(c.baseline_summary['success_rate'])}")
    if c.published is not None:
        parts.append(f"PRIMAL published {_pct(c.published)}")
    if s.get("no_plan_episodes"):
        parts.append(f"{s['no_plan_episodes']} of {s['episodes']} with no plan under the collision model")
    return ", ".join(parts) + (" (from the earlier run)" if loaded else "")


def _clean(value):
    """JSON-safe: NaN/inf become None, tuples lists."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(result: EvalResult, path: Path) -> Path:
    rows = [{k: _clean(v) for k, v in row.items()} for row in result.rows()]
    _atomic_text(path, json.dumps(rows, indent=2) + "\n")
    return path


def _csv_text(rows: list[dict]) -> str:
    import io

    columns: list[str] = []
    for row in rows:
        columns += [k for k in row if k not in columns]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: "x".join(map(str, v)) if isinstance(v, (list, tuple)) else ("" if v is None else v)
                         for k, v in row.items()})
    return buf.getvalue()


def write_rows_csv(rows: list[dict], path: Path) -> Path:
    """Rows as the eval's CSVs hold them (the union of their keys as columns), written atomically."""
    _atomic_text(path, _csv_text(rows))
    return path


def write_csv(result: EvalResult, path: Path) -> Path:
    return write_rows_csv(result.rows(), path)


def episode_rows(result: EvalResult) -> list[dict]:
    rows = []
    for ci, c in enumerate(result.cells):
        base = c.baseline_metrics or [None] * len(c.metrics)
        for k, (m, b) in enumerate(zip(c.metrics, base, strict=True)):
            row = {"cell": ci, "episode": k, "world": c.cell.label(), "success": m.success,
                   "episode_length": m.episode_length, "sum_of_costs": m.sum_of_costs, "lb_sum": m.lb_sum,
                   "lb_max": m.lb_max, "soc_ratio": m.soc_ratio, "makespan_ratio": m.length_ratio,
                   "on_goal_fraction": m.on_goal_fraction, "collisions_per_agent_step": m.collisions_per_agent_step,
                   "invalid_per_agent_step": m.invalid_per_agent_step, "mean_step_time_ms": 1e3 * m.mean_step_time,
                   "no_plan": m.no_plan}
            if b is not None:
                row.update(baseline_success=b.success, baseline_episode_length=b.episode_length,
                           baseline_sum_of_costs=b.sum_of_costs, baseline_time_s=b.planning_time)
            rows.append(row)
    return rows


def write_episodes_csv(result: EvalResult, path: Path) -> Path:
    return write_rows_csv(episode_rows(result), path)


def save_paths(result: EvalResult, path: Path, policy_name: str) -> Path:
    """Every episode's trajectories, in the paths-file format (``core.pathsfile``)."""
    episodes = []
    cells = [c for c in result.cells for _ in c.metrics]
    for rec, cell in zip(result.records, cells, strict=True):
        if rec.paths is None:
            raise EvaluationError("trajectories were not kept for every episode; this is a bug in eval")
        attrs = {"success": rec.success, "steps": rec.steps, "policy": policy_name, "source": cell.cell.label(),
                 "sum_of_costs": rec.sum_of_costs, "makespan": rec.makespan, "collisions": rec.collisions,
                 "invalid_actions": rec.invalid_actions}
        episodes.append((rec.world, rec.paths, attrs))
    if not path.parent.is_dir():
        raise EvaluationError(f"cannot write {path}: folder {path.parent} does not exist")
    return write_episodes(path, episodes)
