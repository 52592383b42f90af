# PRIMAL's own recipe: the built-in defaults of TrainConfig (docs/training.md). PRIMAL's world distribution
# (sides 10, 40 and 70; density on [0, 0.5] with mode 0.33; 8 agents), A2C with half of the episodes imitation
# of the ODrM* expert (il_prob 0.5, replayed demonstrations), PRIMAL's rewards and learning-rate schedule.
# `primalctl train --config primal`; no shipped model was trained with it.
{}
