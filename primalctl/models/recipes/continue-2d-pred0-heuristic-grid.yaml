# continue-2d-pred0-heuristic.yaml on a grid of PRIMAL's test worlds instead of 10x10 with 4 agents: sides 10,
# 20 and 40, densities 0 to 30%, teams of 4 to 16, so that goals lie at every distance and agents meet in
# crowds. The expert is inflated ODrM* (expert_inflation 2: plans at most twice the optimal cost, found far sooner
# in crowds; at inflation 1 with one second per search an update took 90 s here), and LaCAM over PIBT where it
# finds no plan in 0.3 s (expert_fallback). The goal's distance is capped at 1.5 view sides (goal_clip), the cap
# that let the default model reach its goals on 80x80 worlds on validation worlds, so that the model sees at
# 40x40 what it will see at 160x160.
#   OMP_NUM_THREADS=1 primalctl train --config continue-2d-pred0-heuristic-grid \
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
expert_inflation: 2.0
expert_time_limit: 0.3
expert_fallback: lacam
ema_decay: 0.995
world: {distribution: grid, sizes: [10, 20, 40], densities: [0.0, 0.1, 0.2, 0.3], teams: [4, 8, 16],
        max_steps: 128, heuristic: true, collision_system: sequential, goal_clip: 1.5}
