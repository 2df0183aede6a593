"""The ray tree of one pixel as indented text (``scanray explain``, and the repr in a
notebook); a radiosity pixel's element and its light."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # types only: explain.py calls these writers, not the other way
    from scanray.radiosity.explain import RadiosityPixel
    from scanray.raytrace.explain import RayNode, RayTree


def fmt_vec(v, digits: int = 4) -> str:
    return "(" + ", ".join(f"{c:.{digits}f}" for c in v) + ")"


def fmt_weight(w) -> str:
    """A weight as one number when it is grey (the usual case), else as RGB."""
    if w[0] == w[1] == w[2]:
        return f"{w[0]:.4g}"
    return fmt_vec(w)


def _node_lines(n: RayNode) -> list[str]:
    """The lines describing one node (without tree prefixes)."""
    head = (f"{n.kind} ray  depth {n.depth}  o {fmt_vec(n.origin, 3)}  "
            f"d {fmt_vec(n.direction, 3)}")
    if n.kind == "shadow":
        light = f"light {n.light} ({n.light_kind})"
        if n.light_kind == "area":  # one line for all of an area light's rays
            seen = n.light_through[0]
            return [f"shadow rays to light {n.light} (area), {n.t:.4g} to its centre: "
                    f"{seen:.0%} of them reach it"]
        if n.prim < 0:
            what = "unblocked"
        elif n.blocked:
            what = f"blocked by {n.label()}"
        else:
            what = (f"filtered by {n.label()} and any beyond it: "
                    f"{fmt_vec(n.light_through, 3)} of the light gets through")
        dist = f", {n.t:.4g} away" if n.t != float("inf") else ""
        return [f"shadow ray to {light}{dist}: {what}"]
    lines = [head]
    w = fmt_weight(n.weight)
    if n.prim < 0:
        lines.append(f"  miss -> background {fmt_vec(n.background or (0, 0, 0))}, "
                     f"weight {w}: contributes {fmt_vec(n.local)}")
        return lines
    side = "entering" if n.entering else "leaving (inside)"
    lines.append(f"  hit {n.label()} at t {n.t:.6g}, material {n.material!r}, {side}, "
                 f"normal {fmt_vec(n.normal, 3)}")
    a, d, s = n.ambient, n.diffuse, n.specular
    lines.append(f"  ambient     {w} x {fmt_vec(a)} = {fmt_vec(_mul(n.weight, a))}")
    lines.append(f"  diffuse     {w} x {fmt_vec(d)} = {fmt_vec(_mul(n.weight, d))}")
    lines.append(f"  specular    {w} x {fmt_vec(s)} = {fmt_vec(_mul(n.weight, s))}")
    if any(n.emission):
        e = n.emission
        lines.append(f"  emission    {w} x {fmt_vec(e)} = {fmt_vec(_mul(n.weight, e))}")
    if n.kr > 0.0 or n.kt > 0.0:
        kr = f"kr {n.kr:.4g}" + (" (kr + kt: total internal reflection)" if n.tir else "")
        lines.append(f"  reflected   {kr}: {fmt_vec(n.reflected)}")
        lines.append(f"  transmitted kt {n.kt:.4g}: {fmt_vec(n.transmitted)}")
    lines.append(f"  = {fmt_vec(n.total)}")
    for why in n.stop:
        lines.append(f"  stop: {why}")
    return lines


def _mul(w, a):
    return (w[0] * a[0], w[1] * a[1], w[2] * a[2])


def _walk(n: RayNode, prefix: str, last: bool, root: bool, out: list[str]) -> None:
    lines = _node_lines(n)
    if root:
        first, rest = "", ""
    else:
        first = prefix + ("└─ " if last else "├─ ")
        rest = prefix + ("   " if last else "│  ")
    out.append(first + lines[0])
    more = rest + ("│  " if n.children else "   ")
    for ln in lines[1:]:
        out.append((more + ln).rstrip())
    for i, c in enumerate(n.children):
        _walk(c, rest, i == len(n.children) - 1, False, out)


def tree_text(tree: RayTree) -> str:
    """The whole tree: a header with the totals, then one block per ray."""
    if tree.spp > 1:
        sample = (f"sample {tree.sample} of {tree.spp} at ({tree.position[0]:.3f}, "
                  f"{tree.position[1]:.3f}); the pixel is the mean of {tree.spp} samples")
    else:
        sample = "the pixel centre (1 sample)"
    if tree.aa == "adaptive":
        sample += "; adaptive sampling averages corner samples, this is the centre ray"
    out = [f"pixel ({tree.x}, {tree.y}): {sample}",
           f"sample total {fmt_vec(tree.total, 6)} (linear RGB)"]
    if tree.pixel is not None:
        out.append(f"pixel value  {fmt_vec(tree.pixel, 6)}")
    c = tree.counters
    out.append(f"{len(tree.nodes)} rays ({c['rays_primary']} primary, {c['rays_reflected']} "
               f"reflected, {c['rays_refracted']} transmitted, {c['rays_shadow']} shadow), "
               f"{c['intersection_tests']} intersection tests, {c['nodes_visited']} "
               f"accelerator nodes [{tree.accel}]")
    if tree.truncated:
        out.append("WARNING: the tree was larger than the record buffer and is cut short")
    out.append("")
    _walk(tree.root, "", True, True, out)
    return "\n".join(out)


def radiosity_text(px: RadiosityPixel) -> str:
    """A radiosity pixel: the element it shows, its emitted and reflected radiance, the
    Gouraud interpolation drawn, the solution's state (radiosity/explain.py)."""
    st = px.solution
    n = len(px.samples)
    out = [f"pixel ({px.x}, {px.y}): radiosity, "
           + ("the pixel centre (1 display sample)" if n == 1 else
              f"the mean of {n} display samples (a regular grid)"),
           f"pixel value  {fmt_vec(px.pixel, 6)} (linear RGB radiance)"]
    conv = "converged" if st.get("converged") else "stopped before the threshold"
    out.append(f"solution: {st.get('shots', 0)} shots ({st.get('hemicubes', 0)} hemicubes of "
               f"{st.get('hemicube', '?')}^2), {st.get('patches', 0)} patches, "
               f"{st.get('elements', 0)} elements; unshot energy {st['unshot_energy']:.3g} "
               f"of the emitted (threshold {st.get('threshold', 0):g}: {conv})")
    if st.get("ambient_term"):
        out.append(f"ambient term of the unshot energy L_amb {fmt_vec(st['ambient'], 6)}, "
                   f"shown as rho x L_amb")
    out.append("")
    if px.sees_nothing:
        out.append(f"sees nothing: background {fmt_vec(px.background, 6)}")
        return "\n".join(out)
    for e in px.elements:
        used = sum(1 for s in px.samples if s.element == e.index)
        name = e.object_name or f"{e.prim_kind} {e.object}"
        side = ", back side" if e.back else ""
        share = "" if n == 1 else f", {used} of {n} samples"
        out.append(f"element {e.index} (patch {e.patch}){share}")
        out.append(f"  of {name} ({e.prim_kind}, prim {e.prim}), material {e.material!r}{side}")
        out.append(f"  area {e.area:.6g}, normal {fmt_vec(e.normal, 3)}, centroid "
                   f"{fmt_vec(e.centroid, 3)}, reflectance {fmt_vec(e.reflectance)}")
        out.append(f"  emitted     {fmt_vec(e.emitted, 6)}")
        refl = f"  reflected   {fmt_vec(e.reflected, 6)}"
        if any(e.direct):
            refl += f"  (of it direct from lights {fmt_vec(e.direct, 6)})"
        out.append(refl)
        out.append(f"  = radiance  {fmt_vec(e.radiance, 6)}")
        if any(e.ambient):
            out.append(f"  + ambient   {fmt_vec(e.ambient, 6)}  = shown {fmt_vec(e.shown, 6)}")
        out.append(f"  unshot      {fmt_vec(e.unshot, 6)}")
        out.append("  display corners (each the area-weighted mean of the shown radiances "
                   "around it):")
        out += [f"    {k}: {fmt_vec(c, 6)}" for k, c in enumerate(e.corners)]
    out.append("")
    for s in px.samples:
        at = f"sample at ({s.position[0]:.3f}, {s.position[1]:.3f})"
        if s.element < 0:
            out.append(f"{at}: background {fmt_vec(s.value, 6)}")
        elif s.barycentrics is None:
            out.append(f"{at}: element {s.element}, drawn {fmt_vec(s.value, 6)}")
        else:
            out.append(f"{at}: element {s.element}, Gouraud barycentrics "
                       f"{fmt_vec(s.barycentrics)} of the corners = {fmt_vec(s.value, 6)}")
    return "\n".join(out)
