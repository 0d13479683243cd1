"""Grids, profiles and the job runner: the top layer, above `mave/` and `baselines/`."""
