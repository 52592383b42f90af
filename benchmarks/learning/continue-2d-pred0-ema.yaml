# A second stage of benchmarks/learning/learn-2d-pred0-ema.yaml (PRIMAL's observation): the same worlds and
# losses, started with --init from session 6's run of it (30 minutes, 56,727 episodes; shipped as the default
# 2D PRIMAL in session 9: git show 23bbb6c:primalctl/models/shipped/primal-2d-pred0.pt > START.pt). --init
# starts fresh counters and a fresh optimizer, so lr and lr_adapt_coeff are set to continue PRIMAL's schedule
# where the first stage stopped: 0.001 / sqrt(1 + 5e-5 * (56727 + n)) equals 0.000511 / sqrt(1 + 1.303e-5 * n)
# at episode n of this stage.
dim: 2
pred_step: 0
workers: 16
rollout: 32
lr: 0.000511
lr_adapt_coeff: 1.303e-5
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 1.0
world: {distribution: uniform, size: 10, density: 0.1, agents: 4, max_steps: 64}
ema_decay: 0.995
