#!/usr/bin/env bash
# Some cells of PRIMAL's test grid, one `primalctl eval` per cell (the same worlds as `--suite primal` with the
# same --seed and --episodes), each in OUT/s<side>-d<density>-n<agents>/; skips cells already there.
# Usage: benchmarks/suite/cells.sh OUT "SIDES" "DENSITIES" "TEAMS" [extra eval options, e.g. --pred-step 2]
# Then: python benchmarks/suite/table.py OUT/*/results.json
set -euo pipefail
out=${1:?OUT folder}; sides=${2:?sides}; densities=${3:?densities}; teams=${4:?teams}; shift 4
for n in $teams; do
  for side in $sides; do
    for d in $densities; do
      dir="$out/s$side-d$d-n$n"
      [ -f "$dir/results.json" ] && continue
      primalctl eval --size "$side" --density "$d" --agents "$n" --episodes 20 --seed 12345 --out "$dir" "$@" \
        > /dev/null
      echo "done $dir"
    done
  done
done
