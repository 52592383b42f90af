# Fine-tuning the default 2D PRIMAL (PRIMAL's observation; learn-2d-pred0-ema.yaml after 30 minutes) for far
# goals (issue 5): sides 10, 20 and 40 at densities up to 0.2 with small teams only (4 and 8 agents), so that
# the expert plans at inflation 1 as in the learning check and the labels stay those of one optimal planner
# (the earlier fine-tunes, finetune-2d-*.yaml, drew teams up to 64 at inflation 2). Each episode draws one
# combination. Started with --init from session 6's run (git show
# 23bbb6c:primalctl/models/shipped/primal-2d-pred0.pt > START.pt). DAgger and weight average as in that recipe.
dim: 2
pred_step: 0
workers: 16
rollout: 32
lr: 0.0005
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 1.0
ema_decay: 0.995
world: {distribution: grid, sizes: [10, 20, 40], densities: [0.0, 0.1, 0.2], teams: [4, 8], max_steps: 256}
