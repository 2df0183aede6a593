"""Big scene files: a 100,000-sphere scene against a 100-sphere one, whole process.

    python benchmarks/scenefile.py                    # 1920x1080, 3 runs
    python benchmarks/scenefile.py --runs 5 --before /path/to/other/checkout/src

Rows (issue #16, "Big scene files"):

* ``parse``: the 10 MB TOML of spheres-100,000 (one ``[[objects]]`` table a sphere) and the
  4.5 MB of its array form parsed by tomllib (the standard library), rtoml and pytomlpp,
  where installed, and by scanray's reading as the loader asks for it (rtoml; long arrays
  of numbers read by a kernel, scene/toml_arrays.py; runs of plain sphere tables read as
  columns by a kernel, scene/toml_tables.py), in this process.
* ``whole process``: ``python -m scanray render FILE -o out.png`` for spheres-100 and
  spheres-100,000 (same camera, light and materials; benchmarks/scenes/spheres.py), timed
  whole and alternated A B A B; the median of ``--runs`` and the ratio 100,000 / 100 (the
  target is <= 2x). The 100,000 spheres come three ways: one table a sphere (TOML), the
  array form ``kind = "spheres"`` inline in the TOML, and the array form reading a ``.npy``
  point file. ``--before SRC`` times another checkout's sources (``PYTHONPATH=SRC``) on the
  table-a-sphere files in the same rounds, for a before/after.

One untimed round first fills the Numba cache (a source change recompiles there, not in the
timed rounds). Files are written to ``--work`` (default: the temp folder's scanray-bench).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import common  # noqa: E402
from common import fmt, median_of, ratio  # noqa: E402
from scenes.spheres import spheres_array_scene, spheres_scene, to_toml  # noqa: E402

SRC = HERE.parent / "src"
SMALL, BIG = 100, 100_000


def write_files(work: Path, width: int, height: int) -> dict[str, Path]:
    """The scene files, by name; rewritten only when missing."""
    import numpy as np

    work.mkdir(parents=True, exist_ok=True)
    out = {}
    for n in (SMALL, BIG):
        p = work / f"spheres-{n}-{width}x{height}.toml"
        if not p.exists():
            p.write_text(to_toml(spheres_scene(n, width, height)))
        out[f"spheres-{n} (tables)"] = p
    d = spheres_array_scene(BIG, width, height)
    p = work / f"spheres-{BIG}-{width}x{height}-array.toml"
    if not p.exists():
        p.write_text(to_toml(d))
    out[f"spheres-{BIG} (array form)"] = p
    sph = d["objects"][-1]
    npy = work / f"spheres-{BIG}-points.npy"
    if not npy.exists():
        np.save(npy, np.column_stack([sph.pop("centers"), sph.pop("radii")]))
    else:
        sph.pop("centers")
        sph.pop("radii")
    sph["file"] = npy.name
    p = work / f"spheres-{BIG}-{width}x{height}-npy.toml"
    if not p.exists():
        p.write_text(to_toml(d))
    out[f"spheres-{BIG} (.npy file)"] = p
    return out


def parse_rows(paths: dict[str, Path]) -> list[list[str]]:
    """Seconds to parse each file of ``paths`` (name: path) with each TOML library
    installed here, and with scanray's own reading as the loader asks for it
    (``scene.load.parse_toml(..., sphere_runs=True)``: rtoml, with long arrays of numbers
    and runs of plain sphere tables read by kernels), best of three."""
    import importlib

    sys.path.insert(0, str(SRC))
    from scanray.scene.load import parse_toml

    rows = []
    for label, path in paths.items():
        text = path.read_text()
        parse_toml(text, str(path), sphere_runs=True)  # kernels compiled or loaded, untimed
        base = None
        for name in ("tomllib", "rtoml", "pytomlpp", "scanray"):
            if name == "scanray":
                loads = lambda t, p=str(path): parse_toml(t, p, True)  # noqa: E731
            else:
                try:
                    loads = importlib.import_module(name).loads
                except ImportError:
                    rows.append([label, name, "-", f"not installed (pip install {name})"])
                    continue
            dt = min(_seconds(loads, text) for _ in range(3))
            base = base or dt
            rows.append([label, name, fmt(dt), fmt(base / dt, ".2f") + "x tomllib's speed"])
    return rows


def _seconds(loads, text: str) -> float:
    t0 = time.perf_counter()
    loads(text)
    return time.perf_counter() - t0


def render(scene: Path, work: Path, src: Path) -> dict:
    out = work / f"{scene.stem}.png"
    wall, _ = common.timed_process([sys.executable, "-m", "scanray", "render", str(scene),
                                    "-o", str(out), "--quiet"], env={"PYTHONPATH": str(src)})
    return {"wall": wall}


def whole_process(work: Path, runs: int, width: int, height: int,
                  before: Path | None = None) -> dict[str, dict]:
    """Every scene file rendered as a whole process, alternated after one untimed round:
    {"NAME [this checkout]" (and "[before]"): {"seconds": median, "ratio": to spheres-100
    of the same sources} or {"error": message}}."""
    files = write_files(work, width, height)
    contenders = {f"{name} [this checkout]": (lambda p=p: render(p, work, SRC))
                  for name, p in files.items()}
    if before is not None:
        for name, p in files.items():
            if name.endswith("(tables)"):
                contenders[f"{name} [before]"] = lambda p=p: render(p, work, before)
    res = common.alternate(contenders, runs=runs, warmup=1)
    small = {tag: median_of(res[f"spheres-{SMALL} (tables) [{tag}]"], "wall")
             for tag in ("this checkout", "before") if f"spheres-{SMALL} (tables) [{tag}]" in res}
    out = {}
    for name, r in res.items():
        tag = name.rsplit("[", 1)[1].rstrip("]")
        t = median_of(r, "wall")
        out[name] = ({"seconds": t, "ratio": ratio(t, small.get(tag))} if t is not None
                     else {"error": r[0].get("error", "-")})
    return out


def measure(work: Path, runs: int, width: int, height: int,
            before: Path | None = None) -> tuple[list[list[str]], list[list[str]]]:
    """(parse rows, whole-process rows): what :func:`main` prints, for other scripts."""
    rows = [[name, fmt(r["seconds"]), fmt(r["ratio"], ".2f") + "x"] if "seconds" in r
            else [name, "-", r["error"]]
            for name, r in whole_process(work, runs, width, height, before).items()]
    files = write_files(work, width, height)
    return parse_rows({k: files[k] for k in (f"spheres-{BIG} (tables)",
                                             f"spheres-{BIG} (array form)")}), rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "scanray-bench")
    ap.add_argument("--before", type=Path, metavar="SRC",
                    help="another checkout's src/ folder, timed in the same rounds")
    a = ap.parse_args(argv)
    parse, whole = measure(a.work, a.runs, a.width, a.height, a.before)
    print(f"parse spheres-{BIG} TOML ({a.width}x{a.height}), this process, best of 3:")
    print(common.table(["file", "parser", "seconds", "speed"], parse)[0])
    print(f"\nwhole process, median of {a.runs} ({a.width}x{a.height}); ratio to spheres-{SMALL}"
          " of the same sources:")
    print(common.table(["scene", "seconds", f"/ spheres-{SMALL}"], whole)[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())
