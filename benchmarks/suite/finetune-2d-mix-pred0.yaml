# Fine-tuning 2D PRIMAL (issue 5), second stage: the side-10 worlds and the small teams that the first
# stage (finetune-2d-pred0.yaml: sides 20 and 40, teams 8 to 64) left out and got worse on, back in the draw.
# Each episode draws a side, a density and a team among the combinations where the team fits (no 64 agents
# on side 10, as in PRIMAL's test grid). Started with --init from the first stage's checkpoint.
dim: 2
pred_step: 0
workers: 16
rollout: 32
lr: 0.0005
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 0.5
expert_inflation: 2.0  # inflation 1 finds no plan within 1 s for 32 agents on 20x20 at 20%
expert_time_limit: 1.0
world: {distribution: grid, sizes: [10, 20, 40], densities: [0.0, 0.1, 0.2], teams: [4, 8, 16, 32, 64],
        max_steps: 256}
