// ui.js: the page's state, playback, controls, keys and pointer; one requestAnimationFrame loop
// draws only when something changed (a new step, a layer, the view, the chosen agent).
const $ = (id) => document.getElementById(id);
const SPEEDS = [1, 2, 5, 10, 20, 30, 60, 120, 300];  // simulated seconds per second
const state = {
  ep: null, k: 0, cursor: 0, playing: false, lastTs: 0, speed: 30, dirty: true,
  selected: null, hovered: null, layers: Object.fromEntries(LAYERS.map(([key]) => [key, true])),
  picture: -1,  // the defender whose picture is drawn, -1 none (its legend entries: "picture")
  agentCells: null, eventItems: [], currentEvent: -1,
};
const frameLog = [];  // [timestamp ms, draw ms] of each frame drawn while playing
let rafPending = false;
const ICONS = {  // 16 x 16 SVG paths (fonts lack the media-control glyphs)
  first: "M3 2h2v12H3zM14 2L6 8l8 6z", back: "M11 2h2v12h-2zM10 2L2 8l8 6z",
  play: "M4 2l10 6-10 6z", pause: "M4 2h3v12H4zM9 2h3v12H9z",
  forward: "M3 2h2v12H3zM6 2l8 6-8 6z", last: "M11 2h2v12h-2zM2 2l8 6-8 6z",
};
const icon = (name) => '<svg width="14" height="14" viewBox="0 0 16 16" fill="currentColor"><path d="' + ICONS[name] + '"/></svg>';

function schedule() { if (!rafPending) { rafPending = true; requestAnimationFrame(frame); } }
function redraw() { state.dirty = true; schedule(); }

function seek(k) {
  state.k = Math.max(0, Math.min(state.ep.T - 1, Math.round(k)));
  state.cursor = state.k;
  redraw();
}

function setPlaying(on) {
  if (on && state.k >= state.ep.T - 1) seek(0);
  if (state.playing && !on) state.dirty = true;  // the panels catch up with the map
  state.playing = on; state.lastTs = 0;
  $("play").innerHTML = icon(on ? "pause" : "play");
  $("play").setAttribute("aria-label", on ? "pause" : "play");
  schedule();
}

function frame(ts) {
  rafPending = false;
  const ep = state.ep;
  if (state.playing) {
    if (state.lastTs) state.cursor += ((ts - state.lastTs) / 1000) * (state.speed / SC.dt_s);
    state.lastTs = ts;
    const k = Math.min(ep.T - 1, Math.floor(state.cursor));
    if (k !== state.k) { state.k = k; state.dirty = true; }
    if (k >= ep.T - 1) setPlaying(false);
  }
  if (state.dirty) {
    state.dirty = false;
    const ms = render(ts);
    if (state.playing) { frameLog.push([ts, ms]); if (frameLog.length > 5000) frameLog.shift(); }
  }
  if (state.playing) schedule();
}

// While playing, the map (with its time stamp) follows every frame and what is beside it
// (clock, slider, timeline, table, details, events) at PANEL_HZ: redrawing the side panel each
// frame would cost the browser about as much as the map. Paused, everything shows step k.
const PANEL_HZ = 10;
let panelTs = -Infinity;

function render(ts) {
  const ep = state.ep, k = state.k;
  if (state.selected && $("follow").checked) {
    const p = state.selected.team === "d" ? defXY(ep, k, state.selected.n) : attXY(ep, k, state.selected.n);
    view.cx = p[0]; view.cy = p[1];
  }
  const ms = drawMap($("map"), ep, k, state.layers, state.selected, state.hovered, state.picture);
  if (state.playing && ts !== undefined && ts - panelTs < 1000 / PANEL_HZ) return ms;
  panelTs = state.playing && ts !== undefined ? ts : -Infinity;
  drawTimeline($("timeline"), ep, k);
  setText($("time"), "t = " + ep.a.time_s[k].toFixed(1) + " s");
  setText($("step"), "step " + k + " / " + (ep.T - 1));
  if ($("scrub").value !== String(k)) $("scrub").value = String(k);
  updateAgentTable(state.agentCells, ep, k, state.selected);
  const box = $("selected");
  box.hidden = !state.selected;
  if (state.selected) {
    const lines = agentDetails(ep, k, state.selected);
    if (box.dataset.text !== lines.join("\n")) {
      box.replaceChildren(...lines.map((t) => el("div", {}, t)));
      box.dataset.text = lines.join("\n");
    }
  }
  let current = -1;
  ep.events.forEach((ev, n) => { if (ev.step <= k) current = n; });
  if (current !== state.currentEvent) {
    state.eventItems.forEach((li, n) => li.classList.toggle("current", n === current));
    state.currentEvent = current;
    const li = state.eventItems[current], list = $("events");
    if (li && (li.offsetTop < list.scrollTop || li.offsetTop + li.offsetHeight > list.scrollTop + list.clientHeight)) {
      list.scrollTop = li.offsetTop - list.clientHeight / 2;  // keep the current event in view
    }
  }
  return ms;
}

function showEpisode(index) {
  state.ep = loadEpisode(index);
  const part = state.ep.part;
  $("outcome").textContent = part.outcome
    ? part.outcome + (part.outcome === "captured" && part.capturing_defender >= 0 ? " by " + defLabel(part.capturing_defender) : "") + " at " + part.end_time_s.toFixed(1) + " s"
    : "ended at " + part.end_time_s.toFixed(1) + " s";
  $("scrub").max = String(state.ep.T - 1);
  state.agentCells = buildAgentTable(document.querySelector("#agents tbody"));
  state.eventItems = buildEvents($("events"), state.ep, (n) => { setPlaying(false); seek(state.ep.events[n].step); });
  state.currentEvent = -2;
  buildLegend($("legend"), state.ep, state.layers);
  setPlaying(false);
  seek(0);
}

function resize() {
  const box = $("map-box"), map = $("map"), dpr = window.devicePixelRatio || 1;
  view.W = Math.max(50, box.clientWidth); view.H = Math.max(50, box.clientHeight); view.dpr = dpr;
  map.width = Math.round(view.W * dpr); map.height = Math.round(view.H * dpr);
  map.style.width = view.W + "px"; map.style.height = view.H + "px";
  fitView();
  const tl = $("timeline");
  TL.W = Math.max(100, tl.parentElement.clientWidth); TL.dpr = dpr; TL.H = tlHeight();
  tl.width = Math.round(TL.W * dpr); tl.height = Math.round(TL.H * dpr);
  tl.style.width = TL.W + "px"; tl.style.height = TL.H + "px";
  redraw();
}

function setSpeed(n) {
  const i = Math.max(0, Math.min(SPEEDS.length - 1, n));
  state.speed = SPEEDS[i]; $("speed").value = String(SPEEDS[i]);
}

function nextEvent(direction) {
  const evs = state.ep.events;
  const pick = direction > 0 ? evs.find((ev) => ev.step > state.k) : [...evs].reverse().find((ev) => ev.step < state.k);
  if (pick) { setPlaying(false); seek(pick.step); }
}

function onKey(e) {
  if (e.target.tagName === "SELECT" || e.ctrlKey || e.metaKey || e.altKey) return;
  const big = e.shiftKey ? 10 : 1;
  const actions = {
    " ": () => setPlaying(!state.playing),
    ArrowRight: () => { setPlaying(false); seek(state.k + big); },
    ArrowLeft: () => { setPlaying(false); seek(state.k - big); },
    Home: () => { setPlaying(false); seek(0); },
    End: () => { setPlaying(false); seek(state.ep.T - 1); },
    n: () => nextEvent(1), N: () => nextEvent(1), p: () => nextEvent(-1), P: () => nextEvent(-1),
    "+": () => setSpeed(SPEEDS.indexOf(state.speed) + 1), "=": () => setSpeed(SPEEDS.indexOf(state.speed) + 1),
    "-": () => setSpeed(SPEEDS.indexOf(state.speed) - 1),
    0: () => { $("follow").checked = false; fitView(); redraw(); },
    f: () => { $("follow").checked = !$("follow").checked; redraw(); },
    F: () => { $("follow").checked = !$("follow").checked; redraw(); },
    Escape: () => { state.selected = null; redraw(); },
  };
  const act = actions[e.key];
  if (act) { e.preventDefault(); act(); }
}

function pointer() {
  const map = $("map"), tip = $("tooltip");
  let drag = null;
  const local = (e) => { const r = map.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };
  map.addEventListener("mousedown", (e) => { const [x, y] = local(e); drag = { x, y, cx: view.cx, cy: view.cy, moved: false }; });
  window.addEventListener("mouseup", (e) => {
    if (!drag) return;
    if (!drag.moved && e.target === map) { const [x, y] = local(e); state.selected = agentAt(state.ep, state.k, x, y); redraw(); }
    drag = null;
  });
  map.addEventListener("mousemove", (e) => {
    const [x, y] = local(e);
    if (drag && (drag.moved || Math.hypot(x - drag.x, y - drag.y) > 3)) {
      drag.moved = true;
      view.cx = drag.cx - (x - drag.x) / view.scale; view.cy = drag.cy + (y - drag.y) / view.scale;
      redraw(); return;
    }
    const hit = agentAt(state.ep, state.k, x, y);
    const same = hit && state.hovered && hit.team === state.hovered.team && hit.n === state.hovered.n;
    if (!same && (hit || state.hovered)) { state.hovered = hit; redraw(); }
    tip.hidden = !hit;
    if (hit) {
      tip.replaceChildren(...agentDetails(state.ep, state.k, hit).map((t) => el("div", {}, t)));
      tip.style.left = Math.min(x + 14, view.W - tip.offsetWidth - 4) + "px";
      tip.style.top = Math.min(y + 14, view.H - tip.offsetHeight - 4) + "px";
    }
  });
  map.addEventListener("mouseleave", () => { tip.hidden = true; if (state.hovered) { state.hovered = null; redraw(); } });
  map.addEventListener("wheel", (e) => {
    e.preventDefault();
    const [x, y] = local(e), px = wx(x), py = wy(y);
    view.scale *= Math.exp(-e.deltaY * 0.0015);
    view.cx = px - (x - view.W / 2) / view.scale; view.cy = py + (y - view.H / 2) / view.scale;
    redraw();
  }, { passive: false });
  const tl = $("timeline");
  let scrubbing = false;
  const tlSeek = (e) => {
    const r = tl.getBoundingClientRect(), x = e.clientX - r.left, y = e.clientY - r.top;
    const ev = tlEventAt(state.ep, x, y);
    setPlaying(false); seek(ev ? ev.step : tlStep(state.ep, x));
  };
  tl.addEventListener("mousedown", (e) => { scrubbing = true; tlSeek(e); });
  tl.addEventListener("mousemove", (e) => { if (scrubbing) tlSeek(e); });
  window.addEventListener("mouseup", () => { scrubbing = false; });
}

function init() {
  const select = $("episode");
  PAYLOAD.episodes.forEach((part, n) => {
    const text = "episode " + part.episode + (part.outcome ? " (" + part.outcome + ")" : "");
    select.append(el("option", { value: String(n) }, text));
  });
  select.disabled = PAYLOAD.episodes.length < 2;
  select.addEventListener("change", () => showEpisode(Number(select.value)));
  SPEEDS.forEach((v) => $("speed").append(el("option", { value: String(v) }, "\u00d7" + v)));
  $("speed").addEventListener("change", () => { state.speed = Number($("speed").value); });
  setSpeed(SPEEDS.indexOf(30));
  for (const name of ["first", "back", "play", "forward", "last"]) $(name).innerHTML = icon(name);
  $("play").addEventListener("click", () => setPlaying(!state.playing));
  $("first").addEventListener("click", () => { setPlaying(false); seek(0); });
  $("last").addEventListener("click", () => { setPlaying(false); seek(state.ep.T - 1); });
  $("back").addEventListener("click", () => { setPlaying(false); seek(state.k - 1); });
  $("forward").addEventListener("click", () => { setPlaying(false); seek(state.k + 1); });
  $("fit").addEventListener("click", () => { $("follow").checked = false; fitView(); redraw(); });
  $("follow").addEventListener("change", redraw);
  document.querySelector("#agents tbody").addEventListener("click", (e) => {
    const tr = e.target.closest("tr");
    if (!tr) return;
    const label = tr.dataset.agent;
    state.selected = { team: label[0], n: Number(label.slice(1)) - 1 };
    redraw();
  });
  $("scrub").addEventListener("input", () => { setPlaying(false); seek(Number($("scrub").value)); });
  const toggle = (key, on) => {
    state.layers[key] = on;
    document.querySelectorAll('#legend li[data-layer="' + key + '"]').forEach((li) => li.classList.toggle("off", !on));
    redraw();
  };
  state.layers.picture = false;
  buildLayers($("layers"), state.layers, toggle);
  buildPicture($("picture"), (i) => { state.picture = i; toggle("picture", i >= 0); });
  document.addEventListener("keydown", onKey);
  pointer();
  new ResizeObserver(resize).observe($("map-box"));
  const hash = new URLSearchParams(location.hash.slice(1));
  showEpisode(Math.max(0, Math.min(PAYLOAD.episodes.length - 1, Number(hash.get("episode")) || 0)));
  select.value = String(state.ep.index);
  resize();
  if (hash.has("step")) seek(Number(hash.get("step")) || 0);
}

// Read-only figures for the benchmark: frames drawn while playing, and their draw times.
window.uavReplay = Object.freeze({
  stats() {
    const n = frameLog.length, ms = frameLog.map((f) => f[1]).sort((a, b) => a - b);
    const span = n > 1 ? frameLog[n - 1][0] - frameLog[0][0] : 0;
    return {
      frames: n, seconds: span / 1000, fps: span > 0 ? ((n - 1) * 1000) / span : 0,
      draw_ms_mean: n ? ms.reduce((a, b) => a + b, 0) / n : 0,
      draw_ms_p95: n ? ms[Math.min(n - 1, Math.floor(0.95 * n))] : 0, draw_ms_max: n ? ms[n - 1] : 0,
    };
  },
  resetStats() { frameLog.length = 0; },
  // where agent "d1" / "a2" is drawn now: [x, y] in CSS pixels from the map's top-left corner
  agentScreenXY(label) {
    const n = Number(label.slice(1)) - 1;
    const p = label[0] === "d" ? defXY(state.ep, state.k, n) : attXY(state.ep, state.k, n);
    return [sx(p[0]), sy(p[1])];
  },
  screenXY(x, y) { return [sx(x), sy(y)]; },  // where the point (x, y) km is drawn now
  // what the last frame drew of the chosen picture ({defender, items: [{attacker, est, truth,
  // ellipse}]} or null) and the links ([[i, n], ...], defender indices), as plain data
  drawn() { return JSON.parse(JSON.stringify(drawn)); },
});

init();
