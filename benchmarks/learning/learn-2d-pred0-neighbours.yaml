# Learning check (issue 4), PRIMAL's observation with channel 2 filled as PRIMAL's code fills it: the goals of
# the other agents in view, clamped onto the view border when outside (world.neighbour_goals); otherwise
# learn-2d-pred0-ema.yaml. 2D, 10x10 at 10% density, 4 agents, small preset, 30 CPU minutes.
dim: 2
pred_step: 0
workers: 16
rollout: 32
lr: 0.001
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 1.0
world: {distribution: uniform, size: 10, density: 0.1, agents: 4, max_steps: 64, neighbour_goals: true}
ema_decay: 0.995
