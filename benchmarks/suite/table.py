"""The docs' suite tables from `primalctl eval` results: merge results.json files, print a markdown table.

Usage: python benchmarks/suite/table.py RESULTS.json [RESULTS.json ...] [--baseline RESULTS.json ...]

Cells are matched on (dim, size, density, agents); a later file's cell replaces an earlier one's. The
baseline column comes from the cells' own baseline or, with --baseline, from other runs on the same
instances (same --seed and --episodes give the same worlds; not checked here, so keep them equal).
Below the table it counts the target cells of issue 5 (side 20 or 40, density up to 0.2, teams up to
64) where the policy's success is at or above PRIMAL's published rate, so the docs quote a computed
count, not a hand count.
"""

import argparse
import json
from pathlib import Path


def cells(paths):
    out = {}
    for path in paths:
        for c in json.loads(Path(path).read_text()):
            out[(c["dim"], c["size"], round(c["density"], 3), c["agents"])] = c
    return out


def pct(v):
    return "-" if v is None else f"{100 * v:.0f}%"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="+", type=Path)
    ap.add_argument("--baseline", nargs="*", type=Path, default=[])
    ap.add_argument("--baseline-label", default="ODrM*", help="the baseline column's title (say its settings)")
    args = ap.parse_args()
    pol, base = cells(args.results), cells(args.baseline)
    dims = {key[0] for key in pol}
    if len(dims) > 1:
        raise SystemExit(f"the results mix dimensions {sorted(dims)}; make one table per dimension")
    systems = {c.get("collision_system", "block_both") for c in pol.values()}  # older files: block_both
    if len(systems) > 1:
        raise SystemExit(f"the results mix collision systems {sorted(systems)}; make one table per system")
    print(f"| side | density | agents | episodes | success | PRIMAL (published) | {args.baseline_label} "
          "| agents on goal | episode length |")
    print("|---|---|---|---|---|---|---|---|---|")
    met = target = 0
    ours, theirs = [], []
    for key in sorted(pol):
        c = pol[key]
        b = c.get("baseline_success_rate")
        if b is None and key in base:
            b = base[key].get("baseline_success_rate")
        pub = c.get("primal_published_success")
        print(f"| {c['size']} | {c['density']:.1f} | {c['agents']} | {c['episodes']} | {pct(c['success_rate'])} "
              f"| {pct(pub)} | {pct(b)} | {pct(c['mean_on_goal_fraction'])} | {c['mean_episode_length']:.0f} |")
        if c["size"] in (20, 40) and c["density"] <= 0.2 + 1e-9 and c["agents"] <= 64 and pub is not None:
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


if __name__ == "__main__":
    main()
