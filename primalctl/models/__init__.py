"""PRIMAL / PRIMALc networks, the PRIMALc prediction phase, training, checkpoints and policies."""
