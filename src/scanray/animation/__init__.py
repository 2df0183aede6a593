"""Animations: the ``[animation]`` spec (keyframes, interpolation), rendering its frames,
and assembling them into GIF / MP4 (docs/distributed.md)."""
