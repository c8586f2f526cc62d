// data.js: the embedded data, decoded once per episode into typed arrays (see episode.py).
const PAYLOAD = JSON.parse(document.getElementById("replay-data").textContent);
const SC = PAYLOAD.scenario;
const STYLE = PAYLOAD.style;
const N = SC.defenders.count;
const M = SC.attackers.count;
const TYPED = {
  f8: Float64Array, f4: Float32Array, i4: Int32Array, i2: Int16Array, i1: Int8Array, u1: Uint8Array,
};
const DEG = 180 / Math.PI;

function decode(packed) {
  const bin = atob(packed.b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new TYPED[packed.dtype](bytes.buffer);
}

function defLabel(i) { return "d" + (i + 1); }
function attLabel(j) { return "a" + (j + 1); }
function attColor(j) { return STYLE.attackers[j % STYLE.attackers.length]; }
function roleName(code) { const r = STYLE.roles[code]; return r ? r[0] : "role " + code; }
function roleColor(code) { const r = STYLE.roles[code]; return r ? r[1] : STYLE.roles[0][1]; }
function caseName(code) { return STYLE.cases[code] || "case " + code; }
function deg360(rad) { const d = (rad * DEG) % 360; return d < 0 ? d + 360 : d; }

const episodeCache = new Map();

function loadEpisode(index) {
  if (episodeCache.has(index)) return episodeCache.get(index);
  const part = PAYLOAD.episodes[index];
  const a = {};
  for (const [name, packed] of Object.entries(part.arrays)) a[name] = decode(packed);
  const ep = { index, part, a, T: part.steps, events: part.events };
  ep.roleRuns = roleRuns(ep);
  ep.marks = marks(ep);
  episodeCache.set(index, ep);
  return ep;
}

// Defender i's trail as runs of one role: segment s (step s to s + 1) has the role of step s.
function roleRuns(ep) {
  const runs = [];
  for (let i = 0; i < N; i++) {
    const list = [];
    for (let s = 0; s < ep.T - 1; s++) {
      const role = ep.a.role ? ep.a.role[s * N + i] : 0;
      const last = list[list.length - 1];
      if (last && last.role === role) last.to = s;
      else list.push({ from: s, to: s, role });
    }
    runs.push(list);
  }
  return runs;
}

// The steps of each attacker's marks: first detections (both ways) and its departure event.
function marks(ep) {
  const out = [];
  for (let j = 0; j < M; j++) {
    const m = { byDefenders: -1, byAttacker: -1, departure: null };
    for (const ev of ep.events) {
      if (ev.attacker !== j) continue;
      if (ev.kind === "detect_by_defenders") m.byDefenders = ev.step;
      if (ev.kind === "detect_by_attacker") m.byAttacker = ev.step;
      if (ev.kind === "capture" || ev.kind === "breach" || ev.kind === "leaves") m.departure = ev;
    }
    out.push(m);
  }
  return out;
}

// Positions, headings and flags of step k.
function defXY(ep, k, i) { const o = (k * N + i) * 2; return [ep.a.def_pos[o], ep.a.def_pos[o + 1]]; }
function attXY(ep, k, j) { const o = (k * M + j) * 2; return [ep.a.att_pos[o], ep.a.att_pos[o + 1]]; }
function defHeading(ep, k, i) { return ep.a.def_heading[k * N + i]; }
function attHeading(ep, k, j) { return ep.a.att_heading[k * M + j]; }
function attActive(ep, k, j) { return ep.a.att_active[k * M + j] === 1; }
function threat(ep, k, j, i) { return !!ep.a.threats && ep.a.threats[(k * M + j) * N + i] === 1; }
function sees(ep, k, i, j) { return !!ep.a.seen_by_defenders && ep.a.seen_by_defenders[(k * N + i) * M + j] === 1; }
function attSees(ep, k, j, i) { return !!ep.a.seen_by_attackers && ep.a.seen_by_attackers[(k * M + j) * N + i] === 1; }
function knows(ep, k, j, i) { return !!ep.a.known && ep.a.known[(k * M + j) * N + i] === 1; }
function tracked(ep, k, j) { return !!ep.a.tracked && ep.a.tracked[k * M + j] === 1; }
function evading(ep, k, j) {
  if (!ep.a.threats || !attActive(ep, k, j)) return false;
  for (let i = 0; i < N; i++) if (threat(ep, k, j, i)) return true;
  return false;
}
function cellOf(ep, k, j) {
  const start = ep.a.cell_start[k * M + j], end = ep.a.cell_start[k * M + j + 1];
  return end - start >= 3 ? ep.a.cell_xy.subarray(2 * start, 2 * end) : null;
}
function listOf(prefix, test) {
  const out = [];
  for (let i = 0; i < (prefix === "d" ? N : M); i++) if (test(i)) out.push(prefix + (i + 1));
  return out;
}
