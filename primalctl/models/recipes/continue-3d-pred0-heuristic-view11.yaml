# The second and third stages of the shipped primal-3d-pred0-heuristic-view11.pt (docs/results.md): the first stage's recipe
# (learn-3d-pred0-heuristic-view11.yaml) continued from its model, with its greedy DAgger episodes acting as
# `eval --shield none` does (dagger_greedy_over: all: the argmax over every action, a refused move standing
# still), so that the expert labels the states where the unshielded network walks into walls; the learning
# rate continues the first stage's schedule (lr_episode_offset: its 3,326 episodes). On the two cores:
#   OMP_NUM_THREADS=1 torchrun --standalone --nproc-per-node 2 --no-python primalctl train \
#     --config primalctl/models/recipes/continue-3d-pred0-heuristic-view11.yaml --init STAGE1/checkpoint.pt \
#     --out RUN --minutes M --device cpu
# (stage 2: --init stage 1's model, 47 minutes; stage 3: --init stage 2's, 70 minutes, --seed 3)
dim: 3
pred_step: 0
workers: 8
rollout: 32
lr: 0.001
lr_episode_offset: 3326
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
dagger_greedy_over: all
expert_inflation: 1.0
expert_time_limit: 1.0
ema_decay: 0.995
world: {distribution: grid, sizes: [8, 12, 16], densities: [0.0, 0.1, 0.2], teams: [4, 8], max_steps: 96, view_size: 11, heuristic: true}
