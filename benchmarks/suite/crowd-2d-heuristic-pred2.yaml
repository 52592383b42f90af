# 2D PRIMALc with heuristic channels (world.heuristic: not in PRIMAL) and PRIMAL's neighbours' goals, trained
# from scratch on 10x10 worlds only but with crowds: teams of 4, 8 and 16 at densities 0-0.2 (each episode
# draws one combination), for the crowded cells of PRIMAL's test grid (issue 5). Otherwise the recipe of
# benchmarks/learning/learn-2d-pred2-heuristic-neighbours.yaml; the expert searches at inflation 1 for 0.02 s and,
# where that finds no plan (16 agents on 10x10 at 10% or more), once more at inflation 2.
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
expert_time_limit: 0.02
expert_fallback_inflation: 2.0
ema_decay: 0.995
world: {distribution: grid, sizes: [10], densities: [0.0, 0.1, 0.2], teams: [4, 8, 16], max_steps: 64,
        heuristic: true, neighbour_goals: true}
