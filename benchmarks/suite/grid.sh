#!/usr/bin/env bash
# PRIMAL's test grid (the cells of `--suite primal`) with fewer episodes for larger teams, one `primalctl eval` per
# cell through cells.sh (so two of these can share the work on two cores, and a killed run resumes cell by cell).
# Usage: benchmarks/suite/grid.sh OUT "E_SMALL E_MID E_LARGE" [eval options]
#   E_SMALL episodes for teams of 4-64, E_MID for 128-256, E_LARGE for 512-1024; SEED=S (default 12345).
# docs/results.md: benchmarks/suite/grid.sh OUT/model "50 10 2" (twice, side by side), then compare.py.
set -euo pipefail
here=$(dirname "$0")
out=${1:?OUT folder}; read -r small mid large <<< "${2:?episodes per tier, e.g. \"50 10 2\"}"; shift 2
declare -A teams=([10]="4 8 16 32" [20]="4 8 16 32 64 128" [40]="4 8 16 32 64 128 256 512"
                  [80]="4 8 16 32 64 128 256 512 1024" [160]="4 8 16 32 64 128 256 512 1024")
for tier in "$small:4 8 16 32 64:0 0.1 0.2 0.3" "$mid:128 256:0 0.1 0.2 0.3" "$large:512 1024:0 0.1" \
            "$large:512 1024:0.2 0.3"; do
  IFS=: read -r episodes sizes densities <<< "$tier"
  for n in $sizes; do
    for side in 10 20 40 80 160; do
      case " ${teams[$side]} " in
        *" $n "*) EPISODES=$episodes "$here/cells.sh" "$out" "$side" "$densities" "$n" "$@" ;;
      esac
    done
  done
done
