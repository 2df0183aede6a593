"""False-colour images of per-pixel cost (intersection tests, accelerator nodes visited,
ray-tree depth) with a colour bar: the classic way to see an accelerator working.

The values come from the render's ``cost`` AOVs (``render(..., aov="cost")``), which count,
per pixel, exactly what the render's counters count, so each map sums to the ``--stats``
total (stratified sampling; adaptive sampling traces pixel corners outside any pixel).
Colours are matplotlib's *viridis* (van der Walt and Smith 2015), perceptually uniform and
readable in grey, interpolated between its eight anchors.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: viridis at 0, 1/7, ..., 1 (sRGB, 0..255)
VIRIDIS = np.array([(68, 1, 84), (70, 50, 126), (54, 92, 141), (39, 127, 142),
                    (31, 161, 135), (74, 193, 109), (160, 218, 57), (253, 231, 37)],
                   dtype=np.float64)

#: --heatmap kind -> (AOV name, title)
KINDS = {
    "tests": ("tests", "intersection tests per pixel"),
    "nodes": ("nodes", "accelerator nodes visited per pixel"),
    "depth": ("tree_depth", "ray-tree depth per pixel"),
}
#: The smallest image side drawn; smaller images are enlarged (whole pixels) to it, so
#: single pixels and the colour bar's labels stay readable.
MIN_SIDE = 256
BAR_W = 16
PAD = 8


def false_colour(values: np.ndarray, vmax: float | None = None) -> np.ndarray:
    """(H, W) numbers >= 0 to (H, W, 3) uint8 sRGB viridis, 0 -> dark purple,
    ``vmax`` (default: the maximum) -> yellow. NaN and inf map to black."""
    v = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(v)
    top = float(v[finite].max()) if vmax is None and finite.any() else (vmax or 0.0)
    x = np.clip(np.where(finite, v, 0.0) / top, 0.0, 1.0) if top > 0 else np.zeros(v.shape)
    f = x * (len(VIRIDIS) - 1)
    i = np.minimum(f.astype(np.int64), len(VIRIDIS) - 2)
    w = (f - i)[..., None]
    rgb = VIRIDIS[i] * (1.0 - w) + VIRIDIS[i + 1] * w
    rgb[~finite] = 0.0
    return np.round(rgb).astype(np.uint8)


def nice_ticks(vmax: float, n: int = 5, integer: bool = True) -> list[float]:
    """About ``n`` round tick values from 0 to vmax (Heckbert's nice numbers, Graphics
    Gems 1990); whole numbers only when ``integer``."""
    if vmax <= 0:
        return [0.0]
    raw = vmax / max(n - 1, 1)
    mag = 10.0 ** np.floor(np.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    if integer:
        step = max(1.0, float(np.ceil(step)))
    ticks = list(np.arange(0.0, vmax + 1e-9 * vmax, step))
    return [float(t) for t in ticks]


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError):  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def heatmap_image(values: np.ndarray, title: str = "", vmax: float | None = None,
                  integer: bool = True):
    """A PIL image: the false-colour map (enlarged to at least MIN_SIDE pixels high), a
    colour bar with ticks on its right, and ``title`` with the max / mean / sum on top.
    In a notebook the image displays itself."""
    from PIL import Image, ImageDraw

    v = np.asarray(values, dtype=np.float64)
    h, w = v.shape
    finite = v[np.isfinite(v)]
    top = float(finite.max()) if vmax is None and finite.size else float(vmax or 0.0)
    k = max(1, -(-MIN_SIDE // max(h, 1))) if max(h, w) < MIN_SIDE else 1
    body = Image.fromarray(false_colour(v, top)).resize((w * k, h * k), Image.NEAREST)
    font = _font(12)
    small = _font(11)
    fmt = "{:.0f}" if integer else "{:.3g}"
    ticks = nice_ticks(top, integer=integer)
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    label_w = max(probe.textlength(fmt.format(t), font=small) for t in ticks + [top])
    summary = (f"max {fmt.format(top)}, mean {finite.mean():.3g}, sum {finite.sum():.0f}"
               if finite.size else "no values")
    head = [s for s in (title, summary) if s]
    head_h = 16 * len(head) + PAD
    bar_x = w * k + 2 * PAD
    width = int(max(bar_x + BAR_W + 6 + label_w + PAD,
                    max(probe.textlength(s, font=font) for s in head) + 2 * PAD))
    height = h * k + head_h + 2 * PAD
    img = Image.new("RGB", (width, height), "white")
    img.paste(body, (PAD, head_h + PAD))
    d = ImageDraw.Draw(img)
    for i, s in enumerate(head):
        d.text((PAD, PAD // 2 + 16 * i), s, fill=(20, 20, 20), font=font)
    # the bar: top = vmax, bottom = 0
    y0, y1 = head_h + PAD, head_h + PAD + h * k - 1
    ramp = np.linspace(top, 0.0, y1 - y0 + 1)[:, None].repeat(BAR_W, axis=1)
    img.paste(Image.fromarray(false_colour(ramp, top)), (bar_x, y0))
    d.rectangle((bar_x, y0, bar_x + BAR_W - 1, y1), outline=(60, 60, 60))
    for t in ticks:
        y = y1 - (t / top) * (y1 - y0) if top > 0 else y1
        d.line((bar_x + BAR_W, y, bar_x + BAR_W + 4, y), fill=(60, 60, 60))
        d.text((bar_x + BAR_W + 6, y - 6), fmt.format(t), fill=(20, 20, 20), font=small)
    return img


def heatmap_png(values: np.ndarray, title: str = "", vmax: float | None = None) -> bytes:
    """:func:`heatmap_image` as PNG bytes."""
    import io

    buf = io.BytesIO()
    heatmap_image(values, title, vmax).save(buf, format="PNG")
    return buf.getvalue()


def write_heatmaps(out: str | Path, aovs: dict, kinds) -> list[Path]:
    """Write OUT.heatmap-<kind>.png beside the image ``out`` for each of ``kinds`` (names in
    :data:`KINDS`) from a render's AOVs; returns the paths written."""
    from scanray.image.io import atomic_write_bytes

    out = Path(out)
    written = []
    for kind in kinds:
        aov, title = KINDS[kind]
        p = out.with_name(f"{out.stem}.heatmap-{kind}.png")
        atomic_write_bytes(p, heatmap_png(aovs[aov], title))
        written.append(p)
    return written


def requested(aov: str, heatmap: str) -> tuple[list[str], str]:
    """The command line's heat maps: (kinds, the AOV list to render with).

    ``--heatmap tests,nodes`` asks for those maps; ``--aov cost`` for all three. The render
    then needs the ``cost`` AOVs whether or not ``--aov`` named them.
    """
    from scanray.errors import SceneError

    kinds = [k.strip() for k in (heatmap or "").split(",") if k.strip()]
    for k in kinds:
        if k not in KINDS:
            raise SceneError(f"unknown heat map {k!r} (expected some of {', '.join(KINDS)})",
                             "options", "heatmap")
    user = [a.strip() for a in (aov or "").split(",") if a.strip()]
    if "cost" in user:
        kinds += list(KINDS)
    kinds = list(dict.fromkeys(kinds))
    if kinds and "cost" not in user:
        user.append("cost")
    return kinds, ",".join(user)


def user_aovs(aovs: dict, aov: str) -> dict:
    """The AOVs the user's ``--aov`` named (not those rendered only for the heat maps)."""
    user = {a.strip() for a in (aov or "").split(",") if a.strip()}
    if "cost" in user:
        user |= {"tests", "nodes", "tree_depth"}
    return {k: v for k, v in aovs.items() if k in user}
