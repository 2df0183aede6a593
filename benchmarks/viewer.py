"""The live viewer and the retained Renderer, measured end to end.

1. Renderer target: the bunny (examples/bunny.toml: 69,451 triangles, a floor, a mirror ball,
   one point light and so one 6-face cube shadow map, 2048^2 a face) at 1920x1080,
   ``renderer="raster"``, on a camera orbiting the bunny: frames per second through
   ``scanray.Renderer.render`` (camera-independent work kept) against ``scanray.render`` on
   the same cameras (everything redone each call), in the same run.
2. In headless Chromium (Selenium; Debian chromium + chromium-driver), end to end from the
   page's own input path (``window.scanray.move``, what the mouse handlers call) to the
   frame drawn on the canvas:
   - frames per second while orbiting the bunny at 960x540 with shadows (moving frames are
     the rasteriser's), and the latency from a move event to the first frame showing it;
   - on the Whitted scene at 960x540: time from "camera stops" (the ``rest`` message the
     page sends on mouse-up) to the last band of the full-size 1-spp ray-traced frame drawn.

    python benchmarks/viewer.py [--seconds 6] [--frames 20] [--skip-browser]
                                [--screenshot docs/images/viewer.png]

Figures on a shared machine swing with the other jobs: each section prints the machine's
load average beside its numbers, and the orbit the CPU a frame drawn took in this process
(server: render, encoding, event loop) and in Chromium's processes.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "view"))  # the browser helper the tests use
BUNNY = ROOT / "examples" / "bunny.toml"


def load() -> str:
    return "load average {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def browser_cpu() -> float:
    """CPU seconds used so far by the Chromium processes (Linux /proc; 0 elsewhere)."""
    total = 0.0
    for pid in os.listdir("/proc") if os.path.isdir("/proc") else []:
        try:
            with open(f"/proc/{pid}/stat") as f:
                st = f.read()
        except (OSError, ValueError):
            continue
        if "chrom" in st[st.find("(") + 1:st.rfind(")")]:
            fields = st[st.rfind(")") + 2:].split()
            total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return total


def orbit_cameras(scene, n: int, degrees: float = 90.0) -> list[dict]:
    from scanray.renderer import as_camera_dict
    from scanray.view.orbit import orbit

    cam = as_camera_dict(scene.camera)
    step = math.radians(degrees) / max(n, 1)
    out = []
    for _ in range(n):
        cam = orbit(cam, step, 0.0)
        out.append(cam)
    return out


def renderer_target(frames: int, peer_frames: int) -> None:
    import scanray

    r = scanray.Renderer(str(BUNNY), renderer="raster", width=1920, height=1080)
    t0 = time.perf_counter()
    r.render(image_only=True)  # loads the kernels, tessellates, draws the cube map
    first = time.perf_counter() - t0
    cams = orbit_cameras(r.scene, frames)
    times, cpu, stages = [], [], []
    for cam in cams:
        t, c = time.perf_counter(), time.process_time()
        res = r.render(camera=cam, image_only=True)
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
        stages.append(res.stats)
    peer = []
    for cam in cams[:peer_frames]:
        sc = scanray.load_scene(str(BUNNY))
        sc.camera.position, sc.camera.look_at = tuple(cam["position"]), tuple(cam["look_at"])
        t = time.perf_counter()
        scanray.render(sc, renderer="raster", width=1920, height=1080)
        peer.append(time.perf_counter() - t)
    med, pmed = statistics.median(times), statistics.median(peer)
    print(f"## Renderer: bunny 1920x1080, raster, one point light's cube map ({load()})")
    print(f"first frame (kernels, tessellation, cube map): {first:.2f} s")
    print(f"Renderer.render, moving camera: {1 / med:.1f} fps (median {med * 1e3:.1f} ms, "
          f"best {min(times) * 1e3:.1f} ms, {frames} frames; CPU of all threads "
          f"{statistics.median(cpu) * 1e3:.0f} ms a frame)")
    st = {k: statistics.median(x[k] for x in stages) * 1e3 for k in
          ("t_view", "t_shade", "cpu_view", "cpu_shade", "t_transform", "t_setup", "t_bin",
           "t_raster")}
    print("stages, median ms: view pass {t_view:.1f} wall / {cpu_view:.1f} CPU (transform "
          "{t_transform:.1f}, setup {t_setup:.1f}, binning {t_bin:.1f}, scan conversion "
          "{t_raster:.1f} wall), shading {t_shade:.1f} wall / {cpu_shade:.1f} CPU".format(**st))
    print(f"scanray.render, same cameras:   {1 / pmed:.1f} fps (median {pmed * 1e3:.1f} ms, "
          f"{peer_frames} frames, scene file loaded each time)")
    print(f"ratio: {pmed / med:.1f}x faster a frame")


def _start(scene, **opts):
    from scanray.scene.load import load_scene
    from scanray.view.server import ViewServer

    return ViewServer(lambda: load_scene(scene), {"quiet": True, **opts}).start_in_thread()


ORBIT_JS = """
const [seconds, step, least] = [arguments[0], arguments[1], arguments[2]];
const done = arguments[arguments.length - 1];
const s = window.scanray, t0 = performance.now(), n0 = s.drawn.length, l0 = s.latencies.length;
const count = () => s.drawn.slice(n0).filter(d => d.moving).length;
function tick() {
  if (performance.now() - t0 < seconds * 1000 || count() < least) {
    s.move({orbit: [step, 0]});
    requestAnimationFrame(tick);
  } else {
    const moving = s.drawn.slice(n0).filter(d => d.moving);
    done({frames: moving.length, span: moving.length > 1 ?
          (moving[moving.length - 1].t - moving[0].t) / 1000 : 0,
          latencies: s.latencies.slice(l0)});
  }
}
requestAnimationFrame(tick);
"""

STOP_JS = """
const done = arguments[arguments.length - 1];
const s = window.scanray, n0 = s.drawn.length;
s.move({orbit: [0.05, 0]});
const t0 = performance.now() + 300;
setTimeout(() => {
  const t = performance.now();
  s.send({type: "rest"});
  const poll = () => {
    const d = s.drawn.slice(n0).find(d => d.pass === "1 spp" && d.t >= t && d.bottom);
    if (d) done({seconds: (d.t - t) / 1000});
    else if (performance.now() - t > 60000) done({seconds: null});
    else setTimeout(poll, 5);
  };
  poll();
}, 300);
"""


def browser_fps(seconds: float) -> None:
    from browser import chromium_driver, wait_for

    srv = _start(str(BUNNY), renderer="raster", shadows=True)
    d = chromium_driver(1400, 800)
    d.set_script_timeout(seconds + 120)
    try:
        d.get(srv.url + "&size=960x540")
        wait_for(d, "window.scanray && window.scanray.frames > 0", 300)
        # warm until frames flow: kernels, the tessellation for this size, the cube map
        d.execute_async_script(ORBIT_JS, 1.0, 0.02, 3)
        c0, b0 = os.times(), browser_cpu()
        r = d.execute_async_script(ORBIT_JS, seconds, 0.02, 0)
        c1, b1 = os.times(), browser_cpu()
    finally:
        d.quit()
        srv.stop_thread()
    lat = sorted(r["latencies"])
    fps = (r["frames"] - 1) / r["span"] if r["span"] else 0.0
    print(f"## Browser: orbiting the bunny at 960x540 with shadows, raster frames ({load()})")
    server = c1.user + c1.system - c0.user - c0.system
    print(f"{fps:.1f} fps ({r['frames']} frames in {r['span']:.1f} s); CPU a frame: server "
          f"{server / r['frames'] * 1e3:.0f} ms, Chromium {(b1 - b0) / r['frames'] * 1e3:.0f} ms")
    if lat:
        p95 = lat[min(len(lat) - 1, int(0.95 * len(lat)))]
        print(f"move event -> its frame drawn: median {statistics.median(lat):.0f} ms, "
              f"95th percentile {p95:.0f} ms ({len(lat)} frames)")


def browser_refine(repeats: int, screenshot: str | None) -> None:
    from browser import chromium_driver, wait_for

    srv = _start(None)
    d = chromium_driver(1400, 1000)
    d.set_script_timeout(180)
    try:
        d.get(srv.url + "&size=960x540")
        wait_for(d, "document.getElementById('view').dataset.pass === 'final'", 300)
        d.execute_async_script(STOP_JS)  # warm
        times = [d.execute_async_script(STOP_JS)["seconds"] for _ in range(repeats)]
        if screenshot:
            wait_for(d, "document.getElementById('view').dataset.pass === 'final'", 60)
            d.execute_script("window.scanray.send({type: 'pick', x: 600, y: 330})")
            wait_for(d, "document.querySelectorAll('#tree li').length > 0", 60)
            d.execute_script("window.scanray.hot = 2; document.querySelector("
                             "'#tree [data-row=\"2\"]')?.dispatchEvent(new Event('mouseenter'))")
            time.sleep(0.3)
            d.save_screenshot(screenshot)
    finally:
        d.quit()
        srv.stop_thread()
    ok = [t for t in times if t is not None]
    print(f"## Browser: Whitted scene 960x540, camera stops -> full 1-spp ray-traced frame "
          f"drawn ({load()})")
    print(f"median {statistics.median(ok):.3f} s, best {min(ok):.3f} s, worst {max(ok):.3f} s "
          f"({len(ok)} of {len(times)} runs)")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20, help="Renderer frames (1080p)")
    ap.add_argument("--peer-frames", type=int, default=4, help="scanray.render frames")
    ap.add_argument("--seconds", type=float, default=6.0, help="browser orbit seconds")
    ap.add_argument("--repeats", type=int, default=5, help="camera-stop measurements")
    ap.add_argument("--skip-browser", action="store_true")
    ap.add_argument("--skip-renderer", action="store_true")
    ap.add_argument("--screenshot", metavar="PNG", help="save the page with a ray tree")
    a = ap.parse_args()
    import numba

    from scanray.view.server import passive_threads

    # what scanray view does before its first kernel: here before the Renderer's section
    # too, since the setting is read once, when the first parallel kernel starts the threads
    passive_threads()

    print(f"# benchmarks/viewer.py: {os.cpu_count()} CPUs, numba threads "
          f"{numba.get_num_threads()}, OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}")
    if not a.skip_renderer:
        renderer_target(a.frames, a.peer_frames)
    if not a.skip_browser:
        browser_fps(a.seconds)
        browser_refine(a.repeats, a.screenshot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
