"""Baselines built on the shared core in `mave/`."""
