# The recipe of the shipped primal-3d-pred0-heuristic.pt (docs/results.md): 3D PRIMAL with heuristic channels
# (world.heuristic: not in PRIMAL; DHC and PRIMAL2 add them) and a 7^3 view, trained on a mixture of cubes of
# side 8, 12 and 16 at 0-20% with teams of 4 and 8. 33 minutes on the two cores, data-parallel:
#   OMP_NUM_THREADS=1 torchrun --standalone --nproc-per-node 2 --no-python primalctl train \
#     --config primalctl/models/recipes/learn-3d-pred0-heuristic.yaml --out RUN --minutes 33 --device cpu
dim: 3
pred_step: 0
workers: 8
rollout: 32
lr: 0.001
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 1.0
ema_decay: 0.995
world: {distribution: grid, sizes: [8, 12, 16], densities: [0.0, 0.1, 0.2], teams: [4, 8], max_steps: 96, view_size: 7, heuristic: true}
