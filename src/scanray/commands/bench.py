"""``scanray bench [--quick] [...]``: the peer benchmarks (benchmarks/run.py of a checkout).

The benchmarks live in the source tree, not in the installed package: from a checkout
(``pip install -e .``) this runs ``benchmarks/run.py`` with the same arguments; from an
installed wheel it says where to get them.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

#: benchmarks/run.py of the checkout this module sits in (src/scanray/commands/bench.py)
RUN_PY = Path(__file__).resolve().parents[3] / "benchmarks" / "run.py"


def add_parser(sub) -> None:
    p = sub.add_parser("bench", help="run the peer benchmarks (from a source checkout)",
                       description="Runs benchmarks/run.py: scanray against POV-Ray, Embree "
                                   "and trimesh; arguments are passed on (try --quick).")
    p.add_argument("--quick", action="store_true", help="a few minutes: small images, 3 runs")
    p.add_argument("--runs", type=int, help="timed runs per contender (at least 3)")
    p.add_argument("--threads", type=int, help="threads for every renderer")
    p.add_argument("--only", help="comma-separated sections "
                   "(compile,peers,accels,raycast,raster,images)")
    p.add_argument("--compile", action="store_true", help="measure the first-run compile "
                   "in --quick too")
    p.add_argument("--workdir", help="generated scenes and images")
    p.add_argument("--results", help="where RESULTS.md goes")
    p.add_argument("--plots", help="where the PNG plots go")
    p.set_defaults(run=run)


def forwarded(args: argparse.Namespace) -> list[str]:
    """The command line for benchmarks/run.py from the parsed options."""
    out = ["--quick"] if args.quick else []
    out += ["--compile"] if args.compile else []
    for k in ("runs", "threads", "only", "workdir", "results", "plots"):
        v = getattr(args, k)
        if v is not None:
            out += [f"--{k}", str(v)]
    return out


def run(args: argparse.Namespace) -> int:
    if not RUN_PY.exists():
        print(f"scanray: error: the benchmarks are not installed with the package: no "
              f"{RUN_PY}. Run 'scanray bench' from a source checkout (pip install -e .), "
              f"or 'python benchmarks/run.py' there.", file=sys.stderr)
        return 2
    return subprocess.call([sys.executable, str(RUN_PY), *forwarded(args)])
