# A third stage for the shipped heuristic PRIMALc (issue 5) aimed at how its crowds fail: at 20x20, 20%, 64
# agents, 112 of 152 stuck agents stand next to an agent already on its goal (benchmarks/learning/failures.py),
# and the 10x10 worlds with 4 agents it learnt on almost never ask an agent at home to step aside. Here each
# world of 6 agents starts about a third of them (world.on_goal: 0.34, so 2 on average) on their own goal at a
# cell of another agent's shortest path, a bottleneck cell where there is one (generators.make_way_world);
# DAgger labels the expert's joint plan, in which they step aside where that is cheapest. Obstacles stay at
# 10%: at 20% a sixth to a quarter of such worlds are beyond ODrM* within 0.5 s (many cannot be solved at
# all), and session 11's denser stage (dense-stage-2d-heuristic-pred2.yaml), whose episodes were cut there,
# got worse on crowds. The expert gets 0.1 s (the worlds it solves take about a millisecond) and, where that finds
# no plan, a second search at inflation 2 (expert_fallback_inflation): in a first half-minute try, 61 of 619
# episodes were cut short without it (the states DAgger reaches with agents at home are harder than the
# starts), 2 of 281 with it, so the hard states keep their labels, bounded-suboptimal ones.
# Otherwise the recipe of benchmarks/learning/stage3-2d-pred2-heuristic-neighbours.yaml, PRIMAL's learning-rate
# schedule continued over the first two stages' 491,499 episodes. On both cores:
# OMP_NUM_THREADS=1 torchrun --standalone --nproc-per-node 2 --no-python primalctl train --config THIS \
#   --init primalctl/models/shipped/primal-2d-pred2-heuristic.pt --out RUN --minutes 45 --device cpu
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
expert_fallback_inflation: 2.0
ema_decay: 0.995
world: {distribution: uniform, size: 10, density: 0.1, agents: 6, on_goal: 0.34, max_steps: 64, heuristic: true,
        neighbour_goals: true}
