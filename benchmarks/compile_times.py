"""Where a first render's compile time goes: CPU seconds per compiled function.

    SCANRAY_CACHE_DIR=$(mktemp -d) python benchmarks/compile_times.py [--accel bvh] [--width 64]
    SCANRAY_CACHE_DIR=$(mktemp -d) python benchmarks/compile_times.py --renderer raster

Renders the default scene once (an empty kernel cache compiles everything it needs) while
listening to Numba's ``numba:compile`` events: for every function compiled, its CPU
seconds including the functions it compiled on the way (``incl``) and without them
(``excl``; functions inlined into it count as its own). CPU seconds, not wall time: on a
shared machine they hold still while the wall time doubles with the load. With a warm
cache nothing compiles and the table is empty. The first run's helper process
(scanray/_compile_ahead.py) is turned off here, so that every function is compiled, and
timed, in this process; ``--helper`` leaves it on and prints what it did.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import defaultdict

from numba.core import event


class CompileTimes(event.Listener):
    """CPU seconds per compiled function (inclusive and exclusive), and compile counts."""

    def __init__(self) -> None:
        self.stack: list[list] = []
        self.incl: dict[str, float] = defaultdict(float)
        self.excl: dict[str, float] = defaultdict(float)
        self.count: dict[str, int] = defaultdict(int)

    def on_start(self, ev) -> None:
        f = ev.data["dispatcher"].py_func
        self.stack.append([f"{f.__module__}.{f.__qualname__}", time.process_time(), 0.0])

    def on_end(self, ev) -> None:
        name, t0, children = self.stack.pop()
        dt = time.process_time() - t0
        self.incl[name] += dt
        self.excl[name] += dt - children
        self.count[name] += 1
        if self.stack:
            self.stack[-1][2] += dt


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--accel", default="bvh")
    ap.add_argument("--renderer", default="raytrace", choices=("raytrace", "raster",
                                                               "radiosity"))
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--height", type=int, default=48)
    ap.add_argument("--top", type=int, default=25, help="rows to print")
    ap.add_argument("--helper", action="store_true",
                    help="leave the first run's helper process on (the wall time it gives)")
    a = ap.parse_args(argv)
    if not a.helper:
        os.environ["SCANRAY_COMPILE_AHEAD"] = "0"
    times = CompileTimes()
    event.register("numba:compile", times)
    c0, w0 = time.process_time(), time.perf_counter()
    import scanray

    r = scanray.render(renderer=a.renderer, accel=a.accel, width=a.width, height=a.height,
                       quiet=True)
    what = a.accel if a.renderer == "raytrace" else a.renderer
    print(f"render of the default scene ({what}): {time.process_time() - c0:.1f} s CPU, "
          f"{time.perf_counter() - w0:.1f} s wall, kernel load/compile "
          f"{r.stats.get('kernel_seconds', float('nan')):.1f} s wall; compiled functions: "
          f"{len(times.excl)}, {sum(times.excl.values()):.1f} s CPU")
    if "compile_helper" in r.stats:
        print("helper process:", r.stats["compile_helper"])
    print(f"{'excl s':>7} {'incl s':>7}  n  function")
    for k in sorted(times.excl, key=lambda k: -times.excl[k])[:a.top]:
        print(f"{times.excl[k]:7.2f} {times.incl[k]:7.2f} {times.count[k]:2d}  {k}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
