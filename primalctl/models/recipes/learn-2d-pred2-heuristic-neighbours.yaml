# The first stage of the shipped primal-2d-pred2-heuristic.pt (docs/results.md; 60 minutes, then
# continue-2d-pred2-heuristic-neighbours.yaml): PRIMALc with heuristic channels (world.heuristic: not in PRIMAL)
# and the other agents' goals channel as PRIMAL's code fills it (world.neighbour_goals). 2D, 10x10 at 10%,
# 4 agents, small preset.
# goal_clip 1.5: the goal's distance capped at 1.5 view sides, as the shipped model observes it (exported with
# the cap, chosen on validation worlds for PRIMAL's own test: docs/results.md); on these 10x10 worlds, where no
# goal lies farther than 12.7 cells of the 16.5 it allows, it never binds, and the checkpoint carries it to larger ones.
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
world: {distribution: uniform, size: 10, density: 0.1, agents: 4, max_steps: 64, heuristic: true, neighbour_goals: true,
        goal_clip: 1.5}
