# %% [markdown]
# # Seeing inside a render
#
# A script in cells (`# %%`): run it with `python examples/notebook_inspect.py [OUT_DIR]`,
# or open it in Jupyter / VS Code as a notebook, where each result displays itself.
# It renders the built-in Whitted scene small, explains three pixels (mirror, glass, shadow),
# draws one ray tree as SVG and writes the cost heat maps.

# %%
import sys
from pathlib import Path

import numpy as np

import scanray
from scanray.inspect.heatmap import KINDS, heatmap_image

out = Path(sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else
           "inspect-out")
out.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# `aov="id,cost"` adds the object id under every pixel and the per-pixel cost counters.
# In a notebook, `result` on its own line shows the picture.

# %%
result = scanray.render(width=96, height=72, aov="id,cost")
result.save(out / "whitted.png")
result  # noqa: B018 - a notebook displays the last expression of a cell

# %% [markdown]
# `result.stats` is a plain dict of counters and timings.

# %%
{k: result.stats[k] for k in ("rays_total", "rays_shadow", "intersection_tests",
                              "nodes_visited", "seconds", "accel")}  # noqa: B018

# %% [markdown]
# Pixels to look at: the middle pixel of each sphere, found with the id AOV
# (object 1 is the mirror sphere, 2 the glass sphere).

# %%
ids = result.aovs["id"]


def middle_pixel(obj: int) -> tuple[int, int]:
    ys, xs = np.nonzero(ids == obj)
    i = len(ys) // 2
    return int(xs[i]), int(ys[i])


mirror_px = middle_pixel(1)
glass_px = middle_pixel(2)

# %% [markdown]
# `result.explain(x, y)` traces that pixel again through the render's own kernel,
# recording every ray; its repr is the tree as text, and in a notebook it draws itself.

# %%
tree = result.explain(*glass_px)
print(tree)

# %%
tree.to_dict()["total"], result.image[glass_px[1], glass_px[0]]  # noqa: B018

# %%
(out / "glass-tree.svg").write_text(tree.to_svg())
print(result.explain(*mirror_px))

# %% [markdown]
# Heat maps: intersection tests, accelerator nodes and ray-tree depth per pixel. A PIL image
# displays itself in a notebook; here they are also written as PNG.

# %%
for kind, (aov, title) in KINDS.items():
    img = heatmap_image(result.aovs[aov], title)
    img.save(out / f"heatmap-{kind}.png")
print("sum of the tests map:", int(result.aovs["tests"].sum()),
      "== stats:", result.stats["intersection_tests"])
print("wrote", ", ".join(sorted(p.name for p in out.iterdir())), "in", out)
