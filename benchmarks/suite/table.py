"""The docs' suite tables from `primalctl eval` results: merge results.json files, print a markdown table.

Usage: python benchmarks/suite/table.py RESULTS.json [RESULTS.json ...] [--baseline RESULTS.json ...]
       [--versus RESULTS.json ... --versus-label NAME] [--csv OUT.csv]

Each file is an eval's results.json or results.csv. Cells are matched on (dim, size, density, agents); a
later file's cell replaces an earlier one's. The baseline column comes from the cells' own baseline or,
with --baseline, from other runs on the same instances (same --seed and --episodes give the same worlds;
not checked here, so keep them equal).
Below the table it counts the target cells of issue 5 (side 20 or 40, density up to 0.2, teams up to
64) where the policy's success is at or above PRIMAL's published rate, so the docs quote a computed
count, not a hand count. With --versus (another model's runs on the same instances, e.g. the model before
fine-tuning), a column of its success, and below the table the cells where the policy does better and worse
and both means, over the target cells and over all cells the two share. With --csv, the merged cells are also
written to one CSV (the docs' raw files under docs/suite/), sorted by side, density and team, with the columns
of the first cell.
"""

import argparse
import csv
import json
from pathlib import Path

from primalctl.evaluation.report import write_rows_csv


def _number(text: str):
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def read_cells(path: Path) -> list[dict]:
    """The cells of an eval's results.json, or of its results.csv (also the docs' raw CSVs)."""
    if not path.is_file():
        raise SystemExit(f"{path}: no such file; pass an eval's results.json or results.csv")
    if path.suffix == ".csv":
        with path.open(newline="") as f:
            return [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(f)]
    return json.loads(path.read_text())


def cells(paths):
    out = {}
    for path in paths:
        for c in read_cells(Path(path)):
            out[(c["dim"], c["size"], round(c["density"], 3), c["agents"])] = c
    return out


def pct(v):
    return "-" if v is None else f"{100 * v:.0f}%"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="+", type=Path)
    ap.add_argument("--baseline", nargs="*", type=Path, default=[])
    ap.add_argument("--baseline-label", default="ODrM*", help="the baseline column's title (say its settings)")
    ap.add_argument("--versus", nargs="*", type=Path, default=[], help="another model's results, same instances")
    ap.add_argument("--versus-label", default="before", help="the --versus column's title")
    ap.add_argument("--csv", type=Path, help="also write the merged cells to this CSV")
    args = ap.parse_args()
    pol, base, vs = cells(args.results), cells(args.baseline), cells(args.versus)
    if args.csv:
        write_csv(args.csv, [pol[k] for k in sorted(pol)])
    dims = {key[0] for key in pol}
    if len(dims) > 1:
        raise SystemExit(f"the results mix dimensions {sorted(dims)}; make one table per dimension")
    systems = {c.get("collision_system", "block_both") for c in pol.values()}  # older files: block_both
    if len(systems) > 1:
        raise SystemExit(f"the results mix collision systems {sorted(systems)}; make one table per system")
    versus = f" {args.versus_label} |" if vs else ""
    print(f"| side | density | agents | episodes | success |{versus} PRIMAL (published) | {args.baseline_label} "
          "| agents on goal | episode length |")
    print("|---|---|---|---|---|---|---|---|---|" + ("---|" if vs else ""))
    met = target = 0
    ours, theirs = [], []
    for key in sorted(pol):
        c = pol[key]
        b = c.get("baseline_success_rate")
        if b is None and key in base:
            b = base[key].get("baseline_success_rate")
        pub = c.get("primal_published_success")
        other = f" {pct(vs[key]['success_rate']) if key in vs else '-'} |" if vs else ""
        print(f"| {c['size']} | {c['density']:.1f} | {c['agents']} | {c['episodes']} | {pct(c['success_rate'])} |"
              f"{other} {pct(pub)} | {pct(b)} | {pct(c['mean_on_goal_fraction'])} | {c['mean_episode_length']:.0f} |")
        if is_target(key) and pub is not None:
            target += 1
            met += c["success_rate"] >= pub
            ours.append(c["success_rate"])
            theirs.append(pub)
    if target:
        print(f"\ntarget cells (side 20/40, density <= 0.2, teams <= 64) at or above PRIMAL's published success: "
              f"{met} of {target}; mean success over them {pct(sum(ours) / target)} "
              f"(PRIMAL published: {pct(sum(theirs) / target)})")
    else:
        print("\nno target cells with a published rate here (PRIMAL published 2D only)")
    if vs:
        compare(pol, vs, args.versus_label)


def write_csv(path: Path, rows: list[dict]) -> None:
    fields = list(rows[0])
    extra = sorted({k for r in rows for k in r} - set(fields))
    if extra:
        raise SystemExit(f"the results do not share their columns ({', '.join(extra)} not in all); "
                         "merge runs of one primalctl version")
    write_rows_csv(rows, path)  # as eval writes its results.csv


def is_target(key) -> bool:
    _, size, density, agents = key
    return size in (20, 40) and density <= 0.2 + 1e-9 and agents <= 64


def compare(pol: dict, vs: dict, label: str) -> None:
    """Better / worse cell counts and mean successes against another model, on the cells both have."""
    for name, keep in (("target cells", is_target), ("all shared cells", lambda key: True)):
        shared = [k for k in sorted(pol) if k in vs and keep(k)]
        if not shared:
            continue
        a, b = [pol[k]["success_rate"] for k in shared], [vs[k]["success_rate"] for k in shared]
        better, worse = sum(x > y for x, y in zip(a, b, strict=True)), sum(x < y for x, y in zip(a, b, strict=True))
        print(f"{name} ({len(shared)}): mean success {pct(sum(a) / len(a))} against {pct(sum(b) / len(b))} "
              f"({label}); better in {better}, worse in {worse}, equal in {len(shared) - better - worse}")


if __name__ == "__main__":
    main()
