"""Evolution: the run specification, the GA and CMA-ES, the loop, run folders, the paper's protocol."""
