# Fine-tuning the heuristic-channel PRIMALc learning-check model (benchmarks/learning/learn-2d-pred2-heuristic.yaml;
# world.heuristic: not in PRIMAL) for PRIMAL's test grid (issue 5): one stage on the sides, densities and teams
# of the target cells and of side 10, each episode drawing one combination where the team fits.
# Started with --init from the learning-check checkpoint. DAgger and weight average as in that recipe.
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.0005
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 2.0  # inflation 1 finds no plan within 1 s for 32 agents on 20x20 at 20%
expert_time_limit: 1.0
ema_decay: 0.995
world: {distribution: grid, sizes: [10, 20, 40], densities: [0.0, 0.1, 0.2], teams: [4, 8, 16, 32, 64],
        max_steps: 256, heuristic: true}
