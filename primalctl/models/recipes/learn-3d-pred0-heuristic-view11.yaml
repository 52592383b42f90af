# The recipe of the shipped primal-3d-pred0-heuristic-view11.pt (docs/results.md): 3D PRIMAL with heuristic
# channels and the paper's 11^3 view, on the worlds of learn-3d-pred0-heuristic.yaml (cubes of side 8, 12 and
# 16 at 0-20%, teams of 4 and 8). On the two cores, data-parallel (the minutes: docs/results.md):
#   OMP_NUM_THREADS=1 torchrun --standalone --nproc-per-node 2 --no-python primalctl train \
#     --config primalctl/models/recipes/learn-3d-pred0-heuristic-view11.yaml --out RUN --minutes M --device cpu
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
world: {distribution: grid, sizes: [8, 12, 16], densities: [0.0, 0.1, 0.2], teams: [4, 8], max_steps: 96, view_size: 11, heuristic: true}
