# Fine-tuning the heuristic-channel learning-check model as in finetune-2d-heuristic-pred0.yaml, with the
# expert searching again at inflation 10 where inflation 2 finds no plan within 1 s, so that DAgger episodes
# in crowds go on being labelled instead of ending (issue 5). Started with --init from the learning-check
# checkpoint (benchmarks/learning/learn-2d-pred0-heuristic.yaml; world.heuristic: not in PRIMAL).
dim: 2
pred_step: 0
workers: 16
rollout: 32
lr: 0.0005
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 2.0  # inflation 1 finds no plan within 1 s for 32 agents on 20x20 at 20%
expert_time_limit: 1.0
expert_fallback_inflation: 10.0  # where inflation 2 finds no plan within 1 s (crowds), search again at 10
ema_decay: 0.995
world: {distribution: grid, sizes: [10, 20, 40], densities: [0.0, 0.1, 0.2], teams: [4, 8, 16, 32, 64],
        max_steps: 256, heuristic: true}
