# Learning check (issue 4) for PRIMALc with PRIMAL's observation, the other-agents'-goals channel filled as
# PRIMAL's code fills it (world.neighbour_goals), every DAgger episode greedy and a weight average; otherwise
# learn-2d-pred2.yaml. 2D, 10x10 at 10% density, 4 agents, small preset, 30 CPU minutes.
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.001
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 1.0
ema_decay: 0.995
world: {distribution: uniform, size: 10, density: 0.1, agents: 4, max_steps: 64, neighbour_goals: true}
