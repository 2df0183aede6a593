"""Python's cyclic garbage collector paused while a big scene is built.

Parsing, validating and packing a scene of 100,000 objects allocates millions of small
containers; every 700 of them the collector walks all the live ones (the parsed tables
included), which is most of the time spent. Measured on spheres-100,000 (10 MB of TOML):
validation 2.9 s -> 0.9 s, packing 2.0 s -> 0.6 s. The structures built are not cycles, so
nothing piles up; collection resumes when the block ends.

What the block built is kept (the scene), so the first collection after it would only walk
those millions of objects once more to find them alive (0.19 s of loading and packing
spheres-100,000); they are moved straight to the oldest generation instead, as if they had
survived it (``gc.freeze`` then ``gc.unfreeze``), where a full collection still looks at
them later. Skipped when something else keeps objects frozen (a forking server's).
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def gc_paused() -> Iterator[None]:
    """``with gc_paused():`` no cyclic collection inside (restored after, if it was on)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            if gc.get_freeze_count() == 0:
                gc.freeze()
                gc.unfreeze()
            gc.enable()
