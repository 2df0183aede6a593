"""The ray tree of one pixel drawn as SVG, the way the textbooks draw it (Whitted 1980,
fig. 2; Foley et al., "Computer Graphics", fig. 16.54): reflected rays branch to the left,
transmitted rays to the right, shadow rays run off to small light symbols.

Layout: each ray gets its own column, in in-order sequence (reflected subtree, the ray,
transmitted subtree), and a row per tree depth, so no two rays share a column and no edge
crosses a ray (Knuth's layout of binary trees, "The Art of Computer Programming" 2.3.1).
"""

from __future__ import annotations

from html import escape
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # types only: explain.py calls these writers, not the other way
    from scanray.raytrace.explain import RayNode, RayTree

COL_W = 130  # px per column
ROW_H = 130  # px per tree level
R_NODE = 14  # node radius
TOP = 74  # header height
MARGIN = 24
FONT = 10
LINE = 12
REFLECT_COLOUR = "#1f5fbf"
TRANSMIT_COLOUR = "#2a9d3f"
SHADOW_COLOUR = "#b08a00"
BLOCKED_COLOUR = "#c0392b"


def _css_colour(rgb) -> str:
    """Linear RGB to an sRGB hex colour (clipped), for filling a node."""
    from scanray.image.tonemap import linear_to_srgb

    c = np.clip(linear_to_srgb(np.clip(np.asarray(rgb, np.float64), 0.0, 1.0)), 0.0, 1.0)
    r, g, b = (int(round(255 * v)) for v in c)
    return f"#{r:02x}{g:02x}{b:02x}"


def _ink(rgb) -> str:
    """Black or white, whichever reads better on the node's fill."""
    from scanray.image.tonemap import linear_to_srgb

    c = np.clip(linear_to_srgb(np.clip(np.asarray(rgb, np.float64), 0.0, 1.0)), 0.0, 1.0)
    return "#000" if 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2] > 0.5 else "#fff"


def _children(n: RayNode, kind: str) -> list[RayNode]:
    return [c for c in n.children if c.kind == kind]


def layout(root: RayNode) -> dict[int, tuple[int, int]]:
    """(column, level) of every non-shadow ray by record row: in-order columns."""
    pos: dict[int, tuple[int, int]] = {}
    col = 0
    # iterative in-order walk (trees may be deep enough to matter for recursion)
    stack: list[tuple[RayNode, bool]] = [(root, False)]
    while stack:
        n, visited = stack.pop()
        if visited:
            pos[n.index] = (col, n.depth)
            col += 1
            continue
        for c in reversed(_children(n, "transmitted")):
            stack.append((c, False))
        stack.append((n, True))
        for c in reversed(_children(n, "reflected")):
            stack.append((c, False))
    return pos


def _xy(pos, idx) -> tuple[float, float]:
    c, lv = pos[idx]
    return MARGIN + COL_W * (c + 0.5), TOP + ROW_H * lv + R_NODE + 6


def _text(x, y, s, anchor="middle", size=FONT, colour="#222", style="") -> str:
    return (f'<text x="{x:.1f}" y="{y:.1f}" font-size="{size}" text-anchor="{anchor}" '
            f'fill="{colour}" {style}>{escape(s)}</text>')


def _short(s: str, n: int = 34) -> str:
    return s if len(s) <= n else s[:n - 1] + "…"


def _node_text(n: RayNode) -> list[tuple[str, str]]:
    """(line, colour) under a node."""
    tot = "= (" + ", ".join(f"{v:.3f}" for v in n.total) + ")"
    if n.prim < 0:
        return [("background", "#222"), (tot, "#222")]
    name = n.object_name or f"{n.prim_kind} {n.object}"
    lines = [(_short(name), "#222"), (f"t {n.t:.4g} · {_short(n.material or '', 16)}", "#555"),
             (tot, "#222")]
    for s in _children(n, "shadow"):
        if s.prim >= 0:
            verb = "blocked by" if s.blocked else "filtered by"
            blk = s.object_name or f"{s.prim_kind} {s.object}"
            lines.append((_short(f"L{s.light} {verb} {blk}"), BLOCKED_COLOUR))
    for why in n.stop:
        if not why.startswith("no secondary"):
            lines.append((_short(why.replace("total internal reflection", "TIR")), "#8e44ad"))
    return lines


def tree_svg(tree: RayTree) -> str:
    """SVG text (UTF-8 string) of the tree: one circle per ray hit (filled with the colour
    it brings to the pixel), a square per miss, edges labelled with their factor."""
    pos = layout(tree.root)
    ncol = max(c for c, _ in pos.values()) + 1
    nlev = max(lv for _, lv in pos.values()) + 1
    width = max(2 * MARGIN + COL_W * ncol, 460)
    height = TOP + ROW_H * nlev + 10
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="DejaVu Sans, Helvetica, sans-serif">',
           f'<rect width="{width}" height="{height}" fill="white"/>']
    tot = ", ".join(f"{v:.4f}" for v in tree.total)
    head = f"pixel ({tree.x}, {tree.y})"
    if tree.spp > 1:
        head += f", sample {tree.sample} of {tree.spp}"
    out.append(_text(MARGIN, 22, f"{head}: total ({tot})", anchor="start", size=13,
                     style='font-weight="bold"'))
    out.append(_text(MARGIN, 40, "left: reflected (R, x kr) · right: transmitted (T, x kt) "
                     "· dashed: shadow rays to lights · fill: what the ray adds to the pixel",
                     anchor="start", size=FONT, colour="#555"))
    if tree.pixel is not None and tree.spp > 1:
        pv = ", ".join(f"{v:.4f}" for v in tree.pixel)
        out.append(_text(MARGIN, 54, f"pixel = mean of {tree.spp} samples = ({pv})",
                         anchor="start", size=FONT, colour="#555"))
    nodes = [n for n in tree.nodes if n.index in pos]
    # edges first, under the nodes
    for n in nodes:
        x0, y0 = _xy(pos, n.index)
        for c in n.children:
            if c.kind == "shadow":
                continue
            x1, y1 = _xy(pos, c.index)
            refl = c.kind == "reflected"
            col = REFLECT_COLOUR if refl else TRANSMIT_COLOUR
            out.append(f'<line x1="{x0:.1f}" y1="{y0:.1f}" x2="{x1:.1f}" y2="{y1:.1f}" '
                       f'stroke="{col}" stroke-width="2"/>')
            f = n.kr if refl else n.kt
            lab = f"{'R' if refl else 'T'} {f:.3g}"
            # label at a third of the way down, beside the edge, clear of the node text
            lx, ly = x0 + (x1 - x0) * 0.62, y0 + (y1 - y0) * 0.62
            out.append(_text(lx + (-6 if refl else 6), ly, lab, anchor="end" if refl else "start",
                             colour=col, style='font-weight="bold"'))
    for n in nodes:
        x, y = _xy(pos, n.index)
        # shadow rays: to the upper side away from the edge that comes in
        side = -1.0 if n.kind == "reflected" else 1.0
        for i, s in enumerate(_children(n, "shadow")):
            sx = x + side * (R_NODE + 22)
            sy = y - R_NODE - 16 + 13 * i
            col = BLOCKED_COLOUR if s.prim >= 0 else SHADOW_COLOUR
            out.append(f'<line x1="{x:.1f}" y1="{y:.1f}" x2="{sx:.1f}" y2="{sy:.1f}" '
                       f'stroke="{col}" stroke-width="1.3" stroke-dasharray="3,2"/>')
            fill = "#ffd84d" if s.prim < 0 else ("#777" if s.blocked else "#e8c75a")
            out.append(f'<circle cx="{sx:.1f}" cy="{sy:.1f}" r="4.5" fill="{fill}" '
                       f'stroke="{col}" stroke-width="1"/>')
            out.append(_text(sx + side * 7, sy + 3.5, f"L{s.light}", size=8, colour=col,
                             anchor="start" if side > 0 else "end"))
        title = escape(f"{n.kind}: {n.label()}" + (f" t={n.t:.6g}" if n.prim >= 0 else ""))
        if n.prim < 0:
            out.append(f'<rect x="{x - R_NODE:.1f}" y="{y - R_NODE:.1f}" width="{2 * R_NODE}" '
                       f'height="{2 * R_NODE}" rx="3" fill="{_css_colour(n.total)}" '
                       f'stroke="#333" stroke-width="1.2"><title>{title}</title></rect>')
        else:
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{R_NODE}" '
                       f'fill="{_css_colour(n.total)}" stroke="#333" stroke-width="1.2">'
                       f'<title>{title}</title></circle>')
        tag = {"primary": "E", "reflected": "R", "transmitted": "T"}[n.kind]
        out.append(_text(x, y + 3.5, tag, size=10, colour=_ink(n.total),
                         style='font-weight="bold"'))
        lines = _node_text(n)
        # a white card under the text: edges may pass behind it
        tw = max(len(ln) for ln, _ in lines) * FONT * 0.6 + 6
        out.append(f'<rect x="{x - tw / 2:.1f}" y="{y + R_NODE + 2:.1f}" width="{tw:.1f}" '
                   f'height="{LINE * len(lines) + 3}" fill="white" fill-opacity="0.85"/>')
        for k, (ln, col) in enumerate(lines):
            out.append(_text(x, y + R_NODE + 12 + LINE * k, ln, colour=col))
    out.append("</svg>")
    return "\n".join(out) + "\n"
