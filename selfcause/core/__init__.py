"""What every layer shares, nothing of the model: constants, checked numbers, paths, atomic files, locks."""
