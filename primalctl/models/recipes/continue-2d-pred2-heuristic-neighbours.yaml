# A second stage of primalctl/models/recipes/learn-2d-pred2-heuristic-neighbours.yaml: the same worlds and losses,
# started with --init from the first stage's model, that recipe after 60 minutes and 130,986 episodes (git
# show 94cd64b:primalctl/models/shipped/primal-2d-pred2-heuristic.pt > START.pt). --init starts fresh counters
# and a fresh optimizer, so lr and lr_adapt_coeff are set to continue PRIMAL's schedule where the first stage
# stopped: 0.001 / sqrt(1 + 5e-5 * (130986 + n)) equals 0.000364 / sqrt(1 + 6.62e-6 * n) at episode n of this
# stage.
# goal_clip 1.5: the goal's distance capped at 1.5 view sides, as the shipped model observes it (exported with
# the cap, chosen on validation worlds for PRIMAL's own test: docs/results.md); on these 10x10 worlds, where no
# goal lies farther than 12.7 cells of the 16.5 it allows, it never binds, and the checkpoint carries it to larger ones.
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.000364
lr_adapt_coeff: 6.62e-6
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 1.0
ema_decay: 0.995
world: {distribution: uniform, size: 10, density: 0.1, agents: 4, max_steps: 64, heuristic: true, neighbour_goals: true,
        goal_clip: 1.5}
