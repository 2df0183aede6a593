"""Radiosity: progressive refinement with hemicubes drawn by scanray's own rasteriser
(docs/radiosity.md). mesh -> hemicube -> solve -> display; render.render_radiosity ties them."""
