"""Issue #16's speed table in one run: every row measured side by side, each printed as a
ratio against its target.

    python benchmarks/speed.py --quick               # a few minutes: smaller sizes, 3 runs
    python benchmarks/speed.py --quick --first-run   # and the fresh-venv first run (minutes)
    python benchmarks/speed.py                       # the table's sizes, 5 runs, first run
    python benchmarks/speed.py --write               # also write benchmarks/RESULTS-speed.md

Every row is measured by the script that owns it, called here:

- **first run** (``startup.py``): a new virtual environment, ``pip install`` of this
  checkout, then ``scanray render -o whitted.png`` with an empty kernel cache; install s +
  render s against 30 s. ``--quick`` leaves it out unless ``--first-run`` is given.
- **start-up** and **Whitted 1920x1080** (``startup.py``): ``python -m scanray render``
  of this checkout's sources (warm kernel cache: the caller's ``SCANRAY_CACHE_DIR``)
  against POV-Ray 3.7 on its twin, whole processes, ``--threads`` each (2), alternated,
  medians. Start-up is the default scene at 640x480 against 0.45 s; Whitted is scanray /
  POV-Ray against 0.5x (``--quick``: 960x540).
- **bunny rays** (``raycast.py``): ``RayCaster.closest`` on one thread against Embree
  (embreex, one thread) on the same rays, best Mrays/s: primary 1920x1080 (``--quick``
  480x270) against 0.7x, incoherent 2M (200k) against 0.5x.
- **big scene files** (``scenefile.py``): spheres-100,000 against spheres-100 as whole
  processes at 1920x1080 (``--quick`` 480x270), in the table, array and ``.npy`` forms,
  against 2x.
- **big meshes** (``memory.py``): 15 bunnies (1.04M triangles; ``--quick`` 3): what a render
  keeps of the mesh (the packed scene and the BVH), in bytes a triangle, against 100 B (the
  issue's ~290 B counted the same), with the peak of a ``scanray.render`` process beyond
  its input beside it (the build's temporaries included: what says whether 50M triangles
  fit in memory); ``RayCaster(V, F)`` on one CPU against Embree's build, against 2x.

A peer that is not installed (POV-Ray, embreex) leaves its rows' ratios as ``-`` with a
note. The machine is described (CPU, cores, load average at start and end) like the other
scripts do; on a shared machine the load average says how far to trust the numbers.
"""

from __future__ import annotations

import argparse
import datetime
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import common  # noqa: E402
import povray  # noqa: E402
from common import fmt, ratio  # noqa: E402

ROOT = HERE.parent
SRC = ROOT / "src"
RESULTS = HERE / "RESULTS-speed.md"
EMBREE_HINT = "embreex not importable: pip install embreex"


@dataclass
class Row:
    """One line of the table: what scanray did, its peer or reference, and the measure
    (the number the target bounds) against the target."""

    name: str
    scanray: str
    peer: str
    measure: float | None
    unit: str  # " s", "x", " B"
    target: float
    at_least: bool = False  # target is a floor (>=) rather than a ceiling (<=)
    note: str = ""

    def cells(self) -> list[str]:
        spec = {"x": ".2f", " B": ".0f"}.get(self.unit, ".3f" if self.target < 1 else ".1f")
        met = "-" if self.measure is None else (
            "yes" if (self.measure >= self.target if self.at_least
                      else self.measure <= self.target) else "no")
        return [self.name, self.scanray, self.peer,
                fmt(self.measure, spec) + (self.unit if self.measure is not None else ""),
                f"{'>=' if self.at_least else '<='} {self.target:g}{self.unit}",
                fmt(ratio(self.measure, self.target), ".2f"), met]


READING = "measure / target: above 1 misses a <= target and meets a >= one."
HEADER = ["row", "scanray", "peer / reference", "measure", "target", "measure / target", "met"]


def first_run_row(work: Path, enabled: bool) -> Row:
    """A new venv: ``pip install`` this checkout, then the README's render with an empty
    kernel cache, timed whole (startup.first_run_seconds)."""
    import startup

    name = "first run: pip install . && scanray render"
    if not enabled:
        return Row(name, "skipped (--first-run)", "-", None, " s", 30.0,
                   note="first run: left out of --quick; --first-run times it (minutes)")
    inst = startup.Install("fresh", ROOT, work)
    shutil.rmtree(inst.venv, ignore_errors=True)  # a --work folder may hold an older one
    r = startup.first_run_seconds(inst, work)
    return Row(name, f"install {r['install']:.1f} s + render {r['render']:.1f} s "
               f"(compile {r['compile']:.1f} s)", "-", r["total"], " s", 30.0)


def whole_process_rows(work: Path, runs: int, threads: int, quick: bool) -> list[Row]:
    """``scanray render`` of the default scene (640x480) and of the Whitted scene at 1080p
    as whole processes with a warm cache, against POV-Ray on the twin, alternated, medians
    (startup.warm_medians)."""
    import startup

    class ThisCheckout(startup.Install):
        """This checkout's sources under this interpreter, with the caller's kernel cache."""

        def __init__(self) -> None:
            self.name = "scanray"
            self.env = {"PYTHONPATH": str(SRC)}

        @property
        def command(self) -> list[str]:
            return [sys.executable, "-m", "scanray"]

    w, h = (960, 540) if quick else (1920, 1080)
    sizes = (("start-up", 640, 480), ("whitted", w, h))
    pov = povray.find()
    res = startup.warm_medians([ThisCheckout()], work, pov, runs, threads, sizes)
    note = "" if pov else f"POV-Ray not found ({povray.INSTALL_HINT})"
    rows = []
    for label, title, unit, target in (
            ("start-up", "start-up: default scene 640x480, warm", " s", 0.45),
            ("whitted", f"Whitted {w}x{h}, {threads} threads, vs POV-Ray", "x", 0.5)):
        s, p = res[label]["scanray"], res[label].get("povray", {"error": "not found"})
        if "error" in s:
            rows.append(Row(title, "failed", "-", None, unit, target,
                            note=f"{title}: {s['error']}"))
            continue
        peer = f"POV-Ray {p['wall']:.3f} s" if "error" not in p else "-"
        # start-up's target is scanray's own seconds; Whitted's is the ratio to POV-Ray
        measure = s["wall"] if unit == " s" else ratio(s["wall"], p.get("wall"))
        rows.append(Row(title, f"{s['wall']:.3f} s", peer, measure, unit, target,
                        note=note or (f"POV-Ray: {p['error']}" if "error" in p else "")))
    return rows


def ray_rows(runs: int, quick: bool) -> list[Row]:
    """``RayCaster.closest`` on the bunny, one thread, against Embree's one thread on the
    same rays: best Mrays/s of ``runs``, primary and incoherent (raycast.bench_rays)."""
    import numpy as np
    import raycast

    from scanray.raycaster import RayCaster

    w, h = (480, 270) if quick else (1920, 1080)
    n_inc = 200_000 if quick else 2_000_000
    v, f = raycast.load_mesh("stanford-bunny.obj")
    caster = RayCaster(v, f, accel="bvh")
    caster.closest(np.zeros(3), np.ones((4, 3)))  # compile / load the kernels
    eye, dirs = raycast.primary_rays(v, w, h)
    o, d = raycast.incoherent_rays(v, n_inc)
    rows = []
    for title, origins, rays, target in (
            (f"bunny primary rays {w}x{h}, 1 thread", eye, dirs, 0.7),
            (f"bunny incoherent rays {n_inc / 1e6:g}M, 1 thread", o, d, 0.5)):
        r = raycast.bench_rays(title, v, f, caster, origins, rays, runs, 0, threads=(1,))
        mine = r["mrays"]["scanray bvh, 1 thread(s)"]
        embree = r["mrays"].get("embree (embreex, 1 thread)")
        rows.append(Row(title + ", vs Embree", f"{mine:.2f} Mrays/s",
                        f"Embree {embree:.2f} Mrays/s" if embree else "-",
                        ratio(mine, embree), "x", target, at_least=True,
                        note="" if embree else EMBREE_HINT))
    return rows


def scene_file_rows(work: Path, runs: int, quick: bool) -> list[Row]:
    """spheres-100,000 against spheres-100, ``python -m scanray render FILE`` as whole
    processes, alternated, medians, in the three forms (scenefile.whole_process)."""
    import scenefile

    w, h = (480, 270) if quick else (1920, 1080)
    res = scenefile.whole_process(work, runs, w, h)
    small = res[f"spheres-{scenefile.SMALL} (tables) [this checkout]"]
    rows = []
    for form in ("tables", "array form", ".npy file"):
        r = res[f"spheres-{scenefile.BIG} ({form}) [this checkout]"]
        title = f"100,000 spheres / 100, {w}x{h}, {form}"
        if "error" in r or "error" in small:
            err = r.get("error") or small.get("error")
            rows.append(Row(title, "failed", "-", None, "x", 2.0, note=f"{title}: {err}"))
            continue
        rows.append(Row(title, f"{r['seconds']:.3f} s",
                        f"spheres-100 {small['seconds']:.3f} s", r["ratio"], "x", 2.0))
    return rows


def big_mesh_rows(copies: int, runs: int) -> list[Row]:
    """Tiled bunnies: the packed scene and BVH a render keeps, in bytes a triangle, with a
    ``scanray.render`` process's peak memory beyond its input beside it, and
    ``RayCaster(V, F)`` against Embree's build on one CPU, best of ``runs`` (memory.measure)."""
    import memory

    r = memory.measure(copies, runs)
    n = r["triangles"]
    mem_title = f"memory: {n / 1e6:.2f}M triangles, packed mesh + BVH"
    if r["render"] is None:
        rows = [Row(mem_title, "failed", "-", None, " B", 100.0, note=r["error"])]
    else:
        kept = r["packed_bytes"] + r["accel_bytes"]
        peak = r["render"]["peak_beyond_input"]
        rows = [Row(mem_title, f"kept {kept / 2**20:.0f} MiB",
                    f"peak {peak / n:.0f} B a triangle", kept / n, " B", 100.0)]
    mine = r["build"]["scanray RayCaster(V, F)"]
    embree = r["build"].get("embree build (embreex)")
    rows.append(Row(f"RayCaster(V, F) on {n / 1e6:.2f}M triangles, 1 CPU, vs Embree",
                    f"{mine:.3f} s", f"Embree {embree:.3f} s" if embree else "-",
                    ratio(mine, embree), "x", 2.0, note="" if embree else EMBREE_HINT))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="smaller sizes, fewer runs, no fresh-venv first run (a few minutes)")
    ap.add_argument("--first-run", action="store_true",
                    help="with --quick: time the fresh-venv first run all the same")
    ap.add_argument("--runs", type=int, help="alternating runs / best of (default 5, quick 3)")
    ap.add_argument("--threads", type=int, default=2, help="threads of the whole-process rows")
    ap.add_argument("--copies", type=int, help="bunnies of the big-mesh rows (15, quick 3)")
    ap.add_argument("--work", type=Path, help="folder for scene files and installs "
                    "(default: a new temporary folder)")
    ap.add_argument("--write", action="store_true", help=f"write the table to {RESULTS.name}")
    a = ap.parse_args(argv)
    runs = a.runs or (3 if a.quick else 5)
    copies = a.copies or (3 if a.quick else 15)
    t0 = time.perf_counter()
    facts = {**common.machine(), "date": datetime.datetime.now().isoformat(timespec="seconds"),
             "options": " ".join(argv if argv is not None else sys.argv[1:]) or "(none)"}
    print(facts, flush=True)
    with tempfile.TemporaryDirectory(prefix="scanray-speed-") as tmp:
        work = a.work or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        # in-process rows first: memory.measure pins this process to one CPU for the builds,
        # before any parallel kernel has started Numba's worker threads
        print("\n== big meshes (memory.py)", flush=True)
        mesh = big_mesh_rows(copies, runs)
        print("\n== bunny rays (raycast.py)", flush=True)
        rays = ray_rows(runs, a.quick)
        print("\n== whole processes against POV-Ray (startup.py)", flush=True)
        warm = whole_process_rows(work, runs, a.threads, a.quick)
        print("\n== big scene files (scenefile.py)", flush=True)
        files = scene_file_rows(work, runs, a.quick)
        print("\n== first run (startup.py)", flush=True)
        first = first_run_row(work, a.first_run or not a.quick)
    rows = [first, *warm, *rays, *files, *mesh]
    facts["whole benchmark"] = f"{time.perf_counter() - t0:.0f} s"
    facts["load average at end"] = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    text, md = common.table(HEADER, [r.cells() for r in rows])
    notes = [r.note for r in rows if r.note]
    notes = list(dict.fromkeys(notes))  # once each, in row order
    print(f"\nissue #16's speed table, {runs} runs{', quick sizes' if a.quick else ''}:\n{text}")
    for n in notes:
        print(f"  note: {n}")
    print(READING)
    for k in ("whole benchmark", "load average at end"):
        print(f"{k}: {facts[k]}")
    if a.write:
        head = ["# Speed benchmark results (issue #16's table)", "",
                "Generated by `python benchmarks/speed.py`; do not edit by hand.", ""]
        head += [f"- {k}: {v}" for k, v in facts.items()] + [""]
        body = [f"## {runs} runs{', quick sizes' if a.quick else ''}", "", md, ""]
        body += [f"- {n}" for n in notes] + ([""] if notes else [])
        body += [READING, ""]
        RESULTS.write_text("\n".join(head + body))
        print(f"wrote {RESULTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
