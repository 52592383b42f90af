"""The communication study: PRIMAL against PRIMALc under one recipe, one budget and the same worlds, over seeds
(``config``: what runs; ``runner``: training and evaluation, resumable; ``report``: the paper's Fig. 7 and its
claims answered)."""
