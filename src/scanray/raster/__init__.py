"""The image-space pipeline: tessellate -> transform -> clip (homogeneous) -> cull -> bin ->
scan-convert into a z-buffer (or painter's order) -> deferred Whitted local shading with
shadow z-buffers. Entry point: :func:`scanray.raster.pipeline.render_raster`.
"""
