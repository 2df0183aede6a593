"""Tiled renders: tiles traced in batches, resumable checkpoints, and tiles (or frames) as
tasks on a Dask cluster (docs/distributed.md). Every path traces through ``Job.run_tiles``."""
