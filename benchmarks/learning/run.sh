#!/usr/bin/env bash
# The learning check of docs/results.md: train for 30 minutes on one thread, then evaluate on 100 fresh
# worlds (seed 12345) without the collision shield (--shield none: the network's own choices, PRIMAL's
# protocol). Usage: benchmarks/learning/run.sh 2|3 0|2 [OUT [VARIANT]]  (run from the repository root;
# VARIANT picks learn-<dim>d-pred<N>-VARIANT.yaml, e.g. benchmarks/learning/run.sh 2 0 runs/h heuristic)
# PROCS=2 trains data-parallel under torchrun, one process per core (the whole 2-core machine for one run);
# SEED=S sets the training seed. The check steps under COLLISION_SYSTEM (default block_both, simultaneous moves: the
# figures of docs/results.md; sequential is PRIMAL's protocol, eval --shield none's default).
set -euo pipefail
dim=${1:?dimension 2 or 3}; pred=${2:?pred_step 0 or 2}; out=${3:-runs/learn-${dim}d-pred${pred}}; variant=${4:+-$4}
here=$(dirname "$0")
size=$([ "$dim" = 2 ] && echo 10 || echo 8)
launch=()
[ "${PROCS:-1}" -gt 1 ] && launch=(torchrun --standalone --nproc-per-node "$PROCS" --no-python)
OMP_NUM_THREADS=1 "${launch[@]}" primalctl train --config "$here/../../primalctl/models/recipes/learn-${dim}d-pred${pred}${variant}.yaml" --out "$out" \
  --minutes 30 --device cpu ${SEED:+--seed "$SEED"}
OMP_NUM_THREADS=1 primalctl eval --checkpoint "$out/checkpoint.pt" --dim "$dim" --pred-step "$pred" --size "$size" \
  --density 0.1 --agents 4 --episodes 100 --seed 12345 --shield none \
  --collision-system "${COLLISION_SYSTEM:-block_both}" --out "$out/eval"
