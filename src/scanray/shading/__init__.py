"""Shading shared by both pipelines: optics, surface patterns, Whitted's local model."""
