# The communication study's 2D recipe (benchmarks/comm_study.py): every arm trains from random weights with the
# imitation of the grid recipe that generalises (continue-2d-pred0-heuristic-grid.yaml: DAgger of inflated ODrM*,
# LaCAM over PIBT where ODrM* finds no plan in 0.3 s, PRIMAL's sequential protocol, the goal's distance capped at
# 1.5 view sides), heuristic channels and the other agents' goals as PRIMAL fills them. The study replaces the
# worlds with its own crowded grid and sets pred_step, prediction, lr and seed per arm.
dim: 2
pred_step: 2
workers: 16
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
world: {distribution: grid, sizes: [10], densities: [0.1, 0.2], teams: [4, 8], max_steps: 96,
        heuristic: true, neighbour_goals: true, collision_system: sequential, goal_clip: 1.5}
