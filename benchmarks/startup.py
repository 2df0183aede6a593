"""What a user feels before and around the trace: the first run on a fresh machine, the
start-up of a warm run, and a 1080p render as a whole process, side by side in one run.

    python benchmarks/startup.py                  # this checkout, against POV-Ray 3.7
    python benchmarks/startup.py --against main   # and a git ref of it, before/after
    python benchmarks/startup.py --no-first-run   # only the warm rows (seconds, not minutes)
    python benchmarks/startup.py --write          # also write benchmarks/RESULTS-startup.md

Rows (issue #16):

- **first run**: a new virtual environment, ``pip install CHECKOUT`` (timed), then the
  README's ``scanray render -o whitted.png`` with an empty kernel cache
  (``SCANRAY_CACHE_DIR``), timed as a whole process; the render's own compile time is read
  from its ``--stats``. Target: install + render <= 30 s. pip's own download cache is
  left as it is (say so when you report: a first-ever install downloads the wheels).
- **start-up**: ``scanray render`` of the default scene (640x480) with a warm cache,
  whole process, against POV-Ray 3.7 on its twin (``scenes/whitted.pov``).
- **1080p**: the same scene at 1920x1080, 2 threads each, whole process; and its PNG
  encoded by Pillow and by scanray's encoder (``image.io.encode_png``), CPU time and bytes.

Warm rows alternate the contenders A B A B and report medians; the machine's load drifts
and hits every contender alike. ``--against REF`` installs ``git archive REF`` into a second
environment the same way, so before and after are measured in the same run.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import common  # noqa: E402
import povray  # noqa: E402
from common import fmt, median_of, ratio  # noqa: E402

ROOT = HERE.parent
SCENES = HERE / "scenes"
FIRST_RUN_TARGET_S = 30.0
RESULTS = HERE / "RESULTS-startup.md"


class Install:
    """A scanray installed from a source tree into its own new virtual environment."""

    def __init__(self, name: str, source: Path, work: Path) -> None:
        self.name = name
        self.source = source
        self.venv = work / f"venv-{name}"
        self.cache = work / f"cache-{name}"  # this install's kernel cache
        self.env = {"SCANRAY_CACHE_DIR": str(self.cache), "PYTHONPATH": ""}

    @property
    def scanray(self) -> str:
        return str(self.venv / "bin" / "scanray")

    @property
    def command(self) -> list[str]:
        """What runs ``scanray`` (a subclass may run another environment's)."""
        return [self.scanray]

    def install(self) -> float:
        """Seconds for ``pip install SOURCE`` into a new venv (venv creation not counted)."""
        subprocess.run([sys.executable, "-m", "venv", str(self.venv)], check=True)
        pip = [str(self.venv / "bin" / "python"), "-m", "pip", "install", "-q"]
        wall, _ = common.timed_process([*pip, str(self.source)])
        return wall

    def render(self, work: Path, *args: str) -> dict:
        """One timed ``scanray render`` process: wall_seconds, cpu_seconds (user + system,
        steadier than the wall time on a shared machine) and its --stats."""
        out = work / f"{self.name}.png"
        stats = work / f"{self.name}.json"
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        wall, _ = common.timed_process([*self.command, "render", *args, "-o", str(out),
                                        "--stats", str(stats), "--quiet"], env=self.env,
                                       cwd=str(work))
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime
        return {"wall_seconds": wall, "cpu_seconds": cpu, **json.loads(stats.read_text())}


def with_cpu(run) -> dict:
    """``run()``'s result dict with the CPU seconds (user + system) of its child processes."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = run()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {**out, "cpu_seconds": r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime}


def export(ref: str, dest: Path) -> Path:
    """The tree of git ref ``ref`` of this checkout, written to ``dest``."""
    dest.mkdir(parents=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", ref], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    return dest


def first_run_seconds(inst: Install, work: Path) -> dict[str, float]:
    """A new venv, ``pip install`` timed, then the README's render with an empty kernel
    cache timed whole: install, render, compile (from --stats), render CPU and total s."""
    shutil.rmtree(inst.cache, ignore_errors=True)
    t_install = inst.install()
    r = inst.render(work)  # the README's command: the default scene, 640x480
    return {"install": t_install, "render": r["wall_seconds"], "compile": r["kernel_seconds"],
            "cpu": r["cpu_seconds"], "total": t_install + r["wall_seconds"]}


def first_run(inst: Install, work: Path) -> list[str]:
    r = first_run_seconds(inst, work)
    print(f"  {inst.name}: install {r['install']:.1f} s, first render {r['render']:.1f} s "
          f"(compile {r['compile']:.1f} s, CPU {r['cpu']:.1f} s)", flush=True)
    return [inst.name, fmt(r["install"], ".1f"), fmt(r["render"], ".1f"),
            fmt(r["compile"], ".1f"), fmt(r["cpu"], ".1f"), fmt(r["total"], ".1f"),
            fmt(r["total"] / FIRST_RUN_TARGET_S, ".2f")]


#: the warm rows: label, width, height (the 640x480 one renders the default scene)
WARM_SIZES = (("start-up 640x480", 640, 480), ("whitted 1920x1080", 1920, 1080))


def warm_medians(installs: list[Install], work: Path, pov: str | None, runs: int,
                 threads: int, sizes=WARM_SIZES) -> dict[str, dict[str, dict]]:
    """Each warm row's contenders (the installs, then "povray" where found), alternated
    after one untimed round: {label: {name: {"wall", "cpu", "trace"} medians in s, or
    {"error": message}}}. The 640x480 row renders the default scene (no scene file)."""
    out: dict[str, dict[str, dict]] = {}
    for label, w, h in sizes:
        size = ["--width", str(w), "--height", str(h), "--threads", str(threads)]
        # the default scene when left out; the 1080p row names the benchmark's copy of it
        scene = [] if (w, h) == (640, 480) else [str(SCENES / "whitted.json")]
        contenders = {i.name: (lambda i=i, a=(*scene, *size): i.render(work, *a))
                      for i in installs}
        if pov is not None:
            contenders["povray"] = lambda w=w, h=h: with_cpu(lambda: povray.render(
                pov, SCENES / "whitted.pov", work / "povray.png", w, h, threads))
        res = common.alternate(contenders, runs, warmup=1)
        out[label] = {
            name: ({"error": r[0]["error"]} if "error" in r[0] else
                   {"wall": median_of(r, "wall_seconds"), "cpu": median_of(r, "cpu_seconds"),
                    "trace": median_of(r, "trace_seconds" if name == "povray" else "seconds")})
            for name, r in res.items()}
        print(f"  {label}: done", flush=True)
    return out


def warm_rows(installs: list[Install], work: Path, pov: str | None, runs: int,
              threads: int) -> list[list[str]]:
    rows = []
    for label, res in warm_medians(installs, work, pov, runs, threads).items():
        base = res.get("povray", {}).get("wall")
        first = res[installs[0].name].get("wall")
        for name, r in res.items():
            if "error" in r:
                rows.append([label, name, r["error"][:60], "", "", "", ""])
                continue
            rows.append([label, name, fmt(r["wall"]), fmt(r["cpu"]), fmt(r["trace"]),
                         fmt(ratio(r["wall"], base), ".2f"), fmt(ratio(r["wall"], first), ".2f")])
    return rows


PNG_SCRIPT = """
import io, json, math, sys, time
import numpy as np
from PIL import Image
from scanray.image.io import encode_png
img = np.asarray(Image.open(sys.argv[1]).convert("RGB"))
def pillow(a):
    buf = io.BytesIO()
    Image.fromarray(a, "RGB").save(buf, format="PNG")
    return buf.getvalue()
out = []
for name, enc in (("Pillow (zlib 6, adaptive)", pillow), ("encode_png (zlib 1, Up)", encode_png)):
    best = math.inf
    for _ in range(5):
        c0 = time.process_time()
        data = enc(img)
        best = min(best, time.process_time() - c0)
    out.append([name, f"{img.shape[1]}x{img.shape[0]}", f"{1000 * best:.1f}", f"{len(data):,}"])
print(json.dumps(out))
"""


def png_rows(inst: Install, image: Path) -> list[list[str]]:
    """``image`` encoded by Pillow (its defaults: zlib 6, adaptive filters) and by
    scanray's encoder, in ``inst``'s environment: best CPU milliseconds of 5, bytes."""
    _, cp = common.timed_process([str(inst.venv / "bin" / "python"), "-c", PNG_SCRIPT,
                                  str(image)], env=inst.env)
    return json.loads(cp.stdout)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--against", metavar="REF", help="also install this git ref (before/after)")
    ap.add_argument("--runs", type=int, default=5, help="alternating runs per warm row")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--no-first-run", dest="first_run", action="store_false",
                    help="skip the fresh-venv first run (reuses no install: still installs)")
    ap.add_argument("--write", action="store_true", help=f"write the tables to {RESULTS.name}")
    a = ap.parse_args(argv)
    pov = povray.find()
    md: list[str] = []

    def report(title: str, header: list[str], rows: list[list[str]]) -> None:
        text, table = common.table(header, rows)
        print(f"\n{title}\n{text}", flush=True)
        md.extend([f"## {title}", "", table, ""])

    with tempfile.TemporaryDirectory(prefix="scanray-startup-") as tmp:
        work = Path(tmp)
        installs = [Install("this", ROOT, work)]
        if a.against:
            installs.append(Install(a.against.replace("/", "-"), export(a.against,
                                                                        work / "src-ref"), work))
        t0 = time.perf_counter()
        facts = {**common.machine(), "date": datetime.datetime.now().isoformat(timespec="seconds")}
        print(facts)
        if a.first_run:
            print("first run: pip install + scanray render -o whitted.png, empty kernel cache")
            rows = [first_run(i, work) for i in installs]
            report("First run: pip install + `scanray render -o whitted.png`, empty kernel cache",
                   ["install", "pip install s", "render s", "of it compile s", "render CPU s",
                    "total s", "total / 30 s"], rows)
        else:
            for i in installs:
                i.install()
                i.render(work)  # fills its kernel cache
        rows = warm_rows(installs, work, pov, a.runs, a.threads)
        report(f"Warm cache, whole process, {a.threads} threads, median of {a.runs} alternating "
               f"runs" + ("" if pov else f" (POV-Ray not found: {povray.INSTALL_HINT})"),
               ["row", "who", "wall s", "CPU s", "trace s", "wall / POV-Ray",
                f"wall / {installs[0].name}"], rows)
        report("PNG encoding of the 1080p image (CPU ms, best of 5)",
               ["encoder", "size", "ms", "bytes"], png_rows(installs[0], work / "this.png"))
        facts["whole benchmark"] = f"{time.perf_counter() - t0:.0f} s"
        facts["load average at end"] = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    if a.write:
        head = ["# Start-up benchmark results", "",
                "Generated by `python benchmarks/startup.py`; do not edit by hand.", ""]
        head += [f"- {k}: {v}" for k, v in facts.items()] + [""]
        RESULTS.write_text("\n".join(head + md))
        print(f"wrote {RESULTS}")
    return 0

if __name__ == "__main__":
    sys.exit(main())
