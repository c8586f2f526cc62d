// picture.js: one defender's picture of the attackers (SPEC 12.2-12.4) and the defenders'
// communication links (SPEC 12.3), drawn over the map of step k. `drawn` keeps what the last
// frame drew, for the tests (uavReplay.drawn()).
const drawn = { picture: null, links: [] };
const LINK_STYLE = { width: 1.1, dash: [4, 3], alpha: 0.6 };
const ESTIMATE_PX = 4;  // the radius of an estimate's ring

// Whether defender i's picture holds attacker j at step k, where, and its 2-sigma ellipse
// ([semi-major km, semi-minor km, major axis rad], or null: the exact filter records none).
function holds(ep, k, i, j) { return !!ep.a.track_known && ep.a.track_known[(k * N + i) * M + j] === 1; }
function estXY(ep, k, i, j) {  // (no track_pos: every estimate is the true position)
  if (!ep.a.track_pos) return attXY(ep, k, j);
  const o = ((k * N + i) * M + j) * 2;
  return [ep.a.track_pos[o], ep.a.track_pos[o + 1]];
}
function ellipseOf(ep, k, i, j) {
  if (!ep.a.track_ellipse) return null;
  const o = ((k * N + i) * M + j) * 3, e = ep.a.track_ellipse;
  return e[o] > 0 ? [e[o], e[o + 1], e[o + 2]] : null;
}
function defActive(ep, k, i) { return !ep.a.def_active || ep.a.def_active[k * N + i] === 1; }
function hasPictures() { return PAYLOAD.episodes.some((part) => "track_known" in part.arrays); }
function linkRange() { return SC.comms ? SC.comms.range_km : null; }

// The attackers in the game that defender i's picture holds at step k, with their estimates.
function pictureItems(ep, k, i) {
  const items = [];
  for (let j = 0; j < M; j++) {
    if (!attActive(ep, k, j) || !holds(ep, k, i, j)) continue;  // (out of the game: stale)
    items.push({ attacker: j, est: estXY(ep, k, i, j), truth: attXY(ep, k, j), ellipse: ellipseOf(ep, k, i, j) });
  }
  return items;
}

// Defender i's picture: per attacker held, its 2-sigma ellipse, a ring at the estimate and a
// thin line to the true position, in the attacker's colour; a dashed ring marks defender i.
function pictureLayer(ctx, ep, k, i) {
  const items = pictureItems(ep, k, i);
  for (const it of items) {
    const x = sx(it.est[0]), y = sy(it.est[1]), color = attColor(it.attacker);
    ctx.strokeStyle = color; ctx.fillStyle = color;
    if (it.ellipse) {  // world angle theta (counter-clockwise) is -theta on the screen (y down)
      const [a, b, theta] = it.ellipse;
      ctx.beginPath(); ctx.ellipse(x, y, Math.max(a * view.scale, 0.5), Math.max(b * view.scale, 0.5), -theta, 0, 2 * Math.PI);
      ctx.globalAlpha = 0.1; ctx.fill(); ctx.globalAlpha = 0.9; ctx.lineWidth = 1.2; ctx.stroke();
    }
    ctx.globalAlpha = 0.9; ctx.lineWidth = 0.8;
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(sx(it.truth[0]), sy(it.truth[1])); ctx.stroke();
    ctx.lineWidth = 1.5; ctx.beginPath(); ctx.arc(x, y, ESTIMATE_PX, 0, 2 * Math.PI); ctx.stroke();
    ctx.globalAlpha = 1;
  }
  const p = defXY(ep, k, i);
  ctx.setLineDash([3, 2]); ctx.strokeStyle = STYLE.defender; ctx.lineWidth = 1.5;
  ctx.beginPath(); ctx.arc(sx(p[0]), sy(p[1]), 15, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
  return { defender: i, items };
}

// The links of step k: each pair of active defenders within comms.range_km of each other, from
// the recorded positions. With no range limit every pair is linked and nothing is drawn.
function linkPairs(ep, k) {
  const R = linkRange(), pairs = [];
  if (R === null || R === undefined) return pairs;
  for (let i = 0; i < N; i++) {
    if (!defActive(ep, k, i)) continue;
    const p = defXY(ep, k, i);
    for (let n = i + 1; n < N; n++) {
      const q = defXY(ep, k, n);
      if (defActive(ep, k, n) && Math.hypot(p[0] - q[0], p[1] - q[1]) <= R) pairs.push([i, n]);
    }
  }
  return pairs;
}

function linksLayer(ctx, ep, k) {
  const pairs = linkPairs(ep, k);
  ctx.beginPath();
  for (const [i, n] of pairs) {
    const p = defXY(ep, k, i), q = defXY(ep, k, n);
    ctx.moveTo(sx(p[0]), sy(p[1])); ctx.lineTo(sx(q[0]), sy(q[1]));
  }
  ctx.setLineDash(LINK_STYLE.dash); ctx.lineWidth = LINK_STYLE.width;
  ctx.strokeStyle = STYLE.defender; ctx.globalAlpha = LINK_STYLE.alpha; ctx.stroke();
  ctx.globalAlpha = 1; ctx.setLineDash([]);
  return pairs;
}

// The chosen defender's picture as one line of text for its details.
function pictureText(ep, k, i) {
  const items = pictureItems(ep, k, i);
  if (!items.length) return "picture: no attacker";
  return "picture: " + items.map((it) => {
    const off = Math.hypot(it.est[0] - it.truth[0], it.est[1] - it.truth[1]);
    const size = it.ellipse ? ", 2\u03c3 " + fmt2(it.ellipse[0]) + " \u00d7 " + fmt2(it.ellipse[1]) + " km" : "";
    return attLabel(it.attacker) + " " + fmt2(off) + " km off" + size;
  }).join("; ");
}
