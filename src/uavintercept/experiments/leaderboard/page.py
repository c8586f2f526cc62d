"""``leaderboard.html``: one self-contained page (no network, no other file).

The ranking as a table sortable by any column (click a header; again to reverse), each
score with its 95% interval, a mark where an entry's interval overlaps the next one's, and
per task a bar chart of the entries' scores with their intervals (inline SVG, drawn by the
page's own script from the JSON it carries). The JSON is ``leaderboard.json``'s content,
made safe to sit inside ``<script>`` (``</`` escaped).
"""

from __future__ import annotations

import html
import json

from uavintercept.records.json_safe import finite

TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>@TITLE@</title>
<style>
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f0f0f0; cursor: pointer; user-select: none; }
th.sorted-asc::after { content: " \\25B2"; } th.sorted-desc::after { content: " \\25BC"; }
td.entry { text-align: left; font-family: monospace; }
td.overlap { color: #a60; }
.task { margin-bottom: 1.5em; }
.bar { fill: #4a7ebb; } .ci { stroke: #222; stroke-width: 1.5; }
.label { font: 12px monospace; } .note { color: #666; }
</style></head>
<body>
<h1>@TITLE@</h1>
<p class="note" id="scoring"></p>
<table id="ranking"><thead><tr>
<th data-key="rank" data-type="num">rank</th>
<th data-key="entry" data-type="text">entry</th>
<th data-key="tasks_played" data-type="num">tasks</th>
<th data-key="mean_score" data-type="num">mean score (%)</th>
<th data-key="mean_score_lo" data-type="num">95% low</th>
<th data-key="mean_score_hi" data-type="num">95% high</th>
<th data-key="overlaps_next" data-type="text">overlaps next</th>
</tr></thead><tbody></tbody></table>
<div id="tasks"></div>
<p class="note" id="left-out"></p>
<script type="application/json" id="board">@DATA@</script>
<script>
"use strict";
const board = JSON.parse(document.getElementById("board").textContent);
const pct = (x) => (x === null ? "\\u2013" : (100 * x).toFixed(1));
document.getElementById("scoring").textContent =
  "Score: " + board.scoring + ", %, with 95% intervals; suite " + board.suite +
  " version " + board.suite_version + ", uavintercept " + board.environment.package_version;
const body = document.querySelector("#ranking tbody");
function cell(text, cls) {
  const td = document.createElement("td");
  td.textContent = text;
  if (cls) td.className = cls;
  return td;
}
function fill(rows) {
  body.replaceChildren();
  for (const r of rows) {
    const tr = document.createElement("tr");
    tr.dataset.entry = r.entry;
    tr.append(cell(String(r.rank)), cell(r.entry, "entry"), cell(String(r.tasks_played)),
      cell(pct(r.mean_score)), cell(pct(r.mean_score_lo)), cell(pct(r.mean_score_hi)),
      cell(r.overlaps_next ? "overlaps" : "", r.overlaps_next ? "overlap" : ""));
    body.append(tr);
  }
}
let rows = board.ranking.slice();
fill(rows);
for (const th of document.querySelectorAll("#ranking th")) {
  th.addEventListener("click", () => {
    const key = th.dataset.key, num = th.dataset.type === "num";
    const asc = !th.classList.contains("sorted-asc");
    for (const o of document.querySelectorAll("#ranking th")) {
      o.classList.remove("sorted-asc", "sorted-desc");
    }
    th.classList.add(asc ? "sorted-asc" : "sorted-desc");
    rows.sort((a, b) => {
      const x = a[key], y = b[key];
      const c = num ? x - y : String(x).localeCompare(String(y));
      return asc ? c : -c;
    });
    fill(rows);
  });
}
const NS = "http://www.w3.org/2000/svg";
function el(name, attrs, text) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}
const tasks = document.getElementById("tasks");
for (const task of board.tasks) {
  const div = document.createElement("div");
  div.className = "task";
  div.dataset.task = task.name;
  const h = document.createElement("h2");
  h.textContent = task.name;
  const p = document.createElement("p");
  p.textContent = task.summary + "; against " + task.opponent + ", " + task.episodes +
    " episodes, seed " + task.seed;
  const res = board.results.filter((r) => r.task === task.name).sort((a, b) => b.score - a.score);
  const W = 640, left = 260, rowH = 22, H = rowH * res.length + 24;
  const svg = el("svg", { width: W, height: H, role: "img" });
  const x = (v) => left + v * (W - left - 20);
  res.forEach((r, i) => {
    const y = 4 + i * rowH;
    svg.append(el("text", { x: 4, y: y + 14, class: "label" }, r.entry));
    const bar = el("rect", { x: left, y: y + 3, width: Math.max(0, x(r.score) - left),
      height: rowH - 8, class: "bar" });
    bar.append(el("title", {}, r.entry + ": " + pct(r.score) + "% [" + pct(r.score_lo) +
      ", " + pct(r.score_hi) + "]"));
    svg.append(bar);
    svg.append(el("line", { x1: x(r.score_lo), x2: x(r.score_hi), y1: y + rowH / 2,
      y2: y + rowH / 2, class: "ci" }));
  });
  for (const v of [0, 0.5, 1]) {
    svg.append(el("text", { x: x(v) - 8, y: H - 4, class: "label" }, String(100 * v)));
  }
  div.append(h, p, svg);
  for (const s of board.skipped.filter((s) => s.task === task.name)) {
    const n = document.createElement("p");
    n.className = "note";
    n.textContent = s.entry + ": not played (" + s.why + ")";
    div.append(n);
  }
  tasks.append(div);
}
if (board.left_out.length) {
  document.getElementById("left-out").textContent =
    "Left out of this suite: " + board.left_out.join("; ");
}
</script>
</body></html>
"""


def page(board: dict) -> str:
    """The whole HTML text of the leaderboard page for ``board`` (``leaderboard.json``)."""
    data = json.dumps(finite(board), separators=(",", ":"), allow_nan=False)
    title = html.escape(f"{board['suite']}: {board['side']}")
    return TEMPLATE.replace("@TITLE@", title).replace("@DATA@", data.replace("</", "<\\/"))
