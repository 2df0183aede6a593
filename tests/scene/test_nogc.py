"""The collector paused while a big scene is built (scene/nogc.py): restored after, nothing
left frozen, and garbage made inside still collected."""

import gc
import weakref

import pytest

from scanray.scene.nogc import gc_paused


class Node:
    pass


def test_restores_collection_and_leaves_nothing_frozen():
    assert gc.isenabled()
    with gc_paused():
        assert not gc.isenabled()
        kept = [[i] for i in range(10_000)]
    assert gc.isenabled()
    assert gc.get_freeze_count() == 0
    assert len(kept) == 10_000


def test_a_cycle_made_inside_is_still_collected():
    with gc_paused():
        a, b = Node(), Node()
        a.other, b.other = b, a
        ref = weakref.ref(a)
    del a, b
    assert ref() is not None  # only a cycle: reference counting cannot free it
    gc.collect()
    assert ref() is None


def test_leaves_objects_frozen_by_someone_else_frozen():
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        with gc_paused():
            pass
        assert gc.get_freeze_count() == frozen
    finally:
        gc.unfreeze()


def test_an_error_inside_still_restores_collection():
    with pytest.raises(ValueError), gc_paused():
        raise ValueError("bad scene")
    assert gc.isenabled()
