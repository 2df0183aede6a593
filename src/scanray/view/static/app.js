// scanray view: draws what the server sends, sends back what the user did.
// Protocol: src/scanray/view/protocol.py. No framework, no build step.
"use strict";

const params = new URLSearchParams(location.search);
const token = params.get("token") || "";
const fixedSize = params.get("size"); // "960x540": a fixed frame size (benchmarks, tests)
const view = document.getElementById("view");
const ctx = view.getContext("2d");
const rays = document.getElementById("rays");
const rctx = rays.getContext("2d");
const $ = (id) => document.getElementById(id);

// what tests and benchmarks read (window.scanray)
const state = {
  frames: 0, drawn: [], latencies: [], sent: new Map(), moveId: 0, seq: -1,
  W: view.width, H: view.height, segments: [], hot: -1, tree: null, stats: null,
  errors: [], connected: false,
};
window.scanray = state;

let ws = null;
function send(m) {
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(m));
}
state.send = send;

function connect() {
  const proto = location.protocol === "https:" ? "wss" : "ws";
  ws = new WebSocket(`${proto}://${location.host}/ws?token=${encodeURIComponent(token)}`);
  ws.binaryType = "arraybuffer";
  ws.onopen = () => { state.connected = true; sendResize(); };
  ws.onclose = () => { state.connected = false; showError("disconnected from the server"); };
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") onText(JSON.parse(ev.data));
    else onFrame(ev.data);
  };
}

// ---- frames -------------------------------------------------------------------------

// createImageBitmap decodes off the main thread; a moving frame that is overtaken by a
// later one before its turn to draw is dropped, not drawn (the latest camera is what counts)
let queue = Promise.resolve(); // decoded in parallel, drawn in arrival order
let movingIn = 0; // moving frames received
function onFrame(buf) {
  const recv = performance.now();
  const n = new DataView(buf).getUint32(4, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 8, n)));
  if (header.moving) header.nth = ++movingIn;
  const blob = new Blob([new Uint8Array(buf, 8 + n)], { type: "image/" + header.format });
  const decoded = createImageBitmap(blob);
  decoded.then(() => { header.decoded = performance.now(); });
  header.recv = recv;
  queue = queue.then(() => decoded).then((bmp) => drawFrame(header, bmp))
    .catch((e) => showError("could not draw a frame: " + e));
}

function drawFrame(h, bmp) {
  if (h.seq < state.seq) { bmp.close(); return; } // a cancelled refinement's late tile
  if (h.moving && h.nth < movingIn) { bmp.close(); state.dropped = (state.dropped || 0) + 1; return; }
  state.seq = h.seq;
  if (h.kind === "frame" && (h.W !== view.width || h.H !== view.height) && h.pass !== "coarse") {
    view.width = rays.width = h.W;
    view.height = rays.height = h.H;
  }
  const sx = view.width / h.W, sy = view.height / h.H;
  ctx.imageSmoothingEnabled = h.pass === "coarse";
  ctx.drawImage(bmp, h.x * sx, h.y * sy, h.w * sx, h.h * sy);
  bmp.close();
  state.W = h.W; state.H = h.H;
  state.frames += 1;
  const now = performance.now();
  state.drawn.push({ t: now, pass: h.pass, kind: h.kind, seq: h.seq, moving: h.moving,
                    bottom: h.y + h.h >= h.H, recv: h.recv, decoded: h.decoded });
  if (state.drawn.length > 2000) state.drawn.splice(0, 1000);
  if (h.ack && state.sent.has(h.ack)) {
    state.latencies.push(now - state.sent.get(h.ack));
    for (const id of state.sent.keys()) if (id <= h.ack) state.sent.delete(id);
  }
  view.dataset.frames = String(state.frames);
  view.dataset.pass = h.pass;
  updateFps();
}

function updateFps() {
  const now = performance.now();
  const recent = state.drawn.filter((d) => d.kind === "frame" && now - d.t < 1000);
  state.fps = recent.length;
}

// ---- messages -----------------------------------------------------------------------

function onText(m) {
  if (m.type === "hello") return onHello(m);
  if (m.type === "stats") return showStats(m);
  if (m.type === "tree") return showTree(m);
  if (m.type === "error") return showError(m.message);
  if (m.type === "scene") { hideError(); return; }
  if (m.type === "camera_toml") {
    const t = $("camera-toml");
    t.value = m.text; t.hidden = false; t.select();
  }
}

function onHello(m) {
  $("scene-name").textContent = m.scene ? "— " + m.scene : "";
  const fill = (id, values) => {
    const s = $(id);
    s.innerHTML = "";
    for (const v of values) s.add(new Option(v.replace("_", " "), v));
  };
  fill("renderer", m.choices.renderer);
  fill("accel", m.choices.accel);
  fill("hidden_surface", m.choices.hidden_surface);
  fill("show", m.choices.view);
  $("spp").max = m.choices.max_spp;
  const o = m.options;
  $("renderer").value = o.renderer; $("accel").value = o.accel;
  $("hidden_surface").value = o.hidden_surface; $("show").value = o.view;
  $("max_depth").value = o.max_depth ?? 5; $("spp").value = o.spp ?? 1;
  $("shadows").checked = !!o.shadows;
}

function showError(msg) {
  const e = $("error");
  e.textContent = msg; e.hidden = false;
  state.errors.push(msg);
}
function hideError() { $("error").hidden = true; }

const STAT_ROWS = [
  ["fps", (s) => state.fps], ["pass", (s) => s.pass], ["renderer", (s) => s.renderer],
  ["accelerator", (s) => s.accel],  // what ran: "auto" resolves per scene
  ["frame s", (s) => s.frame_seconds?.toFixed(3)], ["render s", (s) => s.seconds?.toFixed(3)],
  ["Mrays/s", (s) => s.mrays_per_s?.toFixed(2)], ["rays", (s) => s.rays_total],
  ["primary", (s) => s.rays_primary], ["shadow", (s) => s.rays_shadow],
  ["reflected", (s) => s.rays_reflected], ["refracted", (s) => s.rays_refracted],
  ["tests", (s) => s.intersection_tests], ["nodes", (s) => s.nodes_visited],
  ["triangles drawn", (s) => s.triangles_drawn], ["accel build s", (s) => s.build_seconds?.toFixed(3)],
  ["tessellate s", (s) => s.t_tessellate?.toFixed(3)], ["shadow maps", (s) => s.shadow_maps],
  ["scene setup s", (s) => s.renderer_setup_seconds?.toFixed(3)],
];
// the table is rebuilt at most STATS_MS apart: rebuilding it for every moving frame cost
// the page a style, layout and paint pass a frame
const STATS_MS = 250;
let statsTimer = null, statsAt = 0;
function showStats(s) {
  state.stats = s;
  if (statsTimer !== null) return;
  const wait = Math.max(0, statsAt + STATS_MS - performance.now());
  statsTimer = setTimeout(() => { statsTimer = null; statsAt = performance.now(); drawStats(); },
                          wait);
}
function drawStats() {
  const s = state.stats;
  const t = $("stats");
  t.innerHTML = "";
  for (const [name, f] of STAT_ROWS) {
    const v = f(s);
    if (v === undefined || v === null) continue;
    const r = t.insertRow();
    r.insertCell().textContent = name;
    r.insertCell().textContent = typeof v === "number" ? v.toLocaleString() : v;
  }
}

// ---- the intersection tree ----------------------------------------------------------

const KIND_COLOUR = { primary: "#ffd35c", reflected: "#66ccff", transmitted: "#77ff77",
                      shadow: "#ff8888" };
const fmt3 = (v) => v ? "(" + v.map((x) => x.toFixed(3)).join(", ") + ")" : "-";

function nodeLabel(n) {
  if (n.kind === "shadow") {
    const through = n.light_through ? Math.max(...n.light_through) : 0;
    return `shadow → light ${n.light} ${through > 0 ? "visible" : "blocked by " +
      (n.blocker?.object_name ?? "?")}`;
  }
  const hit = n.hit ? `${n.hit.object_name ?? n.hit.prim_kind} (${n.hit.prim_kind}, prim ` +
    `${n.hit.prim}), t = ${n.hit.t.toFixed(3)}` : "background";
  return `${n.kind} → ${hit}`;
}

function nodeTerms(n) {
  if (n.kind === "shadow" || !n.contribution) return "";
  const c = n.contribution;
  const parts = [["ambient", c.ambient], ["diffuse", c.diffuse], ["specular", c.specular],
    ["emission", c.emission],
    ["background", c.background], ["reflected", c.reflected], ["transmitted", c.transmitted]]
    .filter(([, v]) => v && v.some((x) => x !== 0)).map(([k, v]) => `${k} ${fmt3(v)}`);
  return parts.join(" + ") + ` = ${fmt3(c.total)}`;
}

function buildNode(n) {
  const li = document.createElement("li");
  const div = document.createElement("div");
  div.className = "k-" + n.kind;
  div.dataset.row = n.row;
  div.textContent = nodeLabel(n);
  const terms = nodeTerms(n);
  if (terms) {
    const t = document.createElement("div");
    t.className = "terms"; t.textContent = terms;
    div.appendChild(t);
  }
  div.addEventListener("mouseenter", () => { state.hot = n.row; drawRays(); });
  div.addEventListener("mouseleave", () => { state.hot = -1; drawRays(); });
  li.appendChild(div);
  if (n.children && n.children.length) {
    const ul = document.createElement("ul");
    for (const c of n.children) ul.appendChild(buildNode(c));
    li.appendChild(ul);
  }
  return li;
}

function showTree(m) {
  state.tree = m;
  const box = $("tree");
  box.innerHTML = "";
  const head = document.createElement("p");
  head.textContent = `pixel (${m.x}, ${m.y}): ${m.rays} rays, sum of terms ${fmt3(m.total)}` +
    (m.pixel_value ? `, pixel ${fmt3(m.pixel_value)}` : "");
  box.appendChild(head);
  const ul = document.createElement("ul");
  ul.appendChild(buildNode(m.tree));
  box.appendChild(ul);
  state.segments = m.segments;
  drawRays();
}

function clearTree() {
  if (!state.segments.length) return;
  state.segments = [];
  drawRays();
}

function drawRays() {
  rctx.clearRect(0, 0, rays.width, rays.height);
  const sx = rays.width / state.W, sy = rays.height / state.H;
  for (const s of state.segments) {
    const hot = s.row === state.hot;
    rctx.strokeStyle = KIND_COLOUR[s.kind] || "#fff";
    rctx.lineWidth = hot ? 4 : 1.5;
    rctx.globalAlpha = state.hot < 0 || hot ? 1 : 0.35;
    rctx.beginPath();
    rctx.moveTo(s.a[0] * sx, s.a[1] * sy);
    rctx.lineTo(s.b[0] * sx, s.b[1] * sy);
    rctx.stroke();
  }
  rctx.globalAlpha = 1;
  for (const el of document.querySelectorAll("#tree [data-row]")) {
    el.classList.toggle("hot", Number(el.dataset.row) === state.hot);
  }
}

// ---- input --------------------------------------------------------------------------

function move(m) {
  state.moveId += 1;
  state.sent.set(state.moveId, performance.now());
  clearTree();
  send({ type: "move", id: state.moveId, ...m });
}
state.move = move;
let restTimer = null;
function restSoon() {
  clearTimeout(restTimer);
  restTimer = setTimeout(() => send({ type: "rest" }), 200);
}

let drag = null;
view.addEventListener("contextmenu", (e) => e.preventDefault());
view.addEventListener("pointerdown", (e) => {
  view.setPointerCapture(e.pointerId);
  view.focus();
  drag = { x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY, moved: false,
           pan: e.shiftKey || e.button === 2 };
});
view.addEventListener("pointermove", (e) => {
  if (!drag) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  if (Math.abs(e.clientX - drag.x0) + Math.abs(e.clientY - drag.y0) > 3) drag.moved = true;
  if (!drag.moved || (dx === 0 && dy === 0)) return;
  drag.x = e.clientX; drag.y = e.clientY;
  const h = imageRect().height || 1;
  if (drag.pan) move({ pan: [dx / h, dy / h] });
  else move({ orbit: [Math.PI * dx / h, Math.PI * dy / h] });
});
view.addEventListener("pointerup", (e) => {
  if (!drag) return;
  const d = drag;
  drag = null;
  if (d.moved) send({ type: "rest" });
  else pick(e);
});
view.addEventListener("wheel", (e) => {
  e.preventDefault();
  move({ dolly: Math.exp(Math.max(-5, Math.min(5, e.deltaY * 0.001))) });
  restSoon();
}, { passive: false });
window.addEventListener("keydown", (e) => {
  if (e.target.tagName === "INPUT" || e.target.tagName === "SELECT") return;
  const step = 0.05;
  const k = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] }[e.key];
  if (k) {
    e.preventDefault();
    if (e.shiftKey) move({ pan: [k[0] * step, k[1] * step] });
    else move({ orbit: [k[0] * 10 * step, k[1] * 10 * step] });
    restSoon();
  } else if (e.key === "+" || e.key === "=" || e.key === "-") {
    move({ dolly: e.key === "-" ? 1.1 : 1 / 1.1 });
    restSoon();
  }
});

// where the image lies in the canvas element (object-fit: contain letterboxes it)
function imageRect() {
  const r = view.getBoundingClientRect();
  const s = Math.min(r.width / view.width, r.height / view.height);
  const w = view.width * s, h = view.height * s;
  return { left: r.left + (r.width - w) / 2, top: r.top + (r.height - h) / 2, width: w,
           height: h };
}

function pick(e) {
  const r = imageRect();
  const x = Math.floor((e.clientX - r.left) / r.width * state.W);
  const y = Math.floor((e.clientY - r.top) / r.height * state.H);
  if (x >= 0 && y >= 0 && x < state.W && y < state.H) send({ type: "pick", x, y });
}

// ---- controls -----------------------------------------------------------------------

function sendOptions() {
  clearTree();
  send({ type: "options", renderer: $("renderer").value, accel: $("accel").value,
         max_depth: Number($("max_depth").value), spp: Number($("spp").value),
         shadows: $("shadows").checked, hidden_surface: $("hidden_surface").value,
         view: $("show").value });
}
for (const id of ["renderer", "accel", "max_depth", "spp", "shadows", "hidden_surface", "show"]) {
  $(id).addEventListener("change", sendOptions);
}
$("save-png").addEventListener("click", () => {
  view.toBlob((b) => {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(b); a.download = "scanray-view.png"; a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  }, "image/png");
});
$("save-camera").addEventListener("click", () => send({ type: "camera_toml" }));
$("reset-camera").addEventListener("click", () => { clearTree(); send({ type: "camera", camera: null }); });

function frameSize() {
  if (fixedSize) {
    const [w, h] = fixedSize.split("x").map(Number);
    return [w, h];
  }
  const st = $("stage");
  return [Math.max(8, st.clientWidth), Math.max(8, st.clientHeight)];
}
function sendResize() {
  const [w, h] = frameSize();
  view.width = rays.width = w; view.height = rays.height = h;
  state.W = w; state.H = h;
  send({ type: "resize", width: w, height: h });
}
let resizeTimer = null;
window.addEventListener("resize", () => {
  clearTimeout(resizeTimer);
  resizeTimer = setTimeout(sendResize, 150);
});

connect();
