# The clock-rotated PIBT expert imitated by the shipped 3D PRIMALc on PRIMAL's 3D test cells (issue 41):
# continue-3d-pred2-heuristic-view11-crowds.yaml with dagger_expert: pibt, the priority and clock channels, no valid loss.
#   OMP_NUM_THREADS=1 primalctl train --config benchmarks/learning/legs/clock-pibt-3d/source.yaml \
#     --init primalctl/models/shipped/primal-3d-pred2-heuristic-view11.pt --out RUN --minutes 60 --device cpu --seed 21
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
dagger_expert: pibt
ema_decay: 0.995
loss: {valid: 0.0}
world: {distribution: grid, sizes: [16, 24, 32], densities: [0.1, 0.2], teams: [16, 32, 64], max_steps: 256,
        view_size: 11, heuristic: true, collision_system: sequential, goal_clip: 1.5, priority: true, clock: 5}
