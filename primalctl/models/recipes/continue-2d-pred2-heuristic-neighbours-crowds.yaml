# NOT SHIPPED: after 80 minutes (1.56 M agent-steps) its model solved 0-30% of the crowded validation cells where the
# shipped model solves 35-100% (docs/results.md, "What did not help").
# A crowd leg for the shipped primal-2d-pred2-heuristic.pt (the model behind eval --shield none in 2D), started
# with --init from the model of continue-2d-pred2-heuristic-neighbours.yaml (git show 781e660:primalctl/models/
# shipped/primal-2d-pred2-heuristic.pt > START.pt). That model learnt on 10x10 worlds with 4 agents; PRIMAL's own
# test puts it among teams of 8-64 on sides 10-40 at up to 30% obstacles, where it falls short of PRIMAL's rate
# in the crowded cells. So this leg draws PRIMAL's test cells themselves (sides 10, 20, 40; densities 0-30%;
# teams 8-64, those that fit), with the test's step limit of 256, and steps its greedy DAgger episodes one agent
# at a time in index order (world.collision_system: sequential), as that test does: the states it labels are the
# ones the test visits. The expert is inflated ODrM* (plans at most twice the optimal cost) with LaCAM over PIBT
# where it finds no plan in 0.3 s. A gradient step every 8 steps of the 8 workers (crowds make each step large).
#   OMP_NUM_THREADS=1 primalctl train --config continue-2d-pred2-heuristic-neighbours-crowds \
#     --init START.pt --out RUN --minutes 80 --device cpu
dim: 2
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
world: {distribution: grid, sizes: [10, 20, 40], densities: [0.0, 0.1, 0.2, 0.3], teams: [8, 16, 32, 64], max_steps: 256,
        heuristic: true, neighbour_goals: true, collision_system: sequential, goal_clip: 1.5}
