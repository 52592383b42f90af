# continue-2d-pred0-heuristic.yaml on a grid of PRIMAL's test worlds instead of 10x10 with 4 agents: sides 10,
# 20 and 40, densities 0 to 30%, teams of 4 to 16, so that goals lie at every distance and agents meet in
# crowds; DAgger's labels come from LaCAM over PIBT where ODrM* finds no plan in its second (expert_fallback).
#   OMP_NUM_THREADS=1 primalctl train --config continue-2d-pred0-heuristic-grid \
#     --init primalctl/models/shipped/primal-2d-pred0-heuristic.pt --out RUN --minutes M --device cpu
dim: 2
pred_step: 0
workers: 16
rollout: 32
lr: 0.001
lr_episode_offset: 54091
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
dagger_greedy_over: all
expert_inflation: 1.0
expert_time_limit: 1.0
expert_fallback: lacam
ema_decay: 0.995
world: {distribution: grid, sizes: [10, 20, 40], densities: [0.0, 0.1, 0.2, 0.3], teams: [4, 8, 16],
        max_steps: 128, heuristic: true, collision_system: sequential}
