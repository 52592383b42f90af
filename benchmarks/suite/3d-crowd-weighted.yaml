# A fifth leg tried for the shipped primal-3d-pred2-heuristic-view11.pt (not shipped; docs/results.md, "What did not help"):
#   OMP_NUM_THREADS=1 primalctl train --config THIS --init primalctl/models/shipped/primal-3d-pred2-heuristic-view11.pt --out RUN --minutes 85 --device cpu --seed 11
dim: 3
pred_step: 2
workers: 8
rollout: 8
lr: 0.00025
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
dagger_greedy_over: all
expert_inflation: 2.0
expert_time_limit: 0.3
expert_fallback: lacam
ema_decay: 0.995
world: {distribution: grid, sizes: [16, 16, 24, 32], densities: [0.1, 0.2], teams: [16, 32, 64, 64], max_steps: 256,
        view_size: 11, heuristic: true, collision_system: sequential, goal_clip: 1.5}
