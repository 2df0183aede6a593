"""Scenes: the plain model, loading with validation, the built-in scenes and packing."""
