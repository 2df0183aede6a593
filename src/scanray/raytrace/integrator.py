"""The Whitted ray tree (the lecture's "intersection tree") of one camera ray, iterative
with an explicit stack.

    I = ka C Ia + sum over visible lights [kd C (L.N) + ks (R.V)^n] Il + kr I_r + kt I_t

(Whitted 1980, "An improved illumination model for shaded display", CACM 23(6).) Every ray
carries the product of the kr / kt factors above it (its weight), so the pixel is the sum
of weight x local colour over the tree, which is what ``scanray explain`` prints. A ray
whose weight falls below the cut-off, or at ``max_depth``, spawns no children.
"""

import math

import numpy as np

from scanray import stats
from scanray._jit import jit
from scanray.accel.traverse import any_hit, closest_hit
from scanray.geometry.vec import dot, madd
from scanray.radiosity.hybrid import radiosity_at
from scanray.raytrace import record as R
from scanray.raytrace.settings import (
    SET_AMBIENT,
    SET_BACKGROUND,
    SET_CULL,
    SET_CUTOFF,
    SET_LIGHT_SAMPLES,
    SET_MAX_DEPTH,
    SET_TRANSMISSIVE,
)
from scanray.raytrace.surface import surface_at
from scanray.scene import layout as L
from scanray.shading.emitters import sample_emitter, scramble_keys
from scanray.shading.lights import light_at, light_count, light_sample_at
from scanray.shading.optics import reflect, refract
from scanray.shading.pattern import surface_color
from scanray.shading.sky import sky_color
from scanray.shading.whitted import finish_terms, interior_fade, opacity
from scanray.tolerances import ORIGIN_OFFSET_ABS, ORIGIN_OFFSET_REL

#: Stack rows per unit of max_depth: each popped ray pushes at most two children.
STACK_PER_DEPTH = 2
#: A filtered shadow ray crosses at most this many transmissive surfaces.
MAX_SHADOW_CROSSINGS = 64


@jit
def offset_scale(p):
    """Distance to step a new ray's origin off the surface at p (scaled to |p|)."""
    m = max(abs(p[0]), abs(p[1]), abs(p[2]))
    return max(ORIGIN_OFFSET_ABS, ORIGIN_OFFSET_REL * m)


@jit(inline="llvm")
def shadow_transmittance(A, S, st, o, l, tmax, cnt):
    """Light let through along the shadow ray (o, l) up to tmax, and the first blocker.

    Opaque blockers stop it (any-hit, early exit). With transmissive materials in the scene
    each transmissive surface crossed multiplies the light by kt * C (POV-Ray's filtered
    shadows), found by successive closest hits along the same ray.
    """
    cnt[stats.RAYS_SHADOW] += 1
    blk = any_hit(A, S, o, l, 0.0, tmax, st[SET_TRANSMISSIVE] > 0.0, cnt)
    if blk >= 0:
        return (0.0, 0.0, 0.0), blk
    return filtered_transmittance(A, S, st, o, l, tmax, cnt)


@jit(inline="llvm")
def filtered_transmittance(A, S, st, o, l, tmax, cnt):
    """:func:`shadow_transmittance` of a shadow ray no opaque blocker stops (found by its
    own any-hit, or by a packet's): (1, 1, 1), or with transmissive materials in the scene
    what their surfaces let through; and the first of them."""
    tr = (1.0, 1.0, 1.0)
    first = -1
    if st[SET_TRANSMISSIVE] > 0.0:
        M = S[L.S_MAT]
        tcur = 0.0
        t_in = 0.0
        for _ in range(MAX_SHADOW_CROSSINGS):
            t, pid, u, v = closest_hit(A, S, o, l, tcur, tmax, False, cnt)
            if pid < 0:
                break
            if first < 0:
                first = pid
            mi = S[L.S_PRIM_MAT][pid]
            tcur = t
            if M[mi, L.MAT_CASTS] <= 0.0:
                continue  # POV-Ray's no_shadow: invisible to shadow rays
            p, ng, ns, uv = surface_at(S, pid, o, l, t, u, v)
            c = surface_color(S, mi, p, uv)
            kt = M[mi, L.MAT_KT]
            if M[mi, L.MAT_EXT] == 0.0:
                tr = (tr[0] * kt * c[0], tr[1] * kt * c[1], tr[2] * kt * c[2])
            else:
                # POV-Ray: each crossing lets through filter * C + transmit (and kt C)
                ft = M[mi, L.MAT_FILTER] + kt
                tt = M[mi, L.MAT_TRANSMIT]
                tr = (tr[0] * (ft * c[0] + tt), tr[1] * (ft * c[1] + tt),
                      tr[2] * (ft * c[2] + tt))
            if dot(l, ng) < 0.0:
                t_in = t
            elif M[mi, L.MAT_FADE_POW] > 0.0:
                fade = interior_fade(M, mi, t - t_in)  # leaving: the path inside fades
                tr = (tr[0] * fade, tr[1] * fade, tr[2] * fade)
            if max(tr[0], tr[1], tr[2]) <= 0.0:
                break
    return tr, first


@jit(inline="always")
def direct_light(A, S, st, p_out, ng, ns, view, c, mi, n_lights, n_emitters, hybrid, rec,
                 nrec, row, depth, w, known, blocked, cnt):
    """Whitted's sum over the lights a shadow ray reaches, at the point p_out (just off the
    surface) with geometric normal ng and shading normal ns, both facing the viewer: the
    first n_lights light rows (an area light's grid of lights each), then n_emitters
    emitters as area lights (light_samples shadow rays each). With ``hybrid`` the diffuse
    terms are left to the radiosity solution. ``known`` / ``blocked`` (uint64, bit li light
    li): the one-light rows whose shadow ray from this point was already tested, in a
    packet (:mod:`scanray.raytrace.packets`), and of those the ones an opaque blocker
    stops. Returns (diffuse rgb, specular rgb, the record count). Inlined into
    ``trace``: as a call (it passes the scene tuple and a dozen values) the 720p Whitted
    render took 48% longer on one thread (0.424 s against 0.286 s before the area
    lights); inlined, 6% (0.315 s), for ~5 s more of compiling."""
    M = S[L.S_MAT]
    lights = S[L.S_LIGHTS]
    emitters = S[L.S_EMITTERS]
    n_ls = int(st[SET_LIGHT_SAMPLES])
    diff = (0.0, 0.0, 0.0)
    spec = (0.0, 0.0, 0.0)
    for li in range(n_lights):
        # an area light is n_sub point lights sharing its colour; others are one
        n_sub = light_count(lights[li])
        share = 1.0 / n_sub
        seen = 0.0
        # POV-Ray's default area light shades from its centre; its lights only shadow
        centre_shaded = n_sub > 1 and lights[li, L.LIGHT_AREA_ILLUM] <= 0.0
        cdir = (0.0, 0.0, 0.0)
        catten = 0.0
        if centre_shaded:
            cdir, _, catten = light_at(lights[li], p_out)
        for k in range(n_sub):
            ldir, dist, atten = light_sample_at(lights[li], p_out, k)
            if dot(ng, ldir) <= 0.0:
                continue  # behind the surface (or at the light): no shadow ray needed
            srow = -1
            if rec.shape[0] > 0 and n_sub == 1:
                srow = _record(rec, nrec, R.RAY_SHADOW, row, depth + 1, p_out, ldir, w)
                if srow >= 0:
                    nrec += 1
            if lights[li, L.LIGHT_SHADOWLESS] > 0.0:
                tr, blk = (1.0, 1.0, 1.0), -1
            elif li < 64 and known >> np.uint64(li) & _ONE:
                if blocked >> np.uint64(li) & _ONE:
                    tr, blk = (0.0, 0.0, 0.0), -1
                else:
                    tr, blk = filtered_transmittance(A, S, st, p_out, ldir, dist, cnt)
            else:
                tr, blk = shadow_transmittance(A, S, st, p_out, ldir, dist, cnt)
            if srow >= 0:
                rec[srow, R.REC_LIGHT] = li
                rec[srow, R.REC_PID] = blk
                rec[srow, R.REC_T] = dist
                _put3(rec, srow, R.REC_TRANSMIT, tr)
            if tr[0] + tr[1] + tr[2] <= 0.0:
                continue
            seen += (tr[0] + tr[1] + tr[2]) / 3.0
            if centre_shaded:
                ldir = cdir
                atten = catten
            atten *= share
            il = (lights[li, L.LIGHT_COLOR] * tr[0] * atten,
                  lights[li, L.LIGHT_COLOR + 1] * tr[1] * atten,
                  lights[li, L.LIGHT_COLOR + 2] * tr[2] * atten)
            dif, spe = finish_terms(ns, view, ldir, c, M, mi, il)
            if lights[li, L.LIGHT_NO_HIGHLIGHTS] > 0.0:
                spe = (0.0, 0.0, 0.0)
            diff, spec = _add_terms(diff, spec, dif, spe, hybrid)
        if rec.shape[0] > 0 and n_sub > 1:
            nrec = _record_area(rec, nrec, row, depth, p_out, w, li,
                                lights[li, L.LIGHT_POS:L.LIGHT_POS + 3], seen / n_sub)
    # each emitter as an area light: n_ls shadow rays to points on it
    for e in range(n_emitters):
        s1, s2 = scramble_keys(p_out, e)
        seen = 0.0
        for k in range(n_ls):
            ldir, dist, scale = sample_emitter(S, e, k, n_ls, s1, s2, p_out)
            if scale <= 0.0 or dot(ng, ldir) <= 0.0:
                continue
            # stop short of the emitter's own surface at the sample
            tmax = dist - offset_scale(madd(p_out, ldir, dist))
            if tmax <= 0.0:
                continue
            tr, blk = shadow_transmittance(A, S, st, p_out, ldir, tmax, cnt)
            if tr[0] + tr[1] + tr[2] <= 0.0:
                continue
            seen += (tr[0] + tr[1] + tr[2]) / 3.0
            il = (emitters[e, L.EMITTER_RADIANCE] * tr[0] * scale,
                  emitters[e, L.EMITTER_RADIANCE + 1] * tr[1] * scale,
                  emitters[e, L.EMITTER_RADIANCE + 2] * tr[2] * scale)
            dif, spe = finish_terms(ns, view, ldir, c, M, mi, il)
            diff, spec = _add_terms(diff, spec, dif, spe, hybrid)
        if rec.shape[0] > 0:
            nrec = _record_area(rec, nrec, row, depth, p_out, w, lights.shape[0] + e,
                                emitters[e, L.EMITTER_CENTROID:L.EMITTER_CENTROID + 3],
                                seen / n_ls)
    return diff, spec, nrec


@jit(inline="always")
def _add_terms(diff, spec, dif, spe, hybrid):
    """The running sums of the diffuse and specular terms with one light's added (its
    diffuse left out in the hybrid, where the radiosity solution has it)."""
    if not hybrid:
        diff = (diff[0] + dif[0], diff[1] + dif[1], diff[2] + dif[2])
    return diff, (spec[0] + spe[0], spec[1] + spe[1], spec[2] + spe[2])


#: ``trace``'s ``first`` when the camera ray is still to be traced
UNKNOWN = (math.inf, -2, 0.0, 0.0, np.uint64(0), np.uint64(0))
_ONE = np.uint64(1)


@jit(inline="always")
def hit_frame(S, pid, o, d, t, u, v):
    """The surface at a hit of ray (o, d) (two-phase hit): point p, geometric and shading
    normals both facing the ray (two-sided shading), uv, whether the ray enters, the
    origin offset eps and the point p_out just off the surface on the ray's side."""
    p, ng, ns, uv = surface_at(S, pid, o, d, t, u, v)
    entering = dot(d, ng) < 0.0
    if not entering:
        ng = (-ng[0], -ng[1], -ng[2])
        ns = (-ns[0], -ns[1], -ns[2])
    if dot(ns, d) > 0.0:
        ns = ng  # interpolated normal faces away from the viewer: fall back
    eps = offset_scale(p)
    return p, ng, ns, uv, entering, eps, madd(p, ng, eps)


@jit(inline="always")
def _push(stk_f, stk_i, sp, o, d, w, kind, depth, parent):
    """Push a ray (origin, direction, weight, kind, depth, parent record row); new top."""
    for k in range(3):
        stk_f[sp, k] = o[k]
        stk_f[sp, 3 + k] = d[k]
        stk_f[sp, 6 + k] = w[k]
    stk_i[sp, 0] = kind
    stk_i[sp, 1] = depth
    stk_i[sp, 2] = parent
    return sp + 1


@jit
def _record(rec, n, kind, parent, depth, o, d, w):
    """Start a record row for a ray; returns its index (or -1 when not recording/full)."""
    if n >= rec.shape[0]:
        return -1
    for k in range(R.REC_N):
        rec[n, k] = 0.0
    rec[n, R.REC_KIND] = kind
    rec[n, R.REC_PARENT] = parent
    rec[n, R.REC_DEPTH] = depth
    for k in range(3):
        rec[n, R.REC_ORIGIN + k] = o[k]
        rec[n, R.REC_DIR + k] = d[k]
        rec[n, R.REC_WEIGHT + k] = w[k]
    rec[n, R.REC_PID] = -1
    rec[n, R.REC_T] = math.inf
    return n


@jit
def _record_area(rec, nrec, row, depth, p, w, light, centre, seen):
    """One shadow record for all the rays to an area light or emitter ``light`` (index
    past the light rows for an emitter): toward its centre, ``seen`` the share that got
    through. Returns the new record count."""
    cx = centre[0] - p[0]
    cy = centre[1] - p[1]
    cz = centre[2] - p[2]
    cd = math.sqrt(cx * cx + cy * cy + cz * cz)
    if cd <= 0.0:
        return nrec
    srow = _record(rec, nrec, R.RAY_SHADOW, row, depth + 1, p, (cx / cd, cy / cd, cz / cd), w)
    if srow < 0:
        return nrec
    rec[srow, R.REC_LIGHT] = light
    rec[srow, R.REC_T] = cd
    rec[srow, R.REC_AREA] = 1.0
    _put3(rec, srow, R.REC_TRANSMIT, (seen, seen, seen))
    return nrec + 1


@jit
def _put3(rec, row, col, v):
    if row >= 0:
        rec[row, col] = v[0]
        rec[row, col + 1] = v[1]
        rec[row, col + 2] = v[2]


@jit(inline="llvm")
def trace(A, S, st, o0, d0, first, stk_f, stk_i, rec, cnt):
    """Colour of the camera ray (o0, d0) and its primary-hit AOVs.

    ``first``: (t, pid, u, v, known, blocked), the camera ray's closest hit and the shadow
    answers at it where a packet found them (:mod:`scanray.raytrace.packets`; the same
    answers as the ray's own queries, bit for bit), or :data:`UNKNOWN` (pid -2).

    Inlined by LLVM where it is called (the render kernel's one call site): as a call,
    the scene tuple (~40 arrays, ~300 machine words) was copied for every camera sample,
    and the 1080p Whitted render took 0.42 s against 0.24 s inlined (2 threads).
    :func:`trace_call` is the call, for the callers that trace at several sites.

    stk_f : (m, 9) float64 scratch stack (origin, direction, weight)
    stk_i : (m, 3) int64 scratch stack (ray kind, depth, parent record row)
    rec   : (k, REC_N) float64, rows written per ray when k > 0 (``explain``)
    Returns (rgb, t, pid, normal, albedo, tree_depth, n_records).
    """
    max_depth = int(st[SET_MAX_DEPTH])
    cutoff = st[SET_CUTOFF]
    cull = st[SET_CULL] > 0.0
    bg = (st[SET_BACKGROUND], st[SET_BACKGROUND + 1], st[SET_BACKGROUND + 2])
    amb = (st[SET_AMBIENT], st[SET_AMBIENT + 1], st[SET_AMBIENT + 2])
    sky = S[L.S_SKY]
    M = S[L.S_MAT]
    lights = S[L.S_LIGHTS]
    emitters = S[L.S_EMITTERS]
    r = 0.0
    g = 0.0
    b = 0.0
    t_primary = math.inf
    pid_primary = -1
    n_primary = (0.0, 0.0, 0.0)
    alb_primary = (0.0, 0.0, 0.0)
    tree_depth = 0
    nrec = 0
    sp = _push(stk_f, stk_i, 0, o0, d0, (1.0, 1.0, 1.0), R.RAY_PRIMARY, 0, -1)
    while sp > 0:
        # pop the next ray of the tree; count it and start its record row
        sp -= 1
        o = (stk_f[sp, 0], stk_f[sp, 1], stk_f[sp, 2])
        d = (stk_f[sp, 3], stk_f[sp, 4], stk_f[sp, 5])
        w = (stk_f[sp, 6], stk_f[sp, 7], stk_f[sp, 8])
        kind = stk_i[sp, 0]
        depth = stk_i[sp, 1]
        parent = stk_i[sp, 2]
        if kind == R.RAY_PRIMARY:
            cnt[stats.RAYS_PRIMARY] += 1
        elif kind == R.RAY_REFLECTED:
            cnt[stats.RAYS_REFLECTED] += 1
        else:
            cnt[stats.RAYS_REFRACTED] += 1
        if depth + 1 > tree_depth:
            tree_depth = depth + 1
        row = -1
        if rec.shape[0] > 0:
            row = _record(rec, nrec, kind, parent, depth, o, d, w)
            if row >= 0:
                nrec += 1
        # its closest hit; a miss sees the background, or the sky along d
        known = np.uint64(0)
        blocked = np.uint64(0)
        if kind == R.RAY_PRIMARY and first[1] != UNKNOWN[1]:
            t, pid, u, v, known, blocked = first
        else:
            t, pid, u, v = closest_hit(A, S, o, d, 0.0, math.inf,
                                       cull and kind == R.RAY_PRIMARY, cnt)
        if pid < 0:
            seen = bg if sky.shape[0] == 0 else sky_color(sky, d, bg)
            r += w[0] * seen[0]
            g += w[1] * seen[1]
            b += w[2] * seen[2]
            if row >= 0:
                _put3(rec, row, R.REC_BACKGROUND, seen)
                rec[row, R.REC_STOP] = R.STOP_MISS
            continue
        # the surface there (two-phase hit): point, normals, material
        p, ng, ns, uv, entering, eps, p_out = hit_frame(S, pid, o, d, t, u, v)
        mi = S[L.S_PRIM_MAT][pid]
        if not entering and kind == R.RAY_TRANSMITTED and M[mi, L.MAT_FADE_DIST] > 0.0:
            # leaving an object with POV-Ray's interior fade: t units travelled inside
            fade = interior_fade(M, mi, t)
            w = (w[0] * fade, w[1] * fade, w[2] * fade)
        c = surface_color(S, mi, p, uv)
        ext = M[mi, L.MAT_EXT] > 0.0
        ka = M[mi, L.MAT_KA]
        kr = M[mi, L.MAT_KR]
        kt = M[mi, L.MAT_KT]
        view = (-d[0], -d[1], -d[2])
        # Whitted's local model: ambient, then each light that a shadow ray reaches
        if ext:
            ka = ka * opacity(M, mi)
        amb_t = (ka * c[0] * amb[0], ka * c[1] * amb[1], ka * c[2] * amb[2])
        dr = 0.0
        dg = 0.0
        db = 0.0
        n_lights = lights.shape[0]
        n_emitters = emitters.shape[0]
        # the two-pass hybrid: ambient and diffuse light come from a radiosity solution,
        # and the lights are left only the highlights to add (radiosity/hybrid.py)
        hybrid = False
        if S[L.S_RAD_TRI].shape[0] > 0:
            hybrid, (dr, dg, db) = radiosity_at(S, p, d)
        if hybrid:
            amb_t = (0.0, 0.0, 0.0)
            if M[mi, L.MAT_KS] <= 0.0 and (not ext or M[mi, L.MAT_SPECULAR] <= 0.0):
                n_lights = 0  # no highlight to add: no shadow rays
                n_emitters = 0
        (ddr, ddg, ddb), (sr, sg, sb), nrec = direct_light(
            A, S, st, p_out, ng, ns, view, c, mi, n_lights, n_emitters, hybrid, rec, nrec,
            row, depth, w, known, blocked, cnt)
        if not hybrid:
            dr = ddr
            dg = ddg
            db = ddb
        # the ray's share of the pixel, its primary AOVs and its record
        # an emitter shows at its emitted radiance (a ray "strikes a light source")
        r += w[0] * (amb_t[0] + dr + sr + M[mi, L.MAT_EMISSION])
        g += w[1] * (amb_t[1] + dg + sg + M[mi, L.MAT_EMISSION + 1])
        b += w[2] * (amb_t[2] + db + sb + M[mi, L.MAT_EMISSION + 2])
        if kind == R.RAY_PRIMARY:
            t_primary = t
            pid_primary = pid
            n_primary = ns
            alb_primary = c
        if row >= 0:
            rec[row, R.REC_PID] = pid
            rec[row, R.REC_T] = t
            rec[row, R.REC_MAT] = mi
            rec[row, R.REC_ENTERING] = 1.0 if entering else 0.0
            rec[row, R.REC_KR] = kr
            rec[row, R.REC_KT] = kt
            _put3(rec, row, R.REC_NORMAL, ns)
            _put3(rec, row, R.REC_AMBIENT, amb_t)
            _put3(rec, row, R.REC_DIFFUSE, (dr, dg, db))
            _put3(rec, row, R.REC_SPECULAR, (sr, sg, sb))
            _put3(rec, row, R.REC_EMISSION, (M[mi, L.MAT_EMISSION], M[mi, L.MAT_EMISSION + 1],
                                             M[mi, L.MAT_EMISSION + 2]))
        # children: the refracted ray (or total internal reflection), the reflected ray
        # light passing through: kt untinted (Whitted), and POV-Ray's filter * C + transmit
        tw = (kt, kt, kt)
        if ext:
            fl = M[mi, L.MAT_FILTER]
            tm = M[mi, L.MAT_TRANSMIT]
            tw = (kt + fl * c[0] + tm, kt + fl * c[1] + tm, kt + fl * c[2] + tm)
        passes = max(tw[0], tw[1], tw[2]) > 0.0
        if kr <= 0.0 and not passes:
            continue
        if depth >= max_depth:
            if row >= 0:
                rec[row, R.REC_STOP] = R.STOP_MAX_DEPTH
            continue
        kr_eff = kr
        if passes:
            ior = M[mi, L.MAT_IOR]
            eta = 1.0 / ior if entering else ior
            ok, tdir = refract(d, ns, eta)
            if ok and dot(tdir, ng) >= 0.0:
                ok, tdir = refract(d, ng, eta)  # shading normal would keep it outside
            if not ok:
                # total internal reflection: the transmitted share is reflected
                cnt[stats.TIR] += 1
                kr_eff += kt if not ext else max(tw[0], tw[1], tw[2])
                if row >= 0:
                    rec[row, R.REC_STOP] = R.STOP_TIR
                    rec[row, R.REC_TIR] = 1.0
            else:
                wt = (w[0] * tw[0], w[1] * tw[1], w[2] * tw[2])
                if max(wt[0], wt[1], wt[2]) >= cutoff:
                    sp = _push(stk_f, stk_i, sp, madd(p, ng, -eps), tdir, wt,
                               R.RAY_TRANSMITTED, depth + 1, row)
                elif row >= 0:
                    rec[row, R.REC_STOP] = R.STOP_WEIGHT
        if kr_eff > 0.0:
            wr = (w[0] * kr_eff, w[1] * kr_eff, w[2] * kr_eff)
            if max(wr[0], wr[1], wr[2]) >= cutoff:
                rdir = reflect(d, ns)
                if dot(rdir, ng) <= 0.0:
                    rdir = reflect(d, ng)  # never reflect through the surface
                sp = _push(stk_f, stk_i, sp, p_out, rdir, wr, R.RAY_REFLECTED, depth + 1, row)
            elif row >= 0:
                rec[row, R.REC_STOP] = R.STOP_WEIGHT
    return (r, g, b), t_primary, pid_primary, n_primary, alb_primary, tree_depth, nrec


@jit
def trace_call(A, S, st, o0, d0, stk_f, stk_i, rec, cnt):
    """:func:`trace` as a function of its own (inlined here once), for kernels that trace
    at several sites (adaptive supersampling: six) or rarely (``explain``): each inlined
    copy of ``trace`` costs seconds of the first run's compile."""
    return trace(A, S, st, o0, d0, UNKNOWN, stk_f, stk_i, rec, cnt)
