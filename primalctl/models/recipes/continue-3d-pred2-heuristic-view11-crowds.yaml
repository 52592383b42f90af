# The last two legs of the shipped primal-3d-pred2-heuristic-view11.pt, both on one core: 70 minutes from the model
# of continue-3d-pred2-heuristic-view11-grid.yaml (git show 2f3570c:primalctl/models/shipped/primal-3d-pred2-heuristic-view11.pt),
# then 85 minutes with --seed 7 from that leg's model (git show cc9ea89:primalctl/models/shipped/primal-3d-pred2-heuristic-view11.pt),
# for PRIMAL's own test on the cubes of side 16 and 32 (eval --dim 3 --shield none): the teams of 16, 32 and 64 that
# test meets, on cubes of 16, 24 and 32 at 10% and 20%, with the test's step limit of 256; as the grid leg, greedy
# DAgger under PRIMAL's sequential protocol, inflated ODrM* with LaCAM where it finds no plan in 0.3 s, goal cap 1.5.
# A gradient step every 8 steps of the 8 workers (crowds make each step large: about 2,600 agent-steps).
#   OMP_NUM_THREADS=1 primalctl train --config continue-3d-pred2-heuristic-view11-crowds \
#     --init primalctl/models/shipped/primal-3d-pred2-heuristic-view11.pt --out RUN --minutes 85 --device cpu --seed 7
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
world: {distribution: grid, sizes: [16, 24, 32], densities: [0.1, 0.2], teams: [16, 32, 64], max_steps: 256,
        view_size: 11, heuristic: true, collision_system: sequential, goal_clip: 1.5}
