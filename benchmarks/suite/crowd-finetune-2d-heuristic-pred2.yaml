# Fine-tuning the shipped heuristic-channel PRIMALc (primalctl/models/shipped/primal-2d-pred2-heuristic.pt,
# trained on 10x10 worlds with 4 agents) on crowded 10x10 worlds: teams of 4, 8 and 16 at densities 0-0.2,
# each episode drawing one combination (issue 5: the crowded cells of PRIMAL's test grid). Small worlds keep
# the episodes short, unlike the earlier fine-tunes on sides 10-40. The expert as in
# crowd-2d-heuristic-pred2.yaml: inflation 1 for 0.02 s, then inflation 2.
# primalctl train --config THIS --init primalctl/models/shipped/primal-2d-pred2-heuristic.pt --out RUN --minutes 30
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.0005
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
