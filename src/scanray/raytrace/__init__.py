"""Object space: the Whitted ray tracer (ray tree, sampling, the tiled render kernel)."""
