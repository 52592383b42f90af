"""Several `primalctl eval` runs on PRIMAL's grid side by side: one CSV, one markdown table, one plot.

    python benchmarks/suite/compare.py --run "default=OUT/model" --run "PIBT=OUT/pibt" \\
        --run "no shield=OUT/none" --csv grid.csv --plot grid.png --paired default,PIBT

With --base CSV (a CSV this script wrote), the runs of that table stand in for their folders and --run adds or
replaces columns: one run of a published grid re-measured without the others' folders.

Each --run is LABEL=FOLDER[,FOLDER...]; a folder holds an eval's results.json and episodes.csv (a `--suite`
run or one cell), or folders that do (benchmarks/suite/cells.sh's output). Cells are matched on (dim, side,
density, agents); runs with the same --seed see the same worlds, episode k of a cell being world k, so runs with
fewer episodes see the first worlds of the runs with more. The ODrM* columns come from whichever run carried
`--baseline odrm`. Below the table, per run: the cells PRIMAL published that the run measured, how many it meets
(success at or above PRIMAL's rate), its mean there against PRIMAL's mean over the same cells. With --paired A,B,
per cell the episodes both solved (the first min(episodes) worlds of each) and the ratio of their sums of costs,
A's over B's (below 1: A's paths are cheaper).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path


def _folders(spec: str) -> list[Path]:
    out = []
    for part in spec.split(","):
        path = Path(part)
        out += [path] if (path / "results.json").is_file() else sorted(p.parent for p in path.glob("*/results.json"))
    if not out:
        raise SystemExit(f"no results.json in or under {spec}")
    return out


def _key(cell: dict) -> tuple:
    return cell["dim"], max(cell["shape"]), round(float(cell["density"]), 2), int(cell["agents"])


def load_run(spec: str) -> tuple[dict, dict]:
    """Cells by key, and per key the episodes as {index: (success, sum_of_costs)}."""
    cells, episodes = {}, {}
    for folder in _folders(spec):
        found = json.loads((folder / "results.json").read_text())
        labels = {}
        for cell in found:
            cells[_key(cell)] = cell
            labels[f"{cell['dim']}D {'x'.join(map(str, cell['shape']))} d={float(cell['density']):.2f} "
                   f"n={cell['agents']}"] = _key(cell)
        with (folder / "episodes.csv").open() as fh:
            for row in csv.DictReader(fh):
                key = labels.get(row["world"])
                if key is not None:
                    episodes.setdefault(key, {})[int(row["episode"])] = (row["success"] == "True",
                                                                         int(row["sum_of_costs"]))
    return cells, episodes


def _pct(value) -> str:
    return "" if value is None else f"{100 * value:.0f}"


def _value(text: str):
    if text == "":
        return None
    number = float(text)
    return int(number) if number.is_integer() and "." not in text else number


def load_base(path: Path) -> tuple[dict, list[str]]:
    """The rows of a CSV this script wrote, by cell, and its runs' labels."""
    with path.open(newline="") as fh:
        rows = [{k: _value(v) for k, v in r.items()} for r in csv.DictReader(fh)]
    labels = [c[: -len("_success")] for c in rows[0] if c.endswith("_success") and c != "odrm_success"] if rows else []
    return {(r["dim"], r["side"], round(float(r["density"]), 2), r["agents"]): r for r in rows}, labels


def merged_rows(runs: dict, base: dict | None = None) -> list[dict]:
    """One row per cell: PRIMAL's rate, ODrM*'s (from the run that carried it, else ``base``'s), ``base``'s runs
    and every run's figures (a run replacing ``base``'s column of the same label)."""
    rows = []
    base = base or {}
    for key in sorted({k for cells, _ in runs.values() for k in cells} | set(base)):
        row = {"dim": key[0], "side": key[1], "density": key[2], "agents": key[3], "primal_published": None,
               "odrm_episodes": None, "odrm_success": None, "odrm_soc_ratio": None}
        old = base.get(key)
        if old:
            row.update({k: v for k, v in old.items() if k not in ("dim", "side", "density", "agents")})
            row.update({f"{lb}_{f}": None for lb in runs for f in ("episodes", "success", "soc_ratio")})
            row["odrm_episodes"] = row["odrm_success"] = row["odrm_soc_ratio"] = None  # unless no run carries it
        for label, (cells, _) in runs.items():
            cell = cells.get(key)
            row[f"{label}_episodes"] = cell and cell["episodes"]
            row[f"{label}_success"] = cell and cell["success_rate"]
            row[f"{label}_soc_ratio"] = cell and cell["mean_soc_ratio"]
            if cell and cell.get("primal_published_success") is not None:
                row["primal_published"] = cell["primal_published_success"]
            if cell and cell.get("baseline_success_rate") is not None and row["odrm_success"] is None:
                row["odrm_episodes"] = cell["baseline_episodes"]
                row["odrm_success"] = cell["baseline_success_rate"]
                row["odrm_soc_ratio"] = cell["baseline_mean_soc_ratio"]
        if old and row["odrm_success"] is None:
            row.update({k: old[k] for k in ("odrm_episodes", "odrm_success", "odrm_soc_ratio")})
        rows.append(row)
    return rows


def print_table(rows: list[dict], labels: list[str]) -> None:
    head = ["side", "density", "agents", *[f"{lb} (eps)" for lb in labels], "ODrM* (eps)", "PRIMAL"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        runs_text = [f"{_pct(r[f'{lb}_success'])} ({r[f'{lb}_episodes']})" if r[f"{lb}_episodes"] else ""
                     for lb in labels]
        odrm = f"{_pct(r['odrm_success'])} ({r['odrm_episodes']})" if r["odrm_episodes"] else ""
        print(f"| {r['side']} | {r['density']:.1f} | {r['agents']} | " + " | ".join(runs_text)
              + f" | {odrm} | {_pct(r['primal_published'])} |")
    print()


def print_against_primal(rows: list[dict], labels: list[str]) -> None:
    for lb in labels:
        mine = [r for r in rows if r[f"{lb}_success"] is not None and r["primal_published"] is not None]
        if not mine:
            continue
        met = sum(r[f"{lb}_success"] >= r["primal_published"] - 1e-9 for r in mine)
        mean = sum(r[f"{lb}_success"] for r in mine) / len(mine)
        primal = sum(r["primal_published"] for r in mine) / len(mine)
        short = [f"{r['side']}/{r['density']:.1f}/{r['agents']}: {_pct(r[f'{lb}_success'])} < "
                 f"{_pct(r['primal_published'])}" for r in mine if r[f"{lb}_success"] < r["primal_published"] - 1e-9]
        print(f"{lb}: {met} of {len(mine)} published cells met, mean {100 * mean:.1f}% against PRIMAL's "
              f"{100 * primal:.1f}% over the same cells" + (f"; below: {', '.join(short)}" if short else ""))


def print_paired(runs: dict, a: str, b: str) -> None:
    print(f"\npaired, {a} against {b} (episodes both solved; sum of costs {a} / {b}):")
    for key in sorted(set(runs[a][1]) & set(runs[b][1])):
        ea, eb = runs[a][1][key], runs[b][1][key]
        common = sorted(set(ea) & set(eb))
        both = [i for i in common if ea[i][0] and eb[i][0]]
        if not both:
            continue
        ratio = sum(ea[i][1] for i in both) / sum(eb[i][1] for i in both)
        sa = sum(ea[i][0] for i in common) / len(common)
        sb = sum(eb[i][0] for i in common) / len(common)
        print(f"  {key[1]}x{key[1]} d={key[2]:.1f} n={key[3]}: {len(common)} worlds, success {_pct(sa)} "
              f"against {_pct(sb)}, {len(both)} solved by both, SoC ratio {ratio:.3f}")


def write_csv(rows: list[dict], path: Path) -> None:
    with path.open("w", newline="") as fh:
        out = csv.DictWriter(fh, fieldnames=list(rows[0]))
        out.writeheader()
        for r in rows:
            out.writerow({k: ("" if v is None else round(v, 4) if isinstance(v, float) else v) for k, v in r.items()})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", action="append", required=True, help="LABEL=FOLDER[,FOLDER...] (repeat)")
    parser.add_argument("--base", type=Path, help="a CSV this script wrote: its runs beside --run's")
    parser.add_argument("--csv", type=Path)
    parser.add_argument("--plot", type=Path)
    parser.add_argument("--paired", help="A,B: two labels to compare episode by episode")
    args = parser.parse_args()
    runs = {}
    for spec in args.run:
        label, _, folders = spec.partition("=")
        runs[label] = load_run(folders)
    base, base_labels = load_base(args.base) if args.base else ({}, [])
    rows = merged_rows(runs, base)
    labels = base_labels + [lb for lb in runs if lb not in base_labels]  # a replaced run keeps its place
    print_table(rows, labels)
    print_against_primal(rows, labels)
    if args.paired:
        print_paired(runs, *args.paired.split(","))
    if args.csv:
        write_csv(rows, args.csv)
        print(f"wrote {args.csv}")
    if args.plot:
        plot(rows, labels, args.plot)
        print(f"wrote {args.plot}")


def plot(rows: list[dict], labels: list[str], path: Path) -> None:
    """Success against team size, one panel per side (rows) and density (columns)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sides = sorted({r["side"] for r in rows})
    dens = sorted({r["density"] for r in rows})
    fig, axes = plt.subplots(len(sides), len(dens), figsize=(3.2 * len(dens), 2.3 * len(sides)), sharey=True,
                             squeeze=False)
    series = [(lb, f"{lb}_success", "o-") for lb in labels] + [("ODrM* (1 s)", "odrm_success", "s:"),
                                                               ("PRIMAL (published)", "primal_published", "k--")]
    order = {name: len(series) - i for i, (name, _, _) in enumerate(series)}  # the first run drawn on top
    for i, side in enumerate(sides):
        for j, d in enumerate(dens):
            ax = axes[i][j]
            cell = sorted((r for r in rows if r["side"] == side and r["density"] == d), key=lambda r: r["agents"])
            for name, col, style in series:
                pts = [(r["agents"], r[col]) for r in cell if r[col] is not None]
                if pts:
                    ax.plot([math.log2(p[0]) for p in pts], [100 * p[1] for p in pts], style, label=name,
                            markersize=3, linewidth=1, zorder=order[name])
            ax.set_title(f"{side}x{side}, density {d:.1f}", fontsize=8)
            ax.set_ylim(-5, 105)
            ax.tick_params(labelsize=7)
            if cell:
                ticks = sorted({int(math.log2(r["agents"])) for r in cell})
                ax.set_xticks(ticks, [str(2**t) for t in ticks])
            if j == 0:
                ax.set_ylabel("success %", fontsize=8)
            if i == len(sides) - 1:
                ax.set_xlabel("agents", fontsize=8)
    axes[0][0].legend(fontsize=6, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
