# A third stage for the shipped heuristic PRIMALc (issue 5: the crowded cells of PRIMAL's test grid, all at
# 10-20% density with many agents) on denser worlds than the first two stages' 10x10 at 10% with 4 agents:
# sides 10 and 20, densities 0.1-0.3, teams of 4 and 8, each episode drawing one combination. Teams stay small
# so that the expert plans at inflation 1 as in the learning check (16 agents at 20% time out at 1 s on most
# worlds), and the labels stay those of one optimal planner: the session-9 crowd fine-tune
# (crowd-finetune-2d-heuristic-pred2.yaml) mixed in inflation-2 plans after 0.02 s and got worse everywhere.
# The expert gets 0.1 s: at 1 s the searches that ran out of time (11% of the episodes, ended there) took more
# than half of the first 6 minutes' wall time, at 314 agent-steps/s against 2,360 for the 10x10 recipe.
# Otherwise the recipe of benchmarks/learning/stage3-2d-pred2-heuristic-neighbours.yaml, PRIMAL's learning-rate
# schedule continued over the first two stages' 491,499 episodes.
# primalctl train --config THIS --init primalctl/models/shipped/primal-2d-pred2-heuristic.pt --out RUN --minutes 60
dim: 2
pred_step: 2
workers: 16
rollout: 32
lr: 0.001
lr_episode_offset: 491499
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 1.0
expert_inflation: 1.0
expert_time_limit: 0.1
ema_decay: 0.995
world: {distribution: grid, sizes: [10, 20], densities: [0.1, 0.2, 0.3], teams: [4, 8], max_steps: 64,
        heuristic: true, neighbour_goals: true}
