# The communication study's 3D recipe (benchmarks/comm_study.py): 3D PRIMAL's (learn-3d-pred2.yaml: DAgger of
# ODrM*, 7^3 view, so that pred_step 4 lies beyond the view's radius of 3) with heuristic channels, the expert of
# the 2D study recipe (inflated ODrM*, LaCAM where it finds no plan in 0.3 s) and PRIMAL's sequential protocol.
# The study replaces the worlds with its own crowded grid and sets pred_step, prediction, lr and seed per arm.
dim: 3
pred_step: 2
workers: 8
rollout: 32
lr: 0.001
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
dagger_greedy_over: all
expert_inflation: 2.0
expert_time_limit: 0.3
expert_fallback: lacam
ema_decay: 0.995
world: {distribution: grid, sizes: [8], densities: [0.1, 0.2], teams: [8], max_steps: 96, view_size: 7,
        heuristic: true, collision_system: sequential}
