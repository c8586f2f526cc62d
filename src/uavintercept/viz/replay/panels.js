// panels.js: what the page says beside the map: the agents at this step, the chosen agent's
// details, the tooltip, the events list, the layer switches and the legend.
const LAYERS = [
  ["trails", "trajectories, coloured by role"],
  ["fans", "sensor fans"],
  ["cell", "attacker's Voronoi cell (while tracked)"],
  ["assign", "each defender's attacker (assignment lines)"],
  ["links", "communication links between defenders"],
  ["vo", "threat circles and velocity-obstacle cones (while evading)"],
  ["division", "search division"],
  ["sweeps", "planned sweeps"],
  ["marks", "detection, capture and breach marks"],
  ["labels", "agent labels"],
];

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  for (const c of children) e.append(c);
  return e;
}
const fmt2 = (v) => v.toFixed(2);
// Change a node's text only when it differs: unchanged text costs no style or layout work.
function setText(node, text) { if (node.textContent !== text) node.textContent = text; }
const fmtDeg = (rad) => deg360(rad).toFixed(1);

function attackerState(ep, k, j) {
  if (!attActive(ep, k, j)) {
    const dep = ep.marks[j].departure;
    return dep && k >= dep.step ? { capture: "captured", breach: "breached", leaves: "out of the game" }[dep.kind] : "not in the game";
  }
  const parts = [tracked(ep, k, j) ? "tracked" : "untracked"];
  if (ep.a.case) parts.push(evading(ep, k, j) ? "evading: " + caseName(ep.a.case[k * M + j]) : "no threat");
  return parts.join("; ");
}

function defenderTracks(ep, k, i) {
  const parts = [];
  const target = ep.a.target ? ep.a.target[k * N + i] : -1;
  if (target >= 0) parts.push("acts on " + attLabel(target));
  const seen = listOf("a", (j) => sees(ep, k, i, j));
  if (seen.length) parts.push("sees " + seen.join(", "));
  return parts.join("; ") || "\u2014";
}

function attackerTracks(ep, k, j) {
  if (!attActive(ep, k, j)) return "\u2014";
  const parts = [];
  const seen = listOf("d", (i) => attSees(ep, k, j, i));
  if (seen.length) parts.push("sees " + seen.join(", "));
  const known = listOf("d", (i) => knows(ep, k, j, i));
  if (ep.a.known) parts.push("knows " + (known.length ? known.join(", ") : "none"));
  return parts.join("; ") || "\u2014";
}

// One row per agent: label, x, y, heading, role or state, what it tracks.
function agentRows(ep, k) {
  const rows = [];
  for (let i = 0; i < N; i++) {
    const p = defXY(ep, k, i);
    const role = ep.a.role ? roleName(ep.a.role[k * N + i]) : "\u2014";
    rows.push({ team: "d", n: i, label: defLabel(i), color: STYLE.defender, x: p[0], y: p[1], h: defHeading(ep, k, i), state: role, tracks: defenderTracks(ep, k, i) });
  }
  for (let j = 0; j < M; j++) {
    const p = attXY(ep, k, j);
    rows.push({ team: "a", n: j, label: attLabel(j), color: attColor(j), x: p[0], y: p[1], h: attHeading(ep, k, j), state: attackerState(ep, k, j), tracks: attackerTracks(ep, k, j) });
  }
  return rows;
}

function buildAgentTable(tbody) {
  tbody.replaceChildren();
  const cells = [];
  for (let r = 0; r < N + M; r++) {
    const tds = ["agent", "x", "y", "heading", "state", "tracks"].map((c) => el("td", { class: c }));
    const tr = el("tr", {}, ...tds);
    tbody.append(tr);
    cells.push({ tr, tds });
  }
  return cells;
}

function updateAgentTable(cells, ep, k, selected) {
  agentRows(ep, k).forEach((row, r) => {
    const { tr, tds } = cells[r];
    if (tr.dataset.agent !== row.label) { tr.dataset.agent = row.label; tds[0].style.color = row.color; }
    tr.classList.toggle("selected", !!selected && selected.team === row.team && selected.n === row.n);
    const texts = [row.label, fmt2(row.x), fmt2(row.y), fmtDeg(row.h), row.state, row.tracks];
    texts.forEach((text, c) => setText(tds[c], text));
  });
}

// The chosen agent's details, as lines of text.
function agentDetails(ep, k, agent) {
  const row = agentRows(ep, k).find((r) => r.team === agent.team && r.n === agent.n);
  const lines = [
    row.label + (agent.team === "d" ? " (defender)" : " (attacker)"),
    "position (" + fmt2(row.x) + ", " + fmt2(row.y) + ") km",
    "heading " + fmtDeg(row.h) + "\u00b0 (counter-clockwise from +x)",
    (agent.team === "d" ? "role: " : "state: ") + row.state,
    "tracks: " + row.tracks,
  ];
  if (agent.team === "d" && ep.a.track_known) lines.push(pictureText(ep, k, agent.n));
  if (agent.team === "a" && attActive(ep, k, agent.n)) {  // (out of the game: records stale)
    const j = agent.n, o = k * M + j;
    if (ep.a.threats) lines.push("threats: " + (listOf("d", (i) => threat(ep, k, j, i)).join(", ") || "none"));
    if (evading(ep, k, j) && ep.a.dplus) {
      const wish = Math.atan2(Math.sin(ep.a.desired[o] - ep.a.att_heading[o]), Math.cos(ep.a.desired[o] - ep.a.att_heading[o]));
      lines.push("escape margins CCW " + (ep.a.dplus[o] * DEG).toFixed(1) + "\u00b0, CW " + (ep.a.dminus[o] * DEG).toFixed(1) + "\u00b0; wished turn " + (wish * DEG).toFixed(1) + "\u00b0");
    }
    if (ep.a.cell_area && Number.isFinite(ep.a.cell_area[o])) lines.push("Voronoi cell " + ep.a.cell_area[o].toFixed(1) + " km\u00b2");
  }
  return lines;
}

function buildEvents(list, ep, onPick) {
  list.replaceChildren();
  return ep.events.map((ev, n) => {
    const button = el("button", { "data-step": ev.step, "data-kind": ev.kind, type: "button" },
      el("span", { class: "t" }, ev.time_s.toFixed(1) + " s"), " ", ev.text);
    button.style.borderLeftColor = EVENT_COLORS[ev.kind] || "#333";
    button.addEventListener("click", () => onPick(n));
    const li = el("li", {}, button);
    list.append(li);
    return li;
  });
}

function buildLayers(box, layers, onToggle) {
  box.replaceChildren();
  for (const [key, label] of LAYERS) {
    if ((key === "division" || key === "sweeps") && !PAYLOAD.search) continue;
    if (key === "vo" && !PAYLOAD.episodes.some((part) => "threats" in part.arrays)) continue;
    if (key === "assign" && !PAYLOAD.episodes.some((part) => "target" in part.arrays)) continue;
    const links = key === "links" ? linksLabel() : null;
    if (key === "links" && !links) continue;
    const input = el("input", { type: "checkbox", "data-layer": key, id: "layer-" + key });
    input.checked = layers[key];
    input.addEventListener("change", () => onToggle(key, input.checked));
    const row = el("label", { for: "layer-" + key }, input, " " + (links ? links.text : label));
    if (links) {
      row.title = links.title;
      input.disabled = links.off; input.checked = layers[key] && !links.off;
    }
    box.append(row);
  }
}

// The links layer's label and tooltip: drawn only with a finite comms.range_km (with none,
// every pair of defenders is linked: a complete graph, not drawn); not offered at all when the
// defenders' links are perfect (the defaults: every picture is the network's).
function linksLabel() {
  const R = linkRange(), rule = "a link joins two active defenders within comms.range_km of each other (SPEC 12.3), at this step's positions; a message on it can still be delayed (comms.delay_s) or lost (comms.loss). Drawn only when the range is finite.";
  if (R !== null && R !== undefined) return { text: "communication links (defenders within " + R + " km)", title: rule, off: false };
  if (SC.comms && SC.comms.limited) return { text: "communication links: none drawn (no range limit: every pair is linked)", title: rule, off: true };
  return null;
}

// The "picture of" selector: none, or a defender whose picture of the attackers is drawn.
function buildPicture(select, onPick) {
  select.replaceChildren(el("option", { value: "-1" }, "none"));
  for (let i = 0; i < N; i++) select.append(el("option", { value: String(i) }, defLabel(i)));
  select.closest("label").hidden = !hasPictures();
  select.addEventListener("change", () => onPick(Number(select.value)));
}

function svg(inner) {
  const wrap = el("span", { class: "swatch" });
  wrap.innerHTML = '<svg width="30" height="16" viewBox="0 0 30 16">' + inner + "</svg>";
  return wrap;
}

// Legend entries: [layer or "", swatch SVG, text], for what this episode draws.
function legendEntries(ep) {
  const L = [["", '<rect x="2" y="2" width="26" height="12" fill="#fff" stroke="#333" stroke-width="1.2"/>', "region"],
    ["", '<circle cx="15" cy="8" r="6.5" fill="rgba(158,202,225,0.5)" stroke="#3182bd"/>', "protected area"]];
  if (PAYLOAD.search) {
    L.push(["division", '<path d="M2 8H28" stroke="#e6b800" stroke-width="1.3" stroke-dasharray="2 3"/>', "search division"]);
    L.push(["sweeps", '<path d="M2 8H28" stroke="rgba(107,174,214,0.8)" stroke-width="0.8" stroke-dasharray="5 4"/>', "planned sweep"]);
  }
  const used = new Set();
  ep.roleRuns.forEach((runs) => runs.forEach((r) => used.add(r.role)));
  [...used].sort((a, b) => a - b).forEach((code) =>
    L.push(["trails", '<path d="M2 8H28" stroke="' + roleColor(code) + '" stroke-width="2.2"/>', "defender trajectory: " + roleName(code)]));
  L.push(["", '<path d="M11 8L24 4" stroke="' + STYLE.defender + '" stroke-width="2"/><circle cx="11" cy="8" r="4" fill="' + STYLE.defender + '"/>', "defender and its heading (d1, d2, ...)"]);
  for (let j = 0; j < M; j++) {
    const c = attColor(j);
    L.push(["", '<path d="M2 8H18" stroke="' + c + '" stroke-width="1.4" stroke-dasharray="4 3"/><path d="M28 8L20 3.5L20 12.5Z" fill="' + c + '"/>', "attacker " + attLabel(j) + " and its trajectory (hollow once out of the game)"]);
  }
  L.push(["fans", '<path d="M4 8L26 1A14 14 0 0 1 26 15Z" fill="rgba(31,119,180,0.12)" stroke="#1f77b4" stroke-width="0.6"/>', "defender sensor fan"]);
  L.push(["fans", '<path d="M4 8L26 1A14 14 0 0 1 26 15Z" fill="rgba(214,39,40,0.12)" stroke="#d62728" stroke-width="0.6"/>', "attacker sensor fan"]);
  L.push(["cell", '<path d="M3 13L8 2L26 4L24 14Z" fill="rgba(253,174,107,0.25)" stroke="#e6550d"/>', "attacker's Voronoi cell (while tracked)"]);
  if (ep.a.target) L.push(["assign", '<path d="M3 8H27" stroke="#555" stroke-width="0.8" stroke-opacity="0.7"/>', "defender to the attacker it acts on (assignment)"]);
  if (linkRange() !== null && linkRange() !== undefined) L.push(["links", '<path d="M3 8H27" stroke="' + STYLE.defender + '" stroke-width="1.1" stroke-opacity="0.6" stroke-dasharray="4 3"/>', "communication link (defenders within " + linkRange() + " km)"]);
  if (ep.a.track_known) {
    L.push(["picture", '<ellipse cx="15" cy="8" rx="12" ry="6" fill="rgba(85,85,85,0.1)" stroke="#555" stroke-width="1.2"/><circle cx="15" cy="8" r="3" fill="none" stroke="#555" stroke-width="1.5"/>', "the chosen picture's estimate of an attacker and its 2σ ellipse, in its colour"]);
    L.push(["picture", '<circle cx="6" cy="8" r="3" fill="none" stroke="#555" stroke-width="1.5"/><path d="M9 8H22" stroke="#555" stroke-width="0.8"/><path d="M28 8L20 4L20 12Z" fill="#555"/>', "estimate to the true attacker"]);
    L.push(["picture", '<circle cx="15" cy="8" r="6.5" fill="none" stroke="' + STYLE.defender + '" stroke-width="1.5" stroke-dasharray="3 2"/>', "the defender whose picture is drawn"]);
  }
  if (ep.a.threats) {
    L.push(["vo", '<circle cx="15" cy="8" r="6.5" fill="none" stroke="#d62728" stroke-dasharray="2 3"/>', "threat circle (radius " + SC.threat_radius_km + " km) of a threatening defender"]);
    L.push(["vo", '<path d="M2 8L28 2M2 8L28 14" stroke="#d62728" stroke-width="0.8"/>', "velocity-obstacle cone (tangent rays)"]);
    L.push(["vo", '<path d="M3 8H26M21 5L26 8L21 11" fill="none" stroke="#1f3b73" stroke-width="1.2"/>', "threat's velocity"]);
    L.push(["vo", '<path d="M3 8H26M21 5L26 8L21 11" fill="none" stroke="#000" stroke-width="1.2"/>', "attacker heading"]);
    L.push(["vo", '<path d="M3 8H26M21 5L26 8L21 11" fill="none" stroke="#000" stroke-width="1.2" stroke-dasharray="4 3"/>', "heading the evasion chose"]);
  }
  L.push(["marks", '<path d="M15 1L17 6L22 6L18 9.5L19.5 15L15 11.5L10.5 15L12 9.5L8 6L13 6Z" fill="none" stroke="#e6550d" stroke-width="1.3"/>', "first detection by defenders"]);
  L.push(["marks", '<path d="M15 2L20 8L15 14L10 8Z" fill="none" stroke="#e6550d" stroke-width="1.4"/>', "first detection by the attacker"]);
  L.push(["marks", '<path d="M9 2L21 14M9 14L21 2" stroke="#d62728" stroke-width="2.5"/>', "capture"]);
  L.push(["marks", '<rect x="10" y="3" width="10" height="10" fill="#6a3d9a"/>', "breach (or out of the game)"]);
  L.push(["", '<circle cx="15" cy="8" r="6" fill="none" stroke="#ff00aa" stroke-width="2"/>', "chosen agent"]);
  L.push(["", '<path d="M3 6V10H27V6" fill="none" stroke="#333" stroke-width="2"/>', "scale bar"]);
  return L;
}

function buildLegend(list, ep, layers) {
  list.replaceChildren();
  for (const [layer, inner, text] of legendEntries(ep)) {
    const li = el("li", {}, svg(inner), text);
    if (layer) { li.dataset.layer = layer; li.classList.toggle("off", !layers[layer]); }
    list.append(li);
  }
}
