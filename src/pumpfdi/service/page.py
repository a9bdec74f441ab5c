"""The service's web page at ``/``: one HTML document, no build step, no external assets.

It polls ``/v1/state`` and ``/v1/diagnoses`` every 2 s and shows the current state, the top
candidates, the health-index trend (an inline SVG) with its maintenance threshold and the
prognosis in words, the source and counters, and the last diagnoses with links to their
reports (``/v1/diagnoses/{id}``). With a token, open it as ``/#token=...``.
"""

# ruff: noqa: E501
# (the page is one HTML/JS string: its lines follow the page, not the Python line length)
from __future__ import annotations

from typing import Final

PAGE: Final = """<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>pumpfdi health monitor</title>
<style>
 body { font: 14px/1.4 system-ui, sans-serif; margin: 1.2em; color: #222; background: #fafafa; }
 h1 { font-size: 1.3em; margin: 0 0 .6em 0; }
 h2 { font-size: 1.05em; margin: 1.2em 0 .4em 0; }
 .row { display: flex; gap: 1.2em; flex-wrap: wrap; }
 .card { background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: .8em 1em;
         min-width: 16em; }
 .state { font-size: 1.6em; font-weight: 600; padding: .1em .5em; border-radius: 4px; }
 .healthy { background: #d8f3dc; color: #1b4332; } .faulty { background: #ffd6d6; color: #7a0000; }
 .unknown { background: #fff3bf; color: #5c4400; } .error, .none { background: #e9ecef; }
 table { border-collapse: collapse; background: #fff; }
 td, th { border: 1px solid #ddd; padding: .25em .6em; text-align: left; }
 .muted { color: #777; } .bad { color: #a00; }
 svg { background: #fff; border: 1px solid #ddd; }
</style>
</head>
<body>
<h1>pumpfdi health monitor <span id="monitor" class="muted"></span></h1>
<div class="row">
 <div class="card"><div>Current state</div>
  <div><span id="state" class="state none">waiting</span></div>
  <div id="top"></div><div id="when" class="muted"></div></div>
 <div class="card"><div>Source</div><div id="source"></div><div id="counters" class="muted"></div>
  <div id="ready"></div></div>
</div>
<h2>Health trend <select id="index"></select></h2>
<svg id="trend" width="640" height="220" role="img" aria-label="health index trend"></svg>
<div id="prognosis"></div>
<h2>Last diagnoses</h2>
<table><thead><tr><th>id</th><th>time (UTC)</th><th>kind</th><th>state</th><th>top fault</th>
<th>severity</th><th>confidence</th><th>report</th></tr></thead><tbody id="history"></tbody></table>
<script>
"use strict";
const token = new URLSearchParams(location.hash.slice(1)).get("token");
const headers = token ? {"Authorization": "Bearer " + token} : {};
let chosen = null;
function fmt(x, d) { return (x === null || x === undefined) ? "-" : Number(x).toPrecision(d || 3); }
function text(id, s) { document.getElementById(id).textContent = s; }
async function get(path) {
  const r = await fetch(path, {headers});
  if (!r.ok) { throw new Error(path + ": HTTP " + r.status); }
  return r.json();
}
function drawTrend(trend) {
  const svg = document.getElementById("trend");
  while (svg.firstChild) { svg.removeChild(svg.firstChild); }
  const ns = "http://www.w3.org/2000/svg";
  const W = 640, H = 220, L = 50, R = 10, T = 10, B = 30;
  const add = (tag, attrs, body) => { const e = document.createElementNS(ns, tag);
    for (const k in attrs) { e.setAttribute(k, attrs[k]); } if (body) { e.textContent = body; }
    svg.appendChild(e); return e; };
  if (!trend || !trend.points.length) { add("text", {x: 20, y: 110}, "no points yet"); return; }
  const xs = trend.points.map(p => p[0]), ys = trend.points.map(p => p[2]);
  let y0 = Math.min(...ys), y1 = Math.max(...ys);
  if (trend.threshold !== null) { y0 = Math.min(y0, trend.threshold); y1 = Math.max(y1, trend.threshold); }
  if (y1 === y0) { y1 = y0 + 1; }
  const x0 = Math.min(...xs), x1 = Math.max(Math.max(...xs), x0 + 1);
  const X = x => L + (x - x0) / (x1 - x0) * (W - L - R);
  const Y = y => H - B - (y - y0) / (y1 - y0) * (H - T - B);
  add("line", {x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: "#999"});
  add("line", {x1: L, y1: T, x2: L, y2: H - B, stroke: "#999"});
  add("text", {x: 2, y: Y(y1) + 4, "font-size": 11}, fmt(y1));
  add("text", {x: 2, y: Y(y0) + 4, "font-size": 11}, fmt(y0));
  add("text", {x: W / 2 - 20, y: H - 8, "font-size": 11}, "flight");
  if (trend.threshold !== null) {
    add("line", {x1: L, y1: Y(trend.threshold), x2: W - R, y2: Y(trend.threshold),
                 stroke: "#c00", "stroke-dasharray": "5,4"});
    add("text", {x: W - 120, y: Y(trend.threshold) - 4, fill: "#c00", "font-size": 11},
        "threshold " + fmt(trend.threshold));
  }
  const d = trend.points.map((p, i) => (i ? "L" : "M") + X(p[0]) + " " + Y(p[2])).join(" ");
  add("path", {d: d, fill: "none", stroke: "#1c6dd0", "stroke-width": 1.5});
  for (const p of trend.points) { add("circle", {cx: X(p[0]), cy: Y(p[2]), r: 2.5, fill: "#1c6dd0"}); }
}
function render(s) {
  text("monitor", s.monitor + " - pumpfdi " + s.version);
  const c = s.current;
  const st = document.getElementById("state");
  st.textContent = c ? c.state : "waiting";
  st.className = "state " + (c ? c.state : "none");
  if (c) {
    text("top", c.top_fault ? ("top: " + c.top_fault + ", severity " + fmt(c.severity, 2) +
      (c.severity_interval ? " [" + c.severity_interval.map(v => fmt(v, 2)).join(", ") + "]" : "") +
      ", confidence " + fmt(c.confidence, 2)) : (c.error ? ("error: " + c.error) :
      ("confidence " + fmt(c.confidence, 2))));
    text("when", "window " + c.window + ", " + c.time_utc + ", latency " + fmt(c.latency_s, 2) + " s");
  }
  const src = s.source;
  text("source", src.source + ": " + src.state + (src.error ? " (" + src.error + ")" : ""));
  const k = s.counters, dec = (k.decoder || {}).counts || {};
  text("counters", "frames " + (dec.frames || 0) + ", samples " + k.windows.samples +
       ", malformed " + (dec.malformed || 0) + ", unknown ids " + (dec.unknown_id || 0) +
       ", windows " + k.windows_diagnosed + " diagnosed / " + k.windows_failed + " failed / " +
       k.windows_dropped + " dropped");
  const rd = document.getElementById("ready");
  rd.textContent = s.ready ? "ready" : "not ready";
  rd.className = s.ready ? "" : "bad";
  const sel = document.getElementById("index");
  const names = Object.keys(s.trends);
  if (sel.options.length !== names.length) {
    sel.innerHTML = "";
    for (const n of names) { const o = document.createElement("option"); o.value = n; o.textContent = n; sel.appendChild(o); }
    const sev = names.filter(n => n.startsWith("severity:"));
    chosen = chosen || (sev.length ? sev[0] : names[0]) || null;
    if (chosen) { sel.value = chosen; }
  }
  const tr = chosen ? s.trends[chosen] : null;
  drawTrend(tr);
  text("prognosis", tr ? ("prognosis: " + tr.prognosis.flights.message) : "no health index yet");
}
function renderHistory(h) {
  const body = document.getElementById("history");
  body.innerHTML = "";
  for (const r of h.items) {
    const tr = document.createElement("tr");
    const cells = [r.id, r.time_utc, r.kind, r.state, r.top_fault || "-", fmt(r.severity, 2),
                   fmt(r.confidence, 2)];
    for (const v of cells) { const td = document.createElement("td"); td.textContent = v; tr.appendChild(td); }
    const td = document.createElement("td"); const a = document.createElement("a");
    a.href = r.href; a.textContent = "report"; td.appendChild(a); tr.appendChild(td);
    body.appendChild(tr);
  }
}
async function refresh() {
  try { render(await get("/v1/state")); renderHistory(await get("/v1/diagnoses?limit=10")); }
  catch (e) { text("ready", String(e)); }
}
document.getElementById("index").addEventListener("change", e => { chosen = e.target.value; refresh(); });
refresh();
setInterval(refresh, 2000);
</script>
</body>
</html>
"""
