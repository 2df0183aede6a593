"""Radiosity: progressive refinement with hemicubes drawn by scanray's own rasteriser
(docs/radiosity.md). mesh -> hemicube -> solve -> display; render ties them
(the renderer kind "radiosity" in scanray/renderer.py)."""
