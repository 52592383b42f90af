# The recipe of the shipped primal-3d-pred2-heuristic-view11.pt (docs/results.md): 3D PRIMALc (pred_step 2) with
# heuristic channels and the paper's 11^3 view, fine-tuned from the shipped 3D PRIMAL of the same view
# (primal-3d-pred0-heuristic-view11.pt): its two new prediction channels start with zero weights, so training
# starts from exactly that model's function (docs/training.md, --init). The worlds and the acting of its second
# stage (continue-3d-pred0-heuristic-view11.yaml), at half its learning rate. On the two cores (the minutes:
# docs/results.md):
#   OMP_NUM_THREADS=1 torchrun --standalone --nproc-per-node 2 --no-python primalctl train \
#     --config primalctl/models/recipes/learn-3d-pred2-heuristic-view11.yaml \
#     --init primalctl/models/shipped/primal-3d-pred0-heuristic-view11.pt --out RUN --minutes M --device cpu
dim: 3
pred_step: 2
workers: 8
rollout: 32
lr: 0.0005
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
dagger_greedy_over: all
expert_inflation: 1.0
expert_time_limit: 1.0
ema_decay: 0.995
world: {distribution: grid, sizes: [8, 12, 16], densities: [0.0, 0.1, 0.2], teams: [4, 8], max_steps: 96, view_size: 11, heuristic: true}
