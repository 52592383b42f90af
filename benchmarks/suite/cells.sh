#!/usr/bin/env bash
# Some cells of PRIMAL's test grid, one `primalctl eval` per cell (the same worlds as `--suite primal` with the
# same --seed and --episodes), each in OUT/s<side>-d<density>-n<agents>/; skips cells already there, and cells
# another cells.sh is running into the same OUT (so several can share the work: run it twice on two cores).
# A cell whose run was killed stays claimed (OUT/<cell>.running): remove that folder to run it again.
# Usage: benchmarks/suite/cells.sh OUT "SIDES" "DENSITIES" "TEAMS" [extra eval options, e.g. --pred-step 2]
# EPISODES=K (default 20) and SEED=S (default 12345) choose the episodes per cell and the worlds.
# Then: python benchmarks/suite/table.py OUT/*/results.json
set -euo pipefail
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}  # one thread per runner: two runners at two threads each crawl
out=${1:?OUT folder}; sides=${2:?sides}; densities=${3:?densities}; teams=${4:?teams}; shift 4
mkdir -p "$out"
claimed=""
trap '[ -n "$claimed" ] && rmdir "$claimed" 2>/dev/null; true' EXIT
for n in $teams; do
  for side in $sides; do
    for d in $densities; do
      dir="$out/s$side-d$d-n$n"
      [ -f "$dir/results.json" ] && continue
      mkdir "$dir.running" 2>/dev/null || continue  # another cells.sh has this cell (mkdir is atomic)
      claimed="$dir.running"
      primalctl eval --size "$side" --density "$d" --agents "$n" --episodes "${EPISODES:-20}" --seed "${SEED:-12345}" --out "$dir" "$@" \
        > /dev/null
      rmdir "$claimed"; claimed=""
      echo "done $dir"
    done
  done
done
