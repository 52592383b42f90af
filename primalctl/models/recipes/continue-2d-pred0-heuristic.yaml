# A second leg of learn-2d-pred0-heuristic.yaml (the shipped primal-2d-pred0-heuristic.pt, eval's default model),
# started with --init from that model: the same worlds, with the greedy DAgger episodes acting exactly as
# `eval --shield none` tests (dagger_greedy_over: all, world.collision_system: sequential: PRIMAL's protocol), so
# that the expert labels the states the unshielded test reaches (DAgger: Ross et al. 2011). The learning rate
# continues the first leg's schedule (lr_episode_offset: its 54,091 episodes). One thread:
#   OMP_NUM_THREADS=1 primalctl train --config continue-2d-pred0-heuristic \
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
ema_decay: 0.995
world: {distribution: uniform, size: 10, density: 0.1, agents: 4, max_steps: 64, heuristic: true,
        collision_system: sequential}
