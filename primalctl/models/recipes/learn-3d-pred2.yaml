# The recipe of the shipped primal-3d-pred2.pt (docs/results.md): PRIMALc, 3D, 8x8x8 at 10%, 4 agents, small
# preset with a 7^3 view, 30 CPU minutes (benchmarks/learning/run.sh 3 2); `primalctl train --dim 3 --pred-step 2`
# runs it. One gradient step every 4 steps of the 16 workers (512 agent-steps per step): gradient steps, not
# samples, bound learning here: 10 minutes on one thread solve 93% of validation worlds under PRIMAL's protocol,
# against 2% and 63% with a step every 32 and 8 steps (docs/results.md, 3D).
dim: 3
pred_step: 2
workers: 16
rollout: 4
lr: 0.001
grad_clip: 40.0
il_prob: 1.0
il_mode: dagger
dagger_greedy: 0.5
expert_inflation: 1.0
expert_time_limit: 1.0
world: {distribution: uniform, size: 8, density: 0.1, agents: 4, max_steps: 64, view_size: 7}
