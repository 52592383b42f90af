# A third stage of benchmarks/learning/learn-2d-pred2-heuristic-neighbours.yaml: the same worlds and losses,
# started with --init from the shipped primalctl/models/shipped/primal-2d-pred2-heuristic.pt (session 10: that
# recipe for 60 minutes, 130,986 episodes, then continue-2d-pred2-heuristic-neighbours.yaml for 120 minutes,
# 360,513 episodes). lr_episode_offset counts those 491,499 episodes into PRIMAL's schedule, so the three
# stages together follow 0.001 / sqrt(1 + 5e-5 x episodes).
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.001
lr_episode_offset: 491499
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 1.0
ema_decay: 0.995
world: {distribution: uniform, size: 10, density: 0.1, agents: 4, max_steps: 64, heuristic: true, neighbour_goals: true}
