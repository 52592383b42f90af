# A third stage for the shipped heuristic PRIMALc (issue 5) that gives RL the signal its crowds lack. Where the
# shipped model fails (20x20 at 20% with 64 agents) agents already on their goals stand in the others' way
# (docs/results.md), and nothing in the paper's rewards (Table 1) asks them to move: staying home costs 0.
# PRIMAL's own code charges an agent that stays on its goal while it blocks another agent in its view (BLOCKING_COST,
# -1 per agent blocked); rewards.blocking is that penalty (charged once per step however many it blocks).
# The worlds are the make-way stage's (make-way-stage-2d-heuristic-pred2.yaml: 6 agents on 10x10 at 10%, about a
# third starting home on another agent's shortest path), so the penalty fires often; half of the episodes are A2C
# with it (il_prob: 0.5), half DAgger as before, with the critic warm-up of rl-stage-2d-heuristic-pred2.yaml (the
# shipped value head never trained). PRIMAL's learning-rate schedule continued over the first two stages' 491,499
# episodes. Session 14: at blocking -1.0 and lr 0.001 the training success held at 95-99% through the warm-up and
# fell to 29% within 11 updates of its end, then swung between 4% and 74% (entropy up from 0.24 to 0.9): killed at
# 13 minutes. Here the penalty is -0.5 (as waiting off the goal) and the rate half: it held at 85-100% for 500
# updates, then collapsed the same way at 31 minutes (and at 24 in a repeat of 25 minutes). The repeat's 20-minute
# checkpoint, sampled at T 0.5, scored 79% on the 7 validation cells of seed 777 against the shipped model's 87%
# (docs/results.md, "RL with PRIMAL's blocking penalty"). Not shipped. On both cores:
# OMP_NUM_THREADS=1 torchrun --standalone --nproc-per-node 2 --no-python primalctl train --config THIS \
#   --init primalctl/models/shipped/primal-2d-pred2-heuristic.pt --out RUN --minutes 25 --device cpu
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.0005
lr_episode_offset: 491499
grad_clip: 40.0
il_prob: 0.5
critic_warmup: 150
critic_warmup_lr: 0.05
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 0.1
expert_fallback_inflation: 2.0
ema_decay: 0.995
# every 5-minute checkpoint kept in RUN/checkpoints/ (session 14 copied them out by hand; training does not depend on it)
keep_checkpoints: true
rewards: {blocking: -0.5}
world: {distribution: uniform, size: 10, density: 0.1, agents: 6, on_goal: 0.34, max_steps: 64, heuristic: true,
        neighbour_goals: true}
