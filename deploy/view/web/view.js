// swarm-bc live view: draws a running (or recorded) mission from the frames the server
// streams (/api/stream, server-sent events). The same layers as swarm_render's pictures.
"use strict";

const MODE_COLOURS = ["#1ad91a", "#3366ff", "#ff8c00", "#bf59f2", "#ff0000"];
const MODE_NAMES = ["searching", "leading", "trapping", "finished", "failed"];
const GREYS = [0, 80, 140, 200, 255];
const OBSTACLE = [140, 69, 18];
const TRAIL_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                       "#bcbd22", "#17becf"];
const TRAIL_STEPS = 300;
// The field is drawn as large as the window allows beside the side panel, within these (px).
const MAX_CANVAS = 1400;
const MIN_CANVAS = 240;

const view = {
  header: null, mode: "live", canKill: false, frames: [], finished: false, summary: null,
  // Replay state at frame `applied`.
  applied: -1, visits: null, owners: null, covered: 0, bordersPath: null,
  cellsCanvas: null, cellsImage: null,
  // Playback.
  shown: -1, playing: true, position: 0, lastTime: null,
  scale: 1, source: null,
};

const $ = (id) => document.getElementById(id);

function connect() {
  if (view.source) view.source.close();
  const source = new EventSource("api/stream?from=" + view.frames.length);
  view.source = source;
  source.addEventListener("header", (e) => {
    const msg = JSON.parse(e.data);
    if (!view.header) setUp(msg.header, msg.mode, msg.kill);
  });
  source.addEventListener("steps", (e) => {
    for (const f of JSON.parse(e.data)) view.frames.push(f);
    const canvas = $("field");
    canvas.dataset.updates = String(Number(canvas.dataset.updates || 0) + 1);
    $("seek").max = String(Math.max(0, view.frames.length - 1));
  });
  source.addEventListener("summary", (e) => {
    view.finished = true;
    view.summary = JSON.parse(e.data);
    source.close();
    $("field").dataset.finished = "1";
    $("mode").textContent = view.mode === "replay" ? "replay" : "run ended";
  });
  source.addEventListener("warning", (e) => {
    $("message").textContent = JSON.parse(e.data);
  });
  source.onerror = () => {
    source.close();
    if (!view.finished) setTimeout(connect, 1000);  // the server restarts or the run has not begun
  };
}

function setUp(header, mode, canKill) {
  view.header = header;
  view.mode = mode;
  view.canKill = canKill;
  const [w, h] = header.field;
  fitCanvas();
  $("mission").textContent = `${header.scenario}: ${header.robots} robots, ${header.controller}, seed ${header.seed}, ` +
                             `field ${w} x ${h} m`;
  $("mode").textContent = mode === "replay" ? "replay" : "live";
  $("of").textContent = header.max_steps ? `of at most ${header.max_steps}` : "";
  $("kill-box").style.display = canKill ? "" : "none";
  if (mode === "replay") $("follow").checked = false;
  view.cellsCanvas = document.createElement("canvas");
  view.cellsCanvas.width = header.cols;
  view.cellsCanvas.height = header.rows;
  resetReplay();
}

/// Sizes the canvas so that the whole field fits the window: below the header, beside the
/// side panel (or above it, when the panel wrapped under the canvas).
function fitCanvas() {
  if (!view.header) return;
  const [w, h] = view.header.field;
  const canvas = $("field"), aside = document.querySelector("aside");
  const margin = 16;  // the body's margin and the canvas border, with some room
  const top = canvas.getBoundingClientRect().top + window.scrollY;
  const besidePanel = window.innerWidth - aside.getBoundingClientRect().width - 3 * margin;
  const width = Math.max(MIN_CANVAS, Math.min(MAX_CANVAS, besidePanel));
  const height = Math.max(MIN_CANVAS, Math.min(MAX_CANVAS, window.innerHeight - top - margin));
  view.scale = Math.min(width / w, height / h);
  canvas.width = Math.floor(w * view.scale);
  canvas.height = Math.floor(h * view.scale);
  view.bordersPath = null;  // in pixels of the old scale
  view.dirty = true;
}

window.addEventListener("resize", fitCanvas);

function resetReplay() {
  const h = view.header;
  const n = h.cols * h.rows;
  view.visits = new Uint32Array(n);
  view.owners = new Uint16Array(n);
  view.blocked = new Uint8Array(n);
  for (const c of h.blocked) view.blocked[c] = 1;
  view.covered = 0;
  view.applied = -1;
  view.cellsImage = view.cellsCanvas.getContext("2d").createImageData(h.cols, h.rows);
  for (let c = 0; c < n; ++c) paintCell(c);
  $("events").textContent = "";
}

function paintCell(c) {
  const h = view.header;
  const col = c % h.cols, row = Math.floor(c / h.cols);
  const i = 4 * ((h.rows - 1 - row) * h.cols + col);
  const d = view.cellsImage.data;
  if (view.blocked[c]) {
    d[i] = OBSTACLE[0]; d[i + 1] = OBSTACLE[1]; d[i + 2] = OBSTACLE[2];
  } else {
    const g = GREYS[Math.min(4, view.visits[c])];
    d[i] = g; d[i + 1] = g; d[i + 2] = g;
  }
  d[i + 3] = 255;
}

function applyFrame(f) {
  for (const c of f.visits) {
    if (view.blocked[c]) continue;
    if (view.visits[c]++ === 0) ++view.covered;
    if (view.visits[c] <= 4) paintCell(c);
  }
  if (f.owner_runs) {
    let c = 0;
    for (let i = 0; i + 1 < f.owner_runs.length; i += 2) {
      view.owners.fill(f.owner_runs[i], c, c + f.owner_runs[i + 1]);
      c += f.owner_runs[i + 1];
    }
    view.bordersPath = null;
  }
  logEvents(f);
}

/// The state at frame `target`: forward from the current one, or again from the start.
function replayTo(target) {
  if (target < view.applied) resetReplay();
  while (view.applied < target) applyFrame(view.frames[++view.applied]);
}

function logEvents(f) {
  if (!f.events.length) return;
  const box = $("events");
  for (const e of f.events) {
    if (e.kind.endsWith("contact")) continue;  // many, and in the summary
    const line = document.createElement("div");
    const what = e.kind === "failure" ? `robot ${e.robot} failed (${e.text})`
               : e.kind === "return" ? `robot ${e.robot} is back`
               : e.kind === "detection" ? `target ${e.other} detected by robot ${e.robot}` : e.kind;
    line.textContent = `step ${e.step}: ${what}`;
    box.appendChild(line);
  }
  box.scrollTop = box.scrollHeight;
}

// Mission frame (m, y up) to canvas pixels (y down).
const px = (x, y) => [x * view.scale, (view.header.field[1] - y) * view.scale];

function bordersPath() {
  if (view.bordersPath) return view.bordersPath;
  const h = view.header, L = h.cell_length, o = view.owners;
  const path = new Path2D();
  for (let row = 0; row < h.rows; ++row) {
    for (let col = 0; col < h.cols; ++col) {
      const c = row * h.cols + col;
      if (col + 1 < h.cols && o[c + 1] !== o[c]) {
        path.moveTo(...px((col + 1) * L, row * L));
        path.lineTo(...px((col + 1) * L, (row + 1) * L));
      }
      if (row + 1 < h.rows && o[c + h.cols] !== o[c]) {
        path.moveTo(...px(col * L, (row + 1) * L));
        path.lineTo(...px((col + 1) * L, (row + 1) * L));
      }
    }
  }
  view.bordersPath = path;
  return path;
}

function draw(index) {
  const h = view.header, f = view.frames[index];
  const canvas = $("field"), g = canvas.getContext("2d");
  g.fillStyle = "#000";
  g.fillRect(0, 0, canvas.width, canvas.height);
  if ($("layer-concentration").checked) {
    view.cellsCanvas.getContext("2d").putImageData(view.cellsImage, 0, 0);
    g.imageSmoothingEnabled = false;
    const [x0, y0] = px(0, h.rows * h.cell_length);
    g.drawImage(view.cellsCanvas, x0, y0, h.cols * h.cell_length * view.scale, h.rows * h.cell_length * view.scale);
  }
  if ($("layer-voronoi").checked) {
    g.strokeStyle = "#00bfff";
    g.lineWidth = 1.5;
    g.stroke(bordersPath());
  }
  // Obstacles (moving ones at their centre now).
  let moving = 0;
  g.fillStyle = `rgb(${OBSTACLE.join(",")})`;
  for (const o of h.obstacles) {
    let dx = 0, dy = 0;
    if (o.moving) {
      dx = f.obstacles[2 * moving] - o.centre[0];
      dy = f.obstacles[2 * moving + 1] - o.centre[1];
      ++moving;
    }
    g.beginPath();
    if (o.circle) {
      g.arc(...px(o.centre[0] + dx, o.centre[1] + dy), o.radius * view.scale, 0, 2 * Math.PI);
    } else {
      o.vertices.forEach((v, i) => (i ? g.lineTo : g.moveTo).call(g, ...px(v[0] + dx, v[1] + dy)));
      g.closePath();
    }
    g.fill();
  }
  if ($("layer-trails").checked) {
    const first = Math.max(0, index - Math.ceil(TRAIL_STEPS / Math.max(1, h.every)));
    g.lineWidth = 1.2;
    for (let r = 0; r < h.robots; ++r) {
      g.strokeStyle = TRAIL_COLOURS[r % TRAIL_COLOURS.length];
      g.beginPath();
      let open = false;
      for (let k = first; k <= index; ++k) {
        const rob = view.frames[k].robots[r];
        if (!rob[4]) { open = false; continue; }
        const p = px(rob[0], rob[1]);
        if (open) g.lineTo(...p); else g.moveTo(...p);
        open = true;
      }
      g.stroke();
    }
  }
  // Targets and their trapping rings.
  for (let k = 0; 2 * k + 1 < f.targets.length; ++k) {
    const [x, y] = px(f.targets[2 * k], f.targets[2 * k + 1]);
    if (h.ring_radius > 0) {
      g.setLineDash([4, 3]);
      g.strokeStyle = "#ffd900";
      g.beginPath();
      g.arc(x, y, h.ring_radius * view.scale, 0, 2 * Math.PI);
      g.stroke();
      g.setLineDash([]);
    }
    g.strokeStyle = "#ff00ff";
    g.lineWidth = 2.5;
    g.beginPath();
    g.moveTo(x - 5, y - 5); g.lineTo(x + 5, y + 5); g.moveTo(x - 5, y + 5); g.lineTo(x + 5, y - 5);
    g.stroke();
  }
  // Robots by mode.
  const radius = Math.max(4, h.body_radius * view.scale);
  let drawn = 0, live = [];
  for (let r = 0; r < f.robots.length; ++r) {
    const [x, y, heading, mode, alive] = f.robots[r];
    const [cx, cy] = px(x, y);
    g.beginPath();
    g.arc(cx, cy, radius, 0, 2 * Math.PI);
    g.fillStyle = MODE_COLOURS[alive ? mode : 4];
    g.fill();
    g.strokeStyle = "#000";
    g.lineWidth = 1;
    g.stroke();
    ++drawn;
    if (alive) {
      live.push(r);
      g.strokeStyle = "#fff";
      g.lineWidth = 1.5;
      g.beginPath();
      g.moveTo(cx + radius * Math.cos(heading), cy - radius * Math.sin(heading));
      g.lineTo(cx + (radius + 4) * Math.cos(heading), cy - (radius + 4) * Math.sin(heading));
      g.stroke();
    }
  }
  canvas.dataset.robotsDrawn = String(drawn);
  canvas.dataset.step = String(f.step);
  showNumbers(f, live);
}

function showNumbers(f, live) {
  const h = view.header;
  const pct = h.free_cells ? (100 * view.covered) / h.free_cells : 0;
  $("step").textContent = String(f.step);
  $("coverage").textContent = pct.toFixed(1);
  $("coverage-bar").style.width = pct + "%";
  $("steps-bar").style.width = (h.max_steps ? Math.min(100, (100 * f.step) / h.max_steps) : 0) + "%";
  $("live").textContent = `${live.length} / ${h.robots}`;
  $("seek").value = String(view.shown);
  const select = $("kill-robot");
  const wanted = live.join(",");
  if (select.dataset.ids !== wanted) {
    const chosen = select.value;
    select.textContent = "";
    for (const r of live) select.add(new Option(`robot ${r}`, String(r), false, String(r) === chosen));
    select.dataset.ids = wanted;
  }
}

function frame(time) {
  if (!view.header || view.frames.length === 0) return;
  const dt = view.lastTime === null ? 0 : (time - view.lastTime) / 1000;
  view.lastTime = time;
  const last = view.frames.length - 1;
  if ($("follow").checked) {
    view.position = last;
  } else if (view.playing) {
    view.position = Math.min(last, view.position + (dt * Number($("speed").value)) / Math.max(1, view.header.every));
    if (view.position >= last && view.finished) {
      view.playing = false;  // at the end of a finished run
      $("play").textContent = "play";
    }
  }
  const target = Math.max(0, Math.min(last, Math.floor(view.position)));
  if (target === view.shown && !view.dirty) return;
  replayTo(target);
  view.shown = target;
  view.dirty = false;
  draw(target);
}

$("play").onclick = () => {
  view.playing = !view.playing;
  $("play").textContent = view.playing ? "pause" : "play";
  if (!view.playing) $("follow").checked = false;
  if (view.playing && view.position >= view.frames.length - 1) view.position = 0;
};
$("seek").oninput = () => {
  $("follow").checked = false;
  view.position = Number($("seek").value);
};
for (const id of ["layer-concentration", "layer-voronoi", "layer-trails"]) $(id).onchange = () => { view.dirty = true; };
$("kill").onclick = async () => {
  const robot = $("kill-robot").value;
  if (robot === "") return;
  try {
    const res = await fetch("api/kill?robot=" + encodeURIComponent(robot), { method: "POST", headers: { "X-Swarm-View": "1" } });
    const body = await res.json();
    $("message").textContent = body.message;
  } catch (err) {
    $("message").textContent = "kill failed: " + err;
  }
};

connect();
// A timer rather than requestAnimationFrame: it runs in a hidden or headless page too.
setInterval(() => frame(performance.now()), 40);
