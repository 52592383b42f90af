# A third stage for the shipped heuristic PRIMALc (issue 5) that mixes PRIMAL's RL back in: half of the
# episodes are A2C ones with PRIMAL's rewards (il_prob: 0.5), the other half DAgger as before. Who yields
# where two agents meet is what imitation of the expert cannot teach from the observation (docs/results.md);
# RL lets the team settle on a convention of its own. Teams of 8 on the learning check's 10x10 worlds at 10%,
# so that meetings are common and the expert still plans (0.1 s, then inflation 2 where that finds nothing).
# Otherwise benchmarks/learning/stage3-2d-pred2-heuristic-neighbours.yaml, PRIMAL's learning-rate schedule
# continued over the first two stages' 491,499 episodes. On both cores:
# OMP_NUM_THREADS=1 torchrun --standalone --nproc-per-node 2 --no-python primalctl train --config THIS \
#   --init primalctl/models/shipped/primal-2d-pred2-heuristic.pt --out RUN --minutes 18 --device cpu
# Session 12 (docs/results.md). Without critic_warmup the training success fell
# from 100% to 63% in 45 updates: the shipped model's value head was never trained (value loss 181 at the
# start). With critic_warmup: 60 it held at 97-98% through the warm-up, but the value loss had only fallen to
# about 148, and success fell to 73-87% once the policy term came back. With critic_warmup: 150 at
# critic_warmup_lr: 0.05 (as here) it held at 96-97% after the warm-up.
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.001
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
world: {distribution: uniform, size: 10, density: 0.1, agents: 8, max_steps: 64, heuristic: true,
        neighbour_goals: true}
