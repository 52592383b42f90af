# The second-last leg of the shipped primal-3d-pred2-heuristic-view11.pt (62 minutes on one core, from the model of
# learn-3d-pred2-heuristic-view11.yaml: git show 8de1347:primalctl/models/shipped/primal-3d-pred2-heuristic-view11.pt),
# for PRIMAL's own test (eval --shield none, where it is the 3D model): the cubes
# grow from 8-16 to 8-24 and the teams from 4-8 to 4-32, so that goals lie farther and agents meet in crowds
# as on the test cubes of side 16 and 32; its greedy DAgger episodes step one agent at a time in index order
# (world.collision_system: sequential), as that test does; the goal's distance is capped at 1.5 view sides
# (goal_clip), as in the 2D grid leg. The expert is inflated ODrM* (plans at most twice the optimal cost, found
# far sooner in crowds) with LaCAM over PIBT where it finds no plan in 0.3 s. Half the first leg's rate.
#   OMP_NUM_THREADS=1 primalctl train --config continue-3d-pred2-heuristic-view11-grid \
#     --init primalctl/models/shipped/primal-3d-pred2-heuristic-view11.pt --out RUN --minutes M --device cpu
dim: 3
pred_step: 2
workers: 8
rollout: 32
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
world: {distribution: grid, sizes: [8, 16, 24], densities: [0.0, 0.1, 0.2], teams: [4, 8, 16, 32], max_steps: 128,
        view_size: 11, heuristic: true, collision_system: sequential, goal_clip: 1.5}
