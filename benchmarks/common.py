"""Timing helpers shared by the benchmark scripts: processes timed whole, runs alternated
A B A B so that drift in machine load hits every contender alike, medians, machine facts."""

from __future__ import annotations

import os
import platform
import statistics
import subprocess
import time
from collections.abc import Callable
from typing import Any


def timed_process(cmd: list[str], env: dict[str, str] | None = None,
                  cwd: str | None = None) -> tuple[float, subprocess.CompletedProcess]:
    """Run ``cmd`` to completion; (wall seconds, completed process with text output).

    The wall time covers the whole process: interpreter or binary start-up, parsing,
    building, rendering and writing the image."""
    full_env = {**os.environ, **(env or {})}
    # a user's interpreter keeps compiled modules in __pycache__ (pip byte-compiles what it
    # installs): with this set, every timed run of a checkout's sources compiled its ~80
    # modules again (~85 ms of a 0.45 s start-up)
    full_env.pop("PYTHONDONTWRITEBYTECODE", None)
    t0 = time.perf_counter()
    cp = subprocess.run(cmd, env=full_env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if cp.returncode != 0:
        tail = (cp.stderr or cp.stdout).strip().splitlines()[-5:]
        raise RuntimeError(f"{cmd[0]} exited with {cp.returncode}: " + " | ".join(tail))
    return wall, cp


def alternate(contenders: dict[str, Callable[[], dict[str, Any]]], runs: int,
              warmup: int = 1) -> dict[str, list[dict[str, Any]]]:
    """Call each contender ``warmup + runs`` times, interleaved (A B A B ...); their result
    dicts by contender name, in call order, the warm-up rounds left out (they load caches:
    Numba's kernels if a source file changed, the OS's file cache for POV-Ray's meshes).
    A contender that raises is dropped from the later rounds and its error kept as
    ``[{"error": message}]``."""
    out: dict[str, list[dict[str, Any]]] = {k: [] for k in contenders}
    failed: dict[str, str] = {}
    for round_ in range(warmup + runs):
        for name, fn in contenders.items():
            if name in failed:
                continue
            try:
                r = fn()
                if round_ >= warmup:
                    out[name].append(r)
            except Exception as e:  # a peer or a scene that fails is reported, not fatal
                failed[name] = f"{type(e).__name__}: {e}"
    for name, msg in failed.items():
        out[name] = [{"error": msg}]
    return out


def median_of(results: list[dict[str, Any]], key: str) -> float | None:
    """Median of ``key`` over the results that have it (None when none do)."""
    vals = [r[key] for r in results if r.get(key) is not None]
    return statistics.median(vals) if vals else None


def ratio(a: float | None, b: float | None) -> float | None:
    return a / b if a is not None and b else None


def fmt(x: float | None, spec: str = ".3f", none: str = "-") -> str:
    return none if x is None else format(x, spec)


def machine() -> dict[str, str]:
    """CPU model, core count, OS, Python: the facts RESULTS.md starts with."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        load = "?"
    return {"cpu": cpu, "cores": str(os.cpu_count()), "os": platform.platform(),
            "python": platform.python_version(), "load average at start": load}


def table(header: list[str], rows: list[list[str]]) -> tuple[str, str]:
    """(plain text table for stdout, Markdown table for RESULTS.md)."""
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(header)]
    line = lambda cells: "  ".join(c.ljust(w) if i == 0 else c.rjust(w)  # noqa: E731
                                   for i, (c, w) in enumerate(zip(cells, widths, strict=True)))
    text = "\n".join([line(header), line(["-" * w for w in widths])] + [line(r) for r in rows])
    md = "\n".join(["| " + " | ".join(header) + " |",
                    "|" + "|".join("---" if i == 0 else "---:" for i in range(len(header))) + "|"]
                   + ["| " + " | ".join(r) + " |" for r in rows])
    return text, md
