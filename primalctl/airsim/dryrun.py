"""--dry-run: the flight plan as text, step by step, without connecting to anything."""

from __future__ import annotations

from primalctl.airsim.plan import FlightPlan


def _point(values) -> str:
    return "(" + ", ".join(f"{float(v) + 0.0:g}" for v in values) + ")"


def describe_plan(plan: FlightPlan) -> list[str]:
    """One line per drone spawn, then one line per timestep listing each drone's move or hold."""
    lines = [
        f"{len(plan.drones)} drones, {plan.num_steps - 1} steps of {plan.step_duration:g} s "
        f"({plan.frame.cell_size:g} m cells at {plan.velocity:g} m/s); "
        "positions are vehicle-local NED metres",
    ]
    lines += [f"{d.name}: spawn NED {_point(d.spawn)}, start cell {_point(d.cells[0])}" for d in plan.drones]
    lines.append("takeoff: all drones")
    for t in range(plan.num_steps):
        label = "climb" if t == 0 else f"step {t}"
        parts = [f"{d.name} {'->' if d.moves_at(t) else 'holds'} {_point(d.local[t])}" for d in plan.drones]
        lines.append(f"{label} t={t * plan.step_duration:g}s: " + "; ".join(parts))
    lines.append("land: all drones, then release API control")
    return lines
