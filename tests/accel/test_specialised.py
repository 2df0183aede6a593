"""Kernels compiled per accelerator (traverse.specialised): each copy reaches its own
accelerator's queries only. That they return brute force's hits is the property tests'
job (accel_cast goes through these copies), and the images' (tests/raytrace)."""

import pytest

from scanray import _llvm_inline
from scanray.accel import KINDS, brute, bsphere, bvh, grid, octree, traverse
from scanray.raycaster import closest_batch
from scanray.raytrace import integrator, kernel, packets
from scanray.scene.load import default_scene
from scanray.scene.pack import pack

MODULES = {"none": brute, "bsphere": bsphere, "bvh": bvh, "grid": grid, "octree": octree}


@pytest.fixture(scope="module")
def packed():
    return pack(default_scene())


def _globals(fn):
    return fn.py_func.__globals__


@pytest.mark.parametrize("name", sorted(KINDS))
def test_copies_call_their_accelerator_only(packed, name):
    A = traverse.build(packed, name)
    rt = traverse.specialised(kernel.render_tile, A)
    assert rt is not kernel.render_tile and rt.py_func.__qualname__ == f"render_tile__{name}"
    # the parallel loop calls the tile loops by address: one kernel for every accelerator
    assert traverse.specialised(kernel.render_tiles, A) is kernel.render_tiles
    trace = _globals(rt)["trace"]
    shadow = _globals(_globals(trace)["direct_light"])["shadow_transmittance"]
    filtered = _globals(shadow)["filtered_transmittance"]
    assert trace is not integrator.trace and shadow is not integrator.shadow_transmittance
    assert filtered is not integrator.filtered_transmittance
    assert _globals(_globals(trace)["direct_light"])["filtered_transmittance"] is filtered
    # inlined by LLVM into the tile loop; the adaptive loop calls the same copy
    # through trace_call, a function of its own
    assert _llvm_inline.is_marked(trace.py_func) and _llvm_inline.is_marked(shadow.py_func)
    adaptive = traverse.specialised(kernel.render_tile_adaptive, A)
    call = _globals(_globals(adaptive)["_trace_at"])["trace_call"]
    assert call is not integrator.trace_call and _globals(call)["trace"] is trace
    assert not _llvm_inline.is_marked(call.py_func)
    mod = MODULES[name]
    # the queries themselves, as copies named for the kind that LLVM inlines
    for fn, key, query in ((trace, "closest_hit", mod.closest),
                           (filtered, "closest_hit", mod.closest),
                           (shadow, "any_hit", mod.any_hit)):
        twin = _globals(fn)[key].py_func
        assert twin.__code__ is query.py_func.__code__
        assert twin.__qualname__ == f"{query.py_func.__qualname__}__{name}"
        assert _llvm_inline.is_marked(twin) and not _llvm_inline.is_marked(query.py_func)
    # the packets: the BVH's own queries; the others call a stub that walks nothing
    if name == "bvh":
        pk = _globals(_globals(rt)["block_packets"])
        for key, query in (("closest_packet", traverse._bvh_closest_packet),
                           ("any_packet", traverse._bvh_any_packet)):
            twin = pk[key].py_func
            assert twin.__code__ is query.py_func.__code__ and _llvm_inline.is_marked(twin)
    else:
        assert _globals(rt)["block_packets"] is packets._no_packets
    # functions that never reach a query are not copied
    assert _globals(trace)["offset_scale"] is integrator.offset_scale


def test_copies_are_made_once_per_kernel_and_kind(packed):
    a, b = traverse.build(packed, "bvh"), traverse.build(packed, "grid")
    assert traverse.specialised(closest_batch, a) is traverse.specialised(closest_batch, a)
    assert traverse.specialised(closest_batch, a) is not traverse.specialised(closest_batch, b)
    assert _globals(traverse.specialised(kernel.render_tile_adaptive, a))["_trace_at"] is \
        _globals(traverse.specialised(kernel.trace_sample, a))["_trace_at"]
    assert _globals(traverse.specialised(kernel.render_tile, a))["trace"] is \
        _globals(_globals(_globals(traverse.specialised(kernel.trace_sample, a))["_trace_at"])
                 ["trace_call"])["trace"]
