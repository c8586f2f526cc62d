// draw.js: the map of step k on a canvas. What never changes while playing (region, protected
// area, search division, sweeps) is drawn once per view into a cached canvas and copied.
const COLORS = {
  region: "#333333", outside: "#eef0f2", inside: "#ffffff",
  paFill: "rgba(158, 202, 225, 0.5)", paEdge: "#3182bd",
  division: "#e6b800", sweep: "rgba(107, 174, 214, 0.8)",
  defFan: "#1f77b4", attFan: "#d62728", cellFill: "rgba(253, 174, 107, 0.25)", cellEdge: "#e6550d",
  threat: "#d62728", threatVelocity: "#1f3b73", detection: "#e6550d", capture: "#d62728",
  breach: "#6a3d9a", select: "#ff00aa",
};
const VELOCITY_ARROW_KM = 6;  // a threat's velocity arrow (as the snapshot's evasion overlay)
const HEADING_ARROW_KM = 12;  // the attacker's heading and chosen heading while it evades

const view = { cx: 0, cy: 0, scale: 1, W: 1, H: 1, dpr: 1 };
const sx = (x) => view.W / 2 + (x - view.cx) * view.scale;
const sy = (y) => view.H / 2 - (y - view.cy) * view.scale;
const wx = (px) => view.cx + (px - view.W / 2) / view.scale;
const wy = (py) => view.cy - (py - view.H / 2) / view.scale;

const FIT_MARGIN_PX = { top: 44, bottom: 30, side: 12 };  // room for the time stamp, tools, scale

// The whole region in view, below the time stamp and the tools, above the scale bar.
function fitView() {
  const r = SC.region_km, m = FIT_MARGIN_PX;
  const xs = r.map((p) => p[0]), ys = r.map((p) => p[1]);
  const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  view.scale = Math.max(1e-6, Math.min((view.W - 2 * m.side) / (x1 - x0), (view.H - m.top - m.bottom) / (y1 - y0)));
  view.cx = (x0 + x1) / 2;
  view.cy = (y0 + y1) / 2 + (m.top - m.bottom) / 2 / view.scale;
}

let staticCanvas = null, staticKey = "";

function polygonPath(ctx, pts) {
  ctx.beginPath();
  pts.forEach((p, n) => (n ? ctx.lineTo(sx(p[0]), sy(p[1])) : ctx.moveTo(sx(p[0]), sy(p[1]))));
  ctx.closePath();
}

// The static layer as an ImageBitmap where the browser has OffscreenCanvas: an immutable image
// is copied each frame without the browser snapshotting a canvas first.
function drawStatic(layers) {
  const key = [view.cx, view.cy, view.scale, view.W, view.H, view.dpr, layers.division, layers.sweeps].join();
  if (staticCanvas && key === staticKey) return staticCanvas;
  const width = Math.round(view.W * view.dpr), height = Math.round(view.H * view.dpr);
  const offscreen = typeof OffscreenCanvas === "function";
  const canvas = offscreen ? new OffscreenCanvas(width, height) : document.createElement("canvas");
  canvas.width = width; canvas.height = height;
  const ctx = canvas.getContext("2d");
  ctx.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
  ctx.fillStyle = COLORS.outside; ctx.fillRect(0, 0, view.W, view.H);
  polygonPath(ctx, SC.region_km);
  ctx.fillStyle = COLORS.inside; ctx.fill();
  ctx.lineWidth = 1.2; ctx.strokeStyle = COLORS.region; ctx.stroke();
  const pa = SC.protected_area;
  ctx.beginPath(); ctx.arc(sx(pa.center_km[0]), sy(pa.center_km[1]), pa.radius_km * view.scale, 0, 2 * Math.PI);
  ctx.fillStyle = COLORS.paFill; ctx.fill(); ctx.strokeStyle = COLORS.paEdge; ctx.lineWidth = 1; ctx.stroke();
  if (PAYLOAD.search && layers.sweeps) {
    ctx.setLineDash([5, 4]); ctx.lineWidth = 0.8; ctx.strokeStyle = COLORS.sweep;
    for (const path of PAYLOAD.search.sweeps_km) {
      ctx.beginPath();
      path.forEach((p, n) => (n ? ctx.lineTo(sx(p[0]), sy(p[1])) : ctx.moveTo(sx(p[0]), sy(p[1]))));
      ctx.stroke();
    }
  }
  if (PAYLOAD.search && layers.division) {
    ctx.setLineDash([2, 3]); ctx.lineWidth = 1.3; ctx.strokeStyle = COLORS.division;
    for (const piece of PAYLOAD.search.pieces_km) { polygonPath(ctx, piece); ctx.stroke(); }
  }
  ctx.setLineDash([]);
  scaleBar(ctx);
  if (staticCanvas && staticCanvas.close) staticCanvas.close();
  staticCanvas = offscreen ? canvas.transferToImageBitmap() : canvas;
  staticKey = key;
  return staticCanvas;
}

function scaleBar(ctx) {
  const target = 100 / view.scale, pow = Math.pow(10, Math.floor(Math.log10(target)));
  const km = [1, 2, 5, 10].map((f) => f * pow).filter((v) => v <= target).pop() || pow;
  const x = 12, y = view.H - 14, len = km * view.scale;
  ctx.strokeStyle = "#333"; ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(x, y - 4); ctx.lineTo(x, y); ctx.lineTo(x + len, y); ctx.lineTo(x + len, y - 4); ctx.stroke();
  ctx.fillStyle = "#333"; ctx.font = "12px sans-serif"; ctx.fillText(km + " km", x + len + 6, y + 4);
}

function arrow(ctx, x0, y0, angle, lengthPx, color, dashed) {
  const x1 = x0 + lengthPx * Math.cos(angle), y1 = y0 - lengthPx * Math.sin(angle);
  ctx.strokeStyle = color; ctx.lineWidth = 1.2; ctx.setLineDash(dashed ? [4, 3] : []);
  ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke(); ctx.setLineDash([]);
  const head = 6, a = -angle;
  ctx.beginPath();
  ctx.moveTo(x1 - head * Math.cos(a - 0.45), y1 - head * Math.sin(a - 0.45));
  ctx.lineTo(x1, y1);
  ctx.lineTo(x1 - head * Math.cos(a + 0.45), y1 - head * Math.sin(a + 0.45));
  ctx.stroke();
}

function fan(ctx, xy, heading, sensor, color) {
  const r = sensor[0] * view.scale, half = sensor[1] / DEG, x = sx(xy[0]), y = sy(xy[1]);
  ctx.beginPath();
  if (half >= Math.PI) ctx.arc(x, y, r, 0, 2 * Math.PI);
  else { ctx.moveTo(x, y); ctx.arc(x, y, r, -(heading + half), -(heading - half)); ctx.closePath(); }
  ctx.globalAlpha = 0.12; ctx.fillStyle = color; ctx.fill();
  ctx.globalAlpha = 0.6; ctx.strokeStyle = color; ctx.lineWidth = 0.6; ctx.stroke();
  ctx.globalAlpha = 1;
}

function trails(ctx, ep, k) {
  ctx.lineWidth = 1.6; ctx.lineJoin = "round";
  for (let i = 0; i < N; i++) {
    for (const run of ep.roleRuns[i]) {
      if (run.from >= k) break;
      const end = Math.min(run.to, k - 1) + 1;
      ctx.beginPath();
      let p = defXY(ep, run.from, i); ctx.moveTo(sx(p[0]), sy(p[1]));
      for (let s = run.from + 1; s <= end; s++) { p = defXY(ep, s, i); ctx.lineTo(sx(p[0]), sy(p[1])); }
      ctx.strokeStyle = roleColor(run.role); ctx.stroke();
    }
  }
  ctx.setLineDash([6, 4]); ctx.lineWidth = 1.4;
  for (let j = 0; j < M; j++) {
    ctx.beginPath();
    for (let s = 0; s <= k; s++) {
      const p = attXY(ep, s, j);
      if (s) ctx.lineTo(sx(p[0]), sy(p[1])); else ctx.moveTo(sx(p[0]), sy(p[1]));
    }
    ctx.strokeStyle = attColor(j); ctx.stroke();
  }
  ctx.setLineDash([]);
}

function cells(ctx, ep, k) {
  for (let j = 0; j < M; j++) {
    const c = cellOf(ep, k, j);
    if (!c) continue;
    ctx.beginPath();
    for (let v = 0; v < c.length; v += 2) (v ? ctx.lineTo : ctx.moveTo).call(ctx, sx(c[v]), sy(c[v + 1]));
    ctx.closePath();
    ctx.fillStyle = COLORS.cellFill; ctx.fill(); ctx.strokeStyle = COLORS.cellEdge; ctx.lineWidth = 1; ctx.stroke();
  }
}

function evasionOverlay(ctx, ep, k) {
  const d = SC.threat_radius_km;
  for (let j = 0; j < M; j++) {
    if (!evading(ep, k, j)) continue;
    const a = attXY(ep, k, j), ax = sx(a[0]), ay = sy(a[1]);
    for (let i = 0; i < N; i++) {
      if (!threat(ep, k, j, i)) continue;
      const x = defXY(ep, k, i), o = (k * M + j) * N + i;
      ctx.setLineDash([2, 3]); ctx.strokeStyle = COLORS.threat; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.arc(sx(x[0]), sy(x[1]), d * view.scale, 0, 2 * Math.PI); ctx.stroke();
      ctx.setLineDash([]);
      arrow(ctx, sx(x[0]), sy(x[1]), defHeading(ep, k, i), VELOCITY_ARROW_KM * view.scale, COLORS.threatVelocity, false);
      const phi = ep.a.cone_phi[o], gamma = ep.a.cone_gamma[o];
      const reach = Math.max(Math.hypot(x[0] - a[0], x[1] - a[1]), d) * 1.3 * view.scale;
      ctx.strokeStyle = COLORS.threat; ctx.lineWidth = 0.8; ctx.globalAlpha = 0.8;
      for (const side of [-1, 1]) {  // the cone's tangent rays, SPEC 1.1
        const ang = phi + side * gamma;
        ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(ax + reach * Math.cos(ang), ay - reach * Math.sin(ang)); ctx.stroke();
      }
      ctx.globalAlpha = 1;
    }
    arrow(ctx, ax, ay, attHeading(ep, k, j), HEADING_ARROW_KM * view.scale, attColor(j), false);
    if (ep.a.desired) arrow(ctx, ax, ay, ep.a.desired[k * M + j], HEADING_ARROW_KM * view.scale, attColor(j), true);
  }
}

function star(ctx, x, y, r) {
  ctx.beginPath();
  for (let n = 0; n < 10; n++) {
    const ang = -Math.PI / 2 + (n * Math.PI) / 5, rr = n % 2 ? r * 0.45 : r;
    (n ? ctx.lineTo : ctx.moveTo).call(ctx, x + rr * Math.cos(ang), y + rr * Math.sin(ang));
  }
  ctx.closePath();
}

function markSymbol(ctx, kind, x, y) {
  ctx.lineWidth = 1.5;
  if (kind === "detect_by_defenders") { star(ctx, x, y, 9); ctx.strokeStyle = COLORS.detection; ctx.stroke(); }
  else if (kind === "detect_by_attacker") {
    ctx.beginPath(); ctx.moveTo(x, y - 6); ctx.lineTo(x + 5, y); ctx.lineTo(x, y + 6); ctx.lineTo(x - 5, y); ctx.closePath();
    ctx.strokeStyle = COLORS.detection; ctx.stroke();
  } else if (kind === "capture") {
    ctx.lineWidth = 2.5; ctx.strokeStyle = COLORS.capture;
    ctx.beginPath(); ctx.moveTo(x - 6, y - 6); ctx.lineTo(x + 6, y + 6); ctx.moveTo(x - 6, y + 6); ctx.lineTo(x + 6, y - 6); ctx.stroke();
  } else if (kind === "breach" || kind === "leaves") {
    ctx.fillStyle = COLORS.breach; ctx.fillRect(x - 5, y - 5, 10, 10);
  }
}

function marksLayer(ctx, ep, k) {
  for (let j = 0; j < M; j++) {
    const m = ep.marks[j];
    for (const [step, kind] of [[m.byDefenders, "detect_by_defenders"], [m.byAttacker, "detect_by_attacker"]]) {
      if (step >= 0 && k >= step) { const p = attXY(ep, step, j); markSymbol(ctx, kind, sx(p[0]), sy(p[1])); }
    }
    if (m.departure && k >= m.departure.step) {
      const p = attXY(ep, m.departure.step, j); markSymbol(ctx, m.departure.kind, sx(p[0]), sy(p[1]));
    }
  }
}

function agents(ctx, ep, k, layers, picked) {
  ctx.font = "bold 11px sans-serif";
  for (let i = 0; i < N; i++) {
    const p = defXY(ep, k, i), x = sx(p[0]), y = sy(p[1]), h = defHeading(ep, k, i);
    ctx.strokeStyle = STYLE.defender; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + 11 * Math.cos(h), y - 11 * Math.sin(h)); ctx.stroke();
    ctx.beginPath(); ctx.arc(x, y, 4, 0, 2 * Math.PI); ctx.fillStyle = STYLE.defender; ctx.fill();
    if (layers.labels) { ctx.fillStyle = STYLE.defender; ctx.fillText(defLabel(i), x + 6, y - 6); }
  }
  for (let j = 0; j < M; j++) {
    const p = attXY(ep, k, j), x = sx(p[0]), y = sy(p[1]), h = attHeading(ep, k, j), live = attActive(ep, k, j);
    ctx.beginPath();
    ctx.moveTo(x + 9 * Math.cos(h), y - 9 * Math.sin(h));
    ctx.lineTo(x + 6 * Math.cos(h + 2.5), y - 6 * Math.sin(h + 2.5));
    ctx.lineTo(x + 6 * Math.cos(h - 2.5), y - 6 * Math.sin(h - 2.5));
    ctx.closePath();
    ctx.fillStyle = attColor(j); ctx.strokeStyle = attColor(j); ctx.lineWidth = 1.5;
    if (live) ctx.fill(); else { ctx.globalAlpha = 0.6; ctx.stroke(); ctx.globalAlpha = 1; }
    if (layers.labels) { ctx.fillStyle = attColor(j); ctx.fillText(attLabel(j), x + 8, y + 14); }
  }
  for (const [agent, width] of picked) {
    if (!agent) continue;
    const p = agent.team === "d" ? defXY(ep, k, agent.n) : attXY(ep, k, agent.n);
    ctx.beginPath(); ctx.arc(sx(p[0]), sy(p[1]), 11, 0, 2 * Math.PI);
    ctx.strokeStyle = COLORS.select; ctx.lineWidth = width; ctx.stroke();
  }
}

// A thin line from each defender to the attacker it acts on at step k (defenders.target),
// in that attacker's colour; one path per attacker.
function assignments(ctx, ep, k) {
  ctx.lineWidth = 0.8; ctx.globalAlpha = 0.7;
  for (let j = 0; j < M; j++) {
    if (!attActive(ep, k, j)) continue;
    const q = attXY(ep, k, j), qx = sx(q[0]), qy = sy(q[1]);
    ctx.beginPath();
    let any = false;
    for (let i = 0; i < N; i++) {
      if (ep.a.target[k * N + i] !== j) continue;
      const p = defXY(ep, k, i);
      ctx.moveTo(sx(p[0]), sy(p[1])); ctx.lineTo(qx, qy); any = true;
    }
    if (any) { ctx.strokeStyle = attColor(j); ctx.stroke(); }
  }
  ctx.globalAlpha = 1;
}

function timeStamp(ctx, ep, k) {
  const text = "t = " + ep.a.time_s[k].toFixed(1) + " s";
  ctx.font = "bold 15px sans-serif";
  const w = ctx.measureText(text).width;
  ctx.fillStyle = "rgba(255, 255, 255, 0.85)"; ctx.fillRect(8, 8, w + 12, 24);
  ctx.fillStyle = "#222"; ctx.fillText(text, 14, 26);
}

// Draw step k of ep, with defender `picture`'s picture (-1: none); returns the milliseconds.
function drawMap(canvas, ep, k, layers, selected, hovered, picture) {
  const t0 = performance.now();
  const ctx = canvas.getContext("2d", { alpha: false });  // opaque: cheaper to composite
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.drawImage(drawStatic(layers), 0, 0);
  ctx.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
  if (layers.cell) cells(ctx, ep, k);
  if (layers.fans) {
    for (let i = 0; i < N; i++) fan(ctx, defXY(ep, k, i), defHeading(ep, k, i), SC.sensors.defenders, COLORS.defFan);
    for (let j = 0; j < M; j++) if (attActive(ep, k, j)) fan(ctx, attXY(ep, k, j), attHeading(ep, k, j), SC.sensors.attackers, COLORS.attFan);
  }
  drawn.links = layers.links ? linksLayer(ctx, ep, k) : [];
  if (layers.trails) trails(ctx, ep, k);
  if (layers.assign && ep.a.target) assignments(ctx, ep, k);
  if (layers.vo) evasionOverlay(ctx, ep, k);
  if (layers.marks) marksLayer(ctx, ep, k);
  drawn.picture = picture >= 0 ? pictureLayer(ctx, ep, k, picture) : null;
  agents(ctx, ep, k, layers, [[selected, 2.5], [hovered, 1]]);
  timeStamp(ctx, ep, k);
  return performance.now() - t0;
}

// The agent under screen point (px, py) within 12 px, or null.
function agentAt(ep, k, px, py) {
  let best = null, bestD = 12;
  const test = (team, n, p) => {
    const dist = Math.hypot(sx(p[0]) - px, sy(p[1]) - py);
    if (dist < bestD) { bestD = dist; best = { team, n }; }
  };
  for (let i = 0; i < N; i++) test("d", i, defXY(ep, k, i));
  for (let j = 0; j < M; j++) test("a", j, attXY(ep, k, j));
  return best;
}
