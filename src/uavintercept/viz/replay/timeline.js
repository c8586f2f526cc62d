// timeline.js: the episode over time: event ticks, each defender's role, each attacker's state
// (in the game, tracked, evading); a cursor at step k. Click or drag to move in time.
const TL = { left: 26, top: 16, row: 8, gap: 2, W: 1, H: 1, dpr: 1, canvas: null, key: "" };
const EVENT_COLORS = {
  launch: "#1f77b4", detect_by_defenders: "#e6550d", detect_by_attacker: "#e6550d", roles: "#2ca02c",
  evasion: "#d62728", track_lost: "#7f7f7f", track_regained: "#7f7f7f",
  capture: "#d62728", breach: "#6a3d9a", leaves: "#6a3d9a", timeout: "#333333",
};

function tlX(ep, k) { return TL.left + (k / Math.max(1, ep.T - 1)) * (TL.W - TL.left - 4); }
function tlStep(ep, px) {
  const f = (px - TL.left) / (TL.W - TL.left - 4);
  return Math.max(0, Math.min(ep.T - 1, Math.round(f * (ep.T - 1))));
}
function tlHeight() { return TL.top + (N + M) * (TL.row + TL.gap) + 4; }

function renderTimeline(ep) {
  const key = [ep.index, TL.W, TL.dpr].join();
  if (TL.canvas && TL.key === key) return TL.canvas;
  TL.canvas = TL.canvas || document.createElement("canvas");
  TL.H = tlHeight();
  TL.canvas.width = Math.round(TL.W * TL.dpr); TL.canvas.height = Math.round(TL.H * TL.dpr);
  const ctx = TL.canvas.getContext("2d");
  ctx.setTransform(TL.dpr, 0, 0, TL.dpr, 0, 0);
  ctx.fillStyle = "#fafafa"; ctx.fillRect(0, 0, TL.W, TL.H);
  ctx.font = "10px sans-serif"; ctx.fillStyle = "#333";
  ctx.fillText("events", 0, 11);
  for (const ev of ep.events) {
    const x = Math.round(tlX(ep, ev.step)) + 0.5;
    ctx.strokeStyle = EVENT_COLORS[ev.kind] || "#333"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(x, 3); ctx.lineTo(x, TL.top - 3); ctx.stroke();
  }
  const span = (y, k0, k1, color) => {
    ctx.fillStyle = color;
    ctx.fillRect(tlX(ep, k0), y, Math.max(1, tlX(ep, k1) - tlX(ep, k0)), TL.row);
  };
  let y = TL.top;
  for (let i = 0; i < N; i++, y += TL.row + TL.gap) {
    ctx.fillStyle = STYLE.defender; ctx.fillText(defLabel(i), 0, y + TL.row);
    for (const run of ep.roleRuns[i]) span(y, run.from, run.to + 1, roleColor(run.role));
  }
  for (let j = 0; j < M; j++, y += TL.row + TL.gap) {
    ctx.fillStyle = attColor(j); ctx.fillText(attLabel(j), 0, y + TL.row);
    let k0 = 0;
    const state = (k) => (!attActive(ep, k, j) ? 0 : evading(ep, k, j) ? 3 : tracked(ep, k, j) ? 2 : 1);
    for (let k = 1; k <= ep.T; k++) {
      if (k < ep.T && state(k) === state(k0)) continue;
      const s = state(k0);
      if (s) span(y, k0, k, ["", "#d9d9d9", "#969696", "#d62728"][s]);
      k0 = k;
    }
  }
  TL.key = key;
  return TL.canvas;
}

function drawTimeline(canvas, ep, k) {
  const ctx = canvas.getContext("2d");
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.drawImage(renderTimeline(ep), 0, 0);
  ctx.setTransform(TL.dpr, 0, 0, TL.dpr, 0, 0);
  const x = Math.round(tlX(ep, k)) + 0.5;
  ctx.strokeStyle = "#ff00aa"; ctx.lineWidth = 1.5;
  ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, TL.H); ctx.stroke();
}

// The event whose tick is within 4 px of px (when py is on the event row), else null.
function tlEventAt(ep, px, py) {
  if (py > TL.top) return null;
  let best = null, bestD = 4;
  for (const ev of ep.events) {
    const d = Math.abs(tlX(ep, ev.step) - px);
    if (d <= bestD) { best = ev; bestD = d; }
  }
  return best;
}
