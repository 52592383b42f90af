# Fine-tuning a learning-check model (issue 5) on the worlds of PRIMAL's test grid that the target covers:
# sides 20 and 40, densities up to 0.2, teams 8 to 64. Started with --init from the shipped 2D model.
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.0005
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 0.5
expert_inflation: 2.0  # inflation 1 finds no plan within 1 s for 32 agents on 20x20 at 20%
expert_time_limit: 1.0
world: {distribution: grid, sizes: [20, 40], densities: [0.0, 0.1, 0.2], teams: [8, 16, 32, 64], max_steps: 256}
