# A pilot of the communication study (benchmarks/comm_study/study.yaml) that fits about 1.5 CPU hours: 2D only,
# PRIMAL against PRIMALc with pred_step 2 and 6 (beyond the view's radius 5), three seeds, no greedy prediction,
# no learning-rate sweep, 500,000 agent-steps per run, one crowded cell, unshielded.
#   python benchmarks/comm_study.py --config benchmarks/comm_study/pilot.yaml --out OUT --jobs 2
dims:
  - {dim: 2, recipe: benchmarks/comm_study/recipe-2d.yaml, pred_steps: [0, 2, 6], steps: 500000,
     sizes: [10], densities: [0.1, 0.2], teams: [4, 8], max_steps: 96, cells: ["10/0.2/8", "20/0.2/16"]}
seeds: [0, 1, 2]
greedy: []
shields: [none]
episodes: 20
eval_seed: 4242
