// FlexiFly page: plain JavaScript, no build step, no external assets.
// Talks to the JSON API of flexifly.web.app; follows every stored event through the server-sent event stream
// (read with fetch so the bearer token travels in a header, never in a URL).
"use strict";

const $ = (id) => document.getElementById(id);
const LOOPBACK = ["127.0.0.1", "localhost", "[::1]", "::1"].includes(location.hostname);
const FINAL = ["answered", "failed", "cancelled", "interrupted"];
const SVGNS = "http://www.w3.org/2000/svg";
const S = {
  token: null, map: null, lastSeq: 0, missionId: null, detail: null, seen: 0, track: [], readings: [],
  question: null, drone: null, busy: null, loading: false, pending: [], stops: 0, done: 0, visited: new Set(), cams: [], drawQueued: false,
};

// ---------------------------------------------------------------- API
function authHeaders() { return S.token ? { Authorization: "Bearer " + S.token } : {}; }

async function api(path, opts = {}) {
  const headers = Object.assign({ Accept: "application/json" }, authHeaders(), opts.headers || {});
  if (opts.body !== undefined) headers["Content-Type"] = "application/json";
  const r = await fetch(path, { method: opts.method || "GET", headers,
    body: opts.body !== undefined ? JSON.stringify(opts.body) : undefined });
  let doc = null;
  try { doc = await r.json(); } catch (_) { doc = null; }
  if (!r.ok) {
    const err = new Error((doc && doc.detail) || r.statusText || ("HTTP " + r.status));
    err.status = r.status; err.doc = doc || {};
    throw err;
  }
  return doc;
}

// Images: loopback pages read without a token; elsewhere fetch with the header and show a blob.
async function setImg(img, url) {
  if (LOOPBACK || !S.token) { img.src = url; return; }
  try {
    const r = await fetch(url, { headers: authHeaders() });
    if (!r.ok) return;
    const old = img.dataset.blob;
    img.src = img.dataset.blob = URL.createObjectURL(await r.blob());
    if (old) URL.revokeObjectURL(old);
  } catch (_) { /* keep the last image */ }
}

function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}
function svg(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
// a clarification option as every surface shows it (store/narrate.option_line: the CLI and MQTT say the same)
const optionLine = (o) => o.number + ". " + (o.text || "");
const fmt = (v, d = 1) => (typeof v === "number" && isFinite(v) ? v.toFixed(d) : "–");
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
function msg(text, bad) { const m = $("ask-msg"); m.textContent = text || ""; m.classList.toggle("err", !!bad); }

// ---------------------------------------------------------------- token
function loadToken() {
  const m = location.hash.match(/token=([A-Za-z0-9_\-]+)/);
  if (m) {
    localStorage.setItem("flexifly.token", m[1]);
    history.replaceState(null, "", location.pathname + location.search);
  }
  S.token = localStorage.getItem("flexifly.token");
  $("token-btn").textContent = S.token ? "Token ✓" : "Token";
}
function askToken(why) {
  const d = $("token-dialog");
  d.querySelector("p").textContent = (why ? why + " " : "") +
    "Paste the token that flexifly serve printed on its first start (or make one with: flexifly token).";
  $("token-input").value = "";
  if (!d.open) d.showModal();
}

// ---------------------------------------------------------------- geometry
function pt(o) {
  if (!o) return null;
  if (Array.isArray(o) && o.length >= 2 && typeof o[0] === "number") return [o[0], o[1]];
  if (typeof o.x_m === "number" && typeof o.y_m === "number") return [o.x_m, o.y_m];
  if (o.spot) return pt(o.spot);
  if (o.at) return pt(o.at);
  if (o.position) return pt(o.position);
  if (o.pose) return pt(o.pose);
  return null;
}
function px(p) {
  const m = S.map;
  return [m.margin_px + (p[0] - m.x0_m) * m.scale_px_per_m, m.margin_px + (m.y1_m - p[1]) * m.scale_px_per_m];
}
function boxM(r) {
  const b = r.box_m || r.bbox_m || r.rect_m;
  if (Array.isArray(b) && b.length === 4) return b;
  if (typeof r.x0_m === "number") return [r.x0_m, r.y0_m, r.x1_m, r.y1_m];
  return null;
}

// ---------------------------------------------------------------- map
async function loadMap() {
  S.map = await api("/api/map");
  const m = S.map;
  $("scenario").textContent = m.scenario;
  const cropW = 2 * m.margin_px + (m.x1_m - m.x0_m) * m.scale_px_per_m; // the plan without its legend column
  const box = $("map");
  box.style.aspectRatio = cropW + " / " + m.height_px;
  const inner = $("map-inner");
  inner.style.width = (100 * m.width_px / cropW) + "%";
  inner.style.height = "100%";
  $("overlay").setAttribute("viewBox", "0 0 " + m.width_px + " " + m.height_px);
  $("overlay").setAttribute("preserveAspectRatio", "none");
  refreshPlan();
}
function refreshPlan() {
  // the plain plan: the overlay draws the mission (route, places, readings), so no value is printed twice
  setImg($("plan"), "/api/plan.png?t=" + Date.now());
}
function queueDraw() {
  if (S.drawQueued) return;
  S.drawQueued = true;
  requestAnimationFrame(() => { S.drawQueued = false; drawOverlay(); });
}

function candidatesOf(d) {
  const out = [];
  const legs = (d && d.result && d.result.legs) || [];
  for (const leg of legs) for (const c of leg.candidates || []) out.push(c);
  if (!out.length && d && d.perception) for (const c of d.perception.candidates || []) out.push(c);
  return out;
}
function routeOf(d) {
  const r = d && d.route;
  if (!r) return [];
  let list = r.route || r.points || r.stops || r.targets || r.waypoints || [];
  if (Array.isArray(r.stages)) list = r.stages.flatMap((s) => s.targets || []);
  return list.map(pt).filter(Boolean);
}

function drawOverlay() {
  const m = S.map;
  if (!m) return;
  const g = $("overlay");
  g.replaceChildren();
  const s = m.scale_px_per_m;
  const d = S.detail;
  const per = (d && d.perception) || {};
  const regions = (per.regions_m || []).map((b) => ({ box_m: b })).concat(per.regions || []);
  for (const r of regions) {
    const b = Array.isArray(r) ? null : boxM(r); // bare arrays are mosaic pixels: not drawable on the plan
    if (!b) continue;
    const a = px([b[0], b[3]]), c = px([b[2], b[1]]);
    svg("rect", { class: "region", x: a[0], y: a[1], width: c[0] - a[0], height: c[1] - a[1], rx: 4 }, g);
  }
  if (m.station) {
    const c = px(pt(m.station)), h = 0.3 * s;
    svg("rect", { class: "station", x: c[0] - h, y: c[1] - h, width: 2 * h, height: 2 * h, rx: 4 }, g);
  }
  for (const p of m.people) {
    const c = px(pt(p));
    svg("circle", { class: "person", cx: c[0], cy: c[1], r: 0.16 * s }, g).appendChild(titleOf(p.id + " (" + p.posture + ")"));
  }
  const route = routeOf(d);
  if (route.length > 1) svg("polyline", { class: "route", points: route.map((p) => px(p).join(",")).join(" ") }, g);
  const cands = candidatesOf(d).filter((c) => pt(c)).map((c) => [c, px(pt(c))]);
  const rc = 0.22 * s;
  const placed = cands.map(([, q]) => [q[0] - rc, q[1] - rc, q[0] + rc, q[1] + rc]); // labels avoid the circles too
  for (const [c, q] of cands) {
    const cls = "cand" + (isAnswer(c) ? " best" : c.verdict === false || c.ruled_out ? " no" : "");
    svg("circle", { class: cls, cx: q[0], cy: q[1], r: rc }, g).appendChild(titleOf(candText(c)));
  }
  for (const [c, q] of cands) {
    const t = svg("text", { class: "label" }, g);
    t.textContent = placeName(c.label, c.x_m, c.y_m) + (typeof c.value === "number" ? " " + valueText(c.value, c.unit) : "");
    placeLabel(t, q, 0.26 * s, placed);
  }
  if (S.track.length > 1) svg("polyline", { class: "track", points: S.track.map((p) => px(p).join(",")).join(" ") }, g);
  for (const o of (S.question && S.question.options) || []) {
    const p = pt(o);
    if (!p) continue;
    const q = px(p);
    const spot = svg("circle", { class: "spot", cx: q[0], cy: q[1], r: 0.3 * s, tabindex: 0, role: "button",
      "data-option": o.number, "aria-label": "deliver to " + o.text }, g);
    spot.appendChild(titleOf(optionLine(o)));
    spot.addEventListener("click", () => sendAnswer(String(o.number)));
    const t = svg("text", { class: "spot-n", x: q[0] - 5, y: q[1] + 6 }, g);
    t.textContent = String(o.number);
  }
  const dp = S.drone && S.drone.localized !== false ? pt(S.drone) : (S.track.length ? S.track[S.track.length - 1] : null);
  if (dp) {
    const c = px(dp);
    svg("circle", { class: "halo", cx: c[0], cy: c[1], r: 0.32 * s }, g);
    svg("circle", { id: "drone-dot", class: "drone", cx: c[0], cy: c[1], r: 0.14 * s }, g).appendChild(titleOf("drone"));
  }
}
// Is candidate/reading `c` one of the answer's locations? Matched by position (labels like "chair" repeat).
function isAnswer(c) {
  const p = pt(c) || pt(parseAt(c.label || c.target || ""));
  if (!p) return false;
  return ((S.detail && S.detail.result && S.detail.result.locations) || []).some((l) => Math.hypot(l.x_m - p[0], l.y_m - p[1]) < 0.15);
}
function parseAt(label) { // "chair@3.48,5.74" -> [3.48, 5.74]
  const m = /@(-?[\d.]+),(-?[\d.]+)/.exec(label);
  return m ? [Number(m[1]), Number(m[2])] : null;
}
// Put label `t` (already in the SVG) beside the circle at `q` (radius `r` px): right above, right below, left above
// or left below, the first spot clear of the boxes in `placed` (labels and circles, x0, y0, x1, y1 px), which it joins.
function placeLabel(t, q, r, placed) {
  const { width: w, height: h } = t.getBBox();
  const spots = [[q[0] + r, q[1] - 4], [q[0] + r, q[1] + h], [q[0] - r - w, q[1] - 4], [q[0] - r - w, q[1] + h]];
  const at = ([x, y]) => {
    t.setAttribute("x", x);
    t.setAttribute("y", y);
    const b = t.getBBox();
    return [b.x, b.y, b.x + b.width, b.y + b.height];
  };
  const clear = (b) => !placed.some((o) => o[0] < b[2] && b[0] < o[2] && o[1] < b[3] && b[1] < o[3]);
  for (const spot of spots) {
    const box = at(spot);
    if (clear(box)) { placed.push(box); return; }
  }
  placed.push(at(spots[0]));
}
function titleOf(text) { const t = document.createElementNS(SVGNS, "title"); t.textContent = text; return t; }
// decimals a reading shows (store/narrate.UNIT_DECIMALS: the sensors' accuracy; one more below 10)
const UNIT_DECIMALS = { "°C": 1, "% RH": 0, "lux": 0, "µg/m³": 0, "ppm": 0 };
function valueText(v, unit) {
  let d = unit in UNIT_DECIMALS ? UNIT_DECIMALS[unit] : 2;
  if (d === 0 && Math.abs(v) < 10) d = 1;
  return fmt(v, d) + (unit ? " " + unit : "");
}
// a place as the answer names it: the floor-plan item of that kind under it ("chair 6"), else its label
function placeName(label, x, y) {
  const m = S.map;
  if (m && typeof x === "number" && typeof y === "number") {
    const under = m.furniture.filter((f) => f.kind === label && f.box[0] <= x && x <= f.box[2] && f.box[1] <= y && y <= f.box[3]);
    if (under.length && under[0].name) return under[0].name;
  }
  return label || "a point";
}
// a reading's target "chair@8.80,4.65" as a place name ("chair 8"; "chair at (8.8, 4.7) m" off the plan's items)
function targetName(r) {
  const [label, where] = String(r.target || r.label || "").split("@");
  const [x, y] = (where || "").split(",").map(Number);
  if (label === "ambient") return "ambient reference";
  const name = placeName(label, x, y);
  return name !== label || !isFinite(x) || !isFinite(y) ? name : label + " at (" + fmt(x) + ", " + fmt(y) + ") m";
}
const SOURCE_WORDS = { camera: "proposed by the ceiling cameras", search: "a place to search", closeup: "seen in the drone's close-up" };
// what an evidence row is: the place (named and placed: names repeat, positions do not) and what was learnt there
function candText(c) {
  let t = placeName(c.label, c.x_m, c.y_m);
  if (typeof c.x_m === "number" && typeof c.y_m === "number") t += " at (" + fmt(c.x_m) + ", " + fmt(c.y_m) + ") m";
  if (typeof c.value === "number") {
    t += c.ruled_out ? " — drone reading ~" + valueText(c.value, c.unit) + ", left before it settled (it could not be the answer)"
      : " — drone reading " + valueText(c.value, c.unit) + " (settled)";
  } else if (c.verdict === true) t += " — the drone's close look confirmed it";
  else if (c.verdict === false) t += " — the drone's close look did not see it";
  else {
    t += " — " + (SOURCE_WORDS[c.source] || "a candidate");
    if (typeof c.score === "number") t += ", confidence " + fmt(c.score, 2);
  }
  return t;
}

// ---------------------------------------------------------------- state
async function pollState() {
  for (;;) {
    try {
      const st = await api("/api/state");
      S.drone = st.drone;
      const wasBusy = S.busy;
      S.busy = st.busy_mission;
      renderState(st);
      queueDraw();
      if (wasBusy && !S.busy) loadHistory();
    } catch (e) { if (e.status === 401) renderState(null); }
    await sleep(S.busy ? 700 : 2500);
  }
}
function renderState(st) {
  const box = $("drone-status");
  box.replaceChildren();
  if (!st) { box.appendChild(el("span", "chip", "token needed to view")); return; }
  const d = st.drone;
  const batt = el("span", "chip" + (d.battery_pct < 20 ? " low" : ""), "battery " + fmt(d.battery_pct, 0) + " %");
  batt.title = fmt(d.battery_v, 2) + " V";
  box.append(batt, el("span", "chip", "module: " + (d.module || "none")),
    el("span", "chip", d.flying ? "flying" : "landed"),
    el("span", "chip", "t = " + fmt(st.sim_time_s, 0) + " s"));
  const rack = (st.station_slots || []).map((x) => x || "·").join(" | ");
  const r = el("span", "chip rack", "rack: " + rack);
  r.title = "ground station module rack (" + st.station_pad + " pad)";
  box.appendChild(r);
}

// ---------------------------------------------------------------- events
async function follow() {
  for (;;) {
    try {
      const r = await fetch("/api/events/stream?after=" + S.lastSeq, { headers: authHeaders() });
      if (!r.ok) throw new Error("HTTP " + r.status);
      $("conn").className = "dot live";
      const reader = r.body.getReader();
      const dec = new TextDecoder();
      let buf = "";
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        buf += dec.decode(value, { stream: true });
        let i;
        while ((i = buf.indexOf("\n\n")) >= 0) {
          const block = buf.slice(0, i);
          buf = buf.slice(i + 2);
          const data = block.split("\n").filter((l) => l.startsWith("data: ")).map((l) => l.slice(6)).join("\n");
          if (data) onEvent(JSON.parse(data));
        }
      }
    } catch (_) { /* reconnect below */ }
    $("conn").className = "dot down";
    await sleep(1500);
  }
}

function onEvent(e) {
  S.lastSeq = Math.max(S.lastSeq, e.seq);
  if (e.mission_id !== S.missionId) {
    if (e.kind === "command" && e.data.command) selectMission(e.mission_id);
    else if (e.kind === "status" || e.kind === "answer") loadHistory();
    return;
  }
  if (S.loading) { S.pending.push(e); return; } // selectMission replays these once the stored events are in
  if (e.seq <= S.seen) return;
  S.seen = e.seq;
  addEvent(e, true);
}

// One event into the mission view. `live` is false while replaying a stored mission.
function addEvent(e, live) {
  const d = e.data || {};
  switch (e.kind) {
    case "drone": {
      const p = pt(d);
      if (p && !S.track.length && S.map && S.map.station) S.track.push(pt(S.map.station)); // flights start at the pad
      if (p) { S.track.push(p); if (live) S.drone = Object.assign({}, S.drone || {}, d, { localized: true }); }
      if (d.target !== undefined) S.visited.add(d.target);
      S.done = S.visited.size;
      break;
    }
    case "reading": S.readings.push(Object.assign({ sim_time_s: e.sim_time_s }, d)); if (live) renderCharts(); break;
    case "mission_planned": S.stops = routeOf({ route: d }).length || S.stops; break;
    case "question": S.question = d; if (live) showQuestion(); break;
    case "perception": if (S.detail) { S.detail.perception = d; } break;
    case "answer": case "status": case "error": if (live) refreshDetail(); break;
  }
  if (typeof d.progress === "number") S.progress = d.progress;
  if (live && S.detail && !FINAL.includes(S.detail.status) && S.detail.status !== "running" &&
      ["drone", "reading", "perception", "swap"].includes(e.kind)) {
    S.detail.status = "running"; renderMission();
  }
  timelineLine(e);
  if (live) { renderProgress(); queueDraw(); }
}


function describe(e) {
  if (e.text) return e.text;  // the server's sentence (flexifly.store.narrate), the same as the CLI's progress
  const d = e.data || {};
  switch (e.kind) {
    case "command":
      if (d.answer !== undefined) return "You answered: " + d.answer;
      return ((d.answers || []).length ? "Planned again with your answers: " : "Command: ") + (d.command || "");
    case "plan": {
      const legs = d.legs || (d.plan && d.plan.legs) || [];
      const TASK = { id: "find", state: "check", surveillance: "watch", actuation: "deliver" };
      const leg = (l) => [TASK[l.task_class] || l.task_class, l.payload, l.modality, l.decision].filter(Boolean).join(" ") +
        ((l.targets || []).length ? " (" + l.targets.map((t) => t.label).join(", ") + ")" : "");
      return "Plan: " + (legs.length ? legs.map(leg).join(", then ") : (d.summary || "made")) + (d.clarify ? " — needs a clarification" : "");
    }
    case "question": return "Asked: " + (d.text || "");
    case "perception": {
      const n = (d.candidates || []).length, k = (d.regions || []).length;
      return d.summary || ("Found " + n + " candidate" + (n === 1 ? "" : "s") + (k ? " in " + k + " regions" : ""));
    }
    case "mission_planned": {
      const n = routeOf({ route: d }).length;
      const mods = d.modules || (d.stages || []).map((s) => s.module).filter(Boolean);
      return d.summary || ("Route: " + n + " stop" + (n === 1 ? "" : "s") + (mods.length ? ", module " + mods.join(" then ") : "") +
        (typeof d.estimated_s === "number" ? ", about " + fmt(d.estimated_s, 0) + " s" : ""));
    }
    case "drone": {
      const p = pt(d);
      return (d.summary || (d.target ? "Drone reached " + d.target : d.phase || "Drone")) + (p ? " at " + fmt(p[0], 2) + ", " + fmt(p[1], 2) + " m" : "");
    }
    case "swap":
      if (d.attached !== undefined || d.ok !== undefined) return "Module swap" + (d.attached ? ": " + d.attached + " attached" : "") + (d.ok === false ? " (failed)" : "");
      return d.summary || ("Module swap: " + (d.from || "none") + " → " + (d.to || d.module || "none"));
    case "reading": return (d.label || d.target || "reading") + ": " + fmt(d.value, 2) + " " + (d.unit || "") + (d.quantity ? " (" + d.quantity + ")" : "");
    case "image": return "Image: " + (d.name || d.label || "");
    case "answer": return d.status === "needs_clarification" ? "Waiting for your answer" : d.answer || d.text || "answered";
    case "error": return "Error: " + (d.error || d.message || "");
    case "status": return "Status: " + (d.status || "");
    default: return e.kind;
  }
}

function timelineLine(e) {
  const ol = $("timeline");
  const last = ol.lastElementChild;
  if (e.kind === "drone" && last && last.dataset.kind === "drone") {
    last.dataset.n = String(Number(last.dataset.n) + 1);
    last.querySelector(".tx").textContent = describe(e) + " (" + last.dataset.n + " updates)";
    last.querySelector(".ts").textContent = fmt(e.sim_time_s, 1) + " s";
    return;
  }
  const li = el("li", "k-" + e.kind);
  li.dataset.kind = e.kind; li.dataset.n = "1";
  li.append(el("span", "ts", fmt(e.sim_time_s, 1) + " s"), el("span", "ic k-" + e.kind), el("span", "tx", describe(e)));
  ol.appendChild(li);
  ol.scrollTop = ol.scrollHeight;
}

function renderProgress() {
  let p = 0;
  const st = S.detail && S.detail.status;
  if (st && FINAL.includes(st)) p = 1;
  else if (typeof S.progress === "number") p = S.progress;
  else if (S.stops) p = Math.min(0.95, S.done / S.stops);
  else if (S.track.length) p = 0.1;
  $("m-progress").style.width = (100 * p) + "%";
}

// ---------------------------------------------------------------- charts (one per reading per location)
function renderCharts() {
  const box = $("charts");
  box.replaceChildren();
  const byQ = new Map();
  for (const r of S.readings) {
    if ((r.series || []).length) continue;
    const q = r.quantity || r.unit || "reading";
    if (!byQ.has(q)) byQ.set(q, []);
    byQ.get(q).push(r);
  }
  for (const [q, rs] of byQ) {
    const c = el("div", "chart wide");
    const head = el("div", "t");
    head.append(el("span", "", q + " per location"), el("b", "", rs[0].unit || ""));
    const cv = el("canvas");
    cv.style.height = Math.max(70, 20 * rs.length + 10) + "px";
    c.append(head, cv);
    box.appendChild(c);
    drawBars(cv, rs);
  }
  for (const r of S.readings) {
    if (!(r.series || []).length) continue;
    const c = el("div", "chart");
    const head = el("div", "t");
    head.append(el("span", "", targetName(r) + (r.quantity ? " · " + r.quantity : "")),
      el("b", "", valueText(r.value, r.unit || "")));
    const cv = el("canvas");
    c.append(head, cv);
    box.appendChild(c);
    drawSeries(cv, r.series || [], r.value);
  }
}
function drawBars(cv, rs) {
  const dpr = window.devicePixelRatio || 1;
  const w = cv.clientWidth || 300, h = cv.clientHeight || 70;
  cv.width = w * dpr; cv.height = h * dpr;
  const ctx = cv.getContext("2d");
  ctx.scale(dpr, dpr);
  const vals = rs.map((r) => r.value).filter((v) => typeof v === "number" && isFinite(v));
  if (!vals.length) return;
  let lo = Math.min(...vals), hi = Math.max(...vals);
  const pad = (hi - lo) * 0.15 || Math.abs(hi) * 0.05 || 1;
  lo -= pad; hi += pad;
  const labelW = Math.min(110, w * 0.4), rowH = (h - 6) / rs.length;
  ctx.font = "11px system-ui, sans-serif"; ctx.textBaseline = "middle";
  rs.forEach((r, i) => {
    const y = 3 + i * rowH, name = targetName(r);
    ctx.fillStyle = "#374151"; ctx.fillText(name.slice(0, 18), 2, y + rowH / 2);
    if (typeof r.value !== "number") return;
    const bw = (w - labelW - 50) * (r.value - lo) / (hi - lo);
    ctx.fillStyle = isAnswer(r) ? "#15803d" : "#1d6fd8";
    ctx.fillRect(labelW, y + 2, Math.max(2, bw), Math.max(4, rowH - 4));
    ctx.fillStyle = "#111827"; ctx.fillText(valueText(r.value, r.unit || ""), labelW + Math.max(2, bw) + 4, y + rowH / 2);
  });
}
function drawSeries(cv, series, settled) {
  const dpr = window.devicePixelRatio || 1;
  const w = cv.clientWidth || 160, h = cv.clientHeight || 70;
  cv.width = w * dpr; cv.height = h * dpr;
  const ctx = cv.getContext("2d");
  ctx.scale(dpr, dpr);
  const pts = series.map((p) => [p.t_s, p.value]).filter((p) => isFinite(p[0]) && isFinite(p[1]));
  if (!pts.length && typeof settled === "number") pts.push([0, settled], [1, settled]);
  if (!pts.length) return;
  let [t0, t1] = [Math.min(...pts.map((p) => p[0])), Math.max(...pts.map((p) => p[0]))];
  let [v0, v1] = [Math.min(...pts.map((p) => p[1])), Math.max(...pts.map((p) => p[1]))];
  if (typeof settled === "number") { v0 = Math.min(v0, settled); v1 = Math.max(v1, settled); }
  if (t1 === t0) t1 = t0 + 1;
  const pad = (v1 - v0) * 0.1 || 0.5; v0 -= pad; v1 += pad;
  const X = (t) => 4 + (w - 8) * (t - t0) / (t1 - t0), Y = (v) => h - 4 - (h - 8) * (v - v0) / (v1 - v0);
  if (typeof settled === "number") {
    ctx.strokeStyle = "#15803d"; ctx.setLineDash([4, 3]); ctx.beginPath();
    ctx.moveTo(4, Y(settled)); ctx.lineTo(w - 4, Y(settled)); ctx.stroke(); ctx.setLineDash([]);
  }
  ctx.strokeStyle = "#1d6fd8"; ctx.lineWidth = 2; ctx.beginPath();
  pts.forEach((p, i) => (i ? ctx.lineTo(X(p[0]), Y(p[1])) : ctx.moveTo(X(p[0]), Y(p[1]))));
  ctx.stroke();
  ctx.fillStyle = "#6b7280"; ctx.font = "10px system-ui, sans-serif";
  ctx.fillText(fmt(v1, 1), 4, 10); ctx.fillText(fmt(v0, 1), 4, h - 2);
}

// ---------------------------------------------------------------- mission view
async function selectMission(id) {
  S.missionId = id; S.detail = null; S.seen = 0; S.track = []; S.readings = []; S.question = null;
  S.stops = 0; S.done = 0; S.visited = new Set(); S.progress = undefined; S.loading = true; S.pending = [];
  $("timeline").replaceChildren(); $("charts").replaceChildren();
  for (const li of $("history").children) li.classList.toggle("sel", li.dataset.id === id);
  try {
    const [detail, evs] = await Promise.all([api("/api/missions/" + id), api("/api/missions/" + id + "/events")]);
    if (S.missionId !== id) return;
    S.detail = detail;
    for (const e of evs.events) { if (e.seq > S.seen) { S.seen = e.seq; addEvent(e, false); } }
    S.question = detail.question || null;
    S.loading = false;
    renderMission(); renderCharts(); renderProgress(); refreshPlan(); queueDraw();
    const later = S.pending.filter((e) => e.seq > S.seen);
    S.pending = [];
    for (const e of later) { S.seen = e.seq; addEvent(e, true); }
  } catch (e) { S.loading = false; msg(e.message, true); }
  loadHistory();
}
async function refreshDetail() {
  if (!S.missionId) return;
  const id = S.missionId;
  try {
    const d = await api("/api/missions/" + id);
    if (S.missionId !== id) return;
    S.detail = d; S.question = d.question || null;
    renderMission(); renderCharts(); renderProgress(); refreshPlan(); queueDraw();
  } catch (_) { /* next event retries */ }
  loadHistory();
}
function renderMission() {
  const d = S.detail;
  if (!d) return;
  $("m-id").textContent = d.id;
  const b = $("m-status");
  b.textContent = d.status.replace("_", " "); b.className = "badge " + d.status;
  $("m-command").textContent = "“" + d.command + "”";
  $("cancel").hidden = FINAL.includes(d.status);
  showQuestion();
  const res = d.result;
  const box = $("answer");
  if (!res || d.status === "needs_clarification" || !(res.answer || res.error)) { box.hidden = true; return; }
  box.hidden = false;
  $("answer-text").textContent = res.answer || res.error;
  const ev = $("evidence");
  ev.replaceChildren();
  for (const leg of res.legs || []) {
    for (const c of leg.candidates || []) {
      const row = el("div", "ev");
      for (const iid of (c.image_ids || []).slice(0, 1)) { const im = el("img"); im.alt = c.label; setImg(im, "/api/images/" + iid); row.appendChild(im); }
      const v = isAnswer(c) ? el("span", "yes", "answer") : c.verdict === true ? el("span", "yes", "seen")
        : c.verdict === false ? el("span", "no", "not seen") : c.ruled_out ? el("span", "no", "ruled out")
        : el("span", "no", typeof c.value === "number" ? "checked" : "candidate");
      row.append(v, el("span", "", candText(c)));
      ev.appendChild(row);
    }
  }
  if (!ev.children.length) for (const l of res.locations || []) ev.appendChild(el("div", "ev", l.label + " at (" + fmt(l.x_m) + ", " + fmt(l.y_m) + ") m"));
}

function showQuestion() {
  const q = S.question;
  const box = $("clarify");
  const waiting = q && S.detail && S.detail.status === "needs_clarification";
  box.hidden = !waiting;
  if (!waiting) return;
  $("clarify-text").textContent = q.text || "Please clarify.";
  const opts = $("clarify-options");
  opts.replaceChildren();
  let spots = 0;
  for (const o of q.options || []) {
    const b = el("button", "", optionLine(o));
    b.type = "button"; b.dataset.option = o.number;
    b.addEventListener("click", () => sendAnswer(String(o.number)));
    opts.appendChild(b);
    if (pt(o)) spots++;
  }
  $("clarify-hint").textContent = spots ? "You can also click a numbered spot on the map." : "";
  queueDraw();
}

async function sendAnswer(text) {
  if (!S.missionId) return;
  try {
    await api("/api/missions/" + S.missionId + "/answer", { method: "POST", body: { answer: text } });
    $("clarify").hidden = true; S.question = null; queueDraw();
    msg("Answer sent: " + text);
    refreshDetail();
  } catch (e) { handleWriteError(e); }
}
function handleWriteError(e) {
  if (e.status === 401) { askToken(e.message); msg(e.message, true); return; }
  if (e.status === 409 && e.doc.mission_id) { msg(e.message, true); selectMission(e.doc.mission_id); return; }
  msg(e.message, true);
}

// ---------------------------------------------------------------- history & cameras
let historyTimer = null;
function loadHistory() {
  clearTimeout(historyTimer);
  historyTimer = setTimeout(async () => {
    try {
      const doc = await api("/api/missions?limit=30");
      const ul = $("history");
      ul.replaceChildren();
      for (const m of doc.missions) {
        const li = el("li");
        li.dataset.id = m.id;
        if (m.id === S.missionId) li.classList.add("sel");
        const h1 = el("div", "h1");
        h1.append(el("span", "", m.command), el("span", "badge " + m.status, m.status.replace("_", " ")));
        li.append(h1, el("div", "h2", new Date(m.created * 1000).toLocaleString() + (m.answer ? " — " + m.answer : "")));
        li.addEventListener("click", () => selectMission(m.id));
        ul.appendChild(li);
      }
      if (!S.lastSeq) S.lastSeq = doc.last_seq;
    } catch (_) { /* token needed */ }
  }, 150);
}
async function loadCameras() {
  try {
    S.cams = (await api("/api/cameras")).cameras;
  } catch (_) { return; }
  const grid = $("cams");
  grid.replaceChildren();
  for (const id of S.cams) {
    const f = el("figure", "cam");
    const im = el("img"); im.alt = "camera " + id; im.dataset.cam = id;
    f.append(im, el("figcaption", "", id));
    grid.appendChild(f);
  }
  refreshCameras();
}
function refreshCameras() {
  for (const im of $("cams").querySelectorAll("img[data-cam]")) setImg(im, "/api/cameras/" + encodeURIComponent(im.dataset.cam) + ".png?t=" + Date.now());
}

// ---------------------------------------------------------------- speech
function setupMic() {
  const SR = window.SpeechRecognition || window.webkitSpeechRecognition;
  const b = $("mic");
  if (!SR) { b.disabled = true; b.title = "This browser offers no speech recognition"; return; }
  let rec = null;
  b.addEventListener("click", () => {
    if (rec) { rec.stop(); return; }
    rec = new SR();
    rec.lang = navigator.language || "en-US"; rec.interimResults = true; rec.maxAlternatives = 1;
    b.classList.add("on");
    rec.onresult = (ev) => {
      const r = ev.results[ev.results.length - 1];
      $("command").value = r[0].transcript;
      if (r.isFinal) $("ask-form").requestSubmit();
    };
    rec.onerror = (ev) => msg("Speech: " + ev.error, true);
    rec.onend = () => { b.classList.remove("on"); rec = null; };
    rec.start();
  });
}

// ---------------------------------------------------------------- start
function wire() {
  $("ask-form").addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const command = $("command").value.trim();
    if (!command) return;
    $("send").disabled = true;
    msg("Sending…");
    try {
      const a = await api("/api/commands", { method: "POST", body: { command, system: $("system").value } });
      msg("Mission " + a.mission_id + " started.");
      $("command").value = "";
      if (S.missionId !== a.mission_id) selectMission(a.mission_id);
    } catch (e) { handleWriteError(e); }
    $("send").disabled = false;
  });
  $("clarify-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const t = $("clarify-free").value.trim();
    if (t) { sendAnswer(t); $("clarify-free").value = ""; }
  });
  $("cancel").addEventListener("click", async () => {
    if (!S.missionId) return;
    try {
      const r = await api("/api/missions/" + S.missionId + "/cancel", { method: "POST" });
      msg(r.cancelled ? "Cancelling: the drone returns to the station." : "Could not cancel.");
      refreshDetail();
    } catch (e) { handleWriteError(e); }
  });
  $("token-btn").addEventListener("click", () => askToken(""));
  $("token-form").addEventListener("submit", (ev) => {
    const v = ev.submitter && ev.submitter.value;
    if (v === "save" && $("token-input").value.trim()) localStorage.setItem("flexifly.token", $("token-input").value.trim());
    if (v === "clear") localStorage.removeItem("flexifly.token");
    loadToken(); loadAll();
  });
  $("cams-refresh").addEventListener("click", refreshCameras);
  window.addEventListener("resize", () => renderCharts());
  setInterval(() => { if (S.busy) refreshCameras(); }, 4000);
  setupMic();
}

async function loadAll() {
  try { await loadMap(); } catch (e) { if (e.status === 401) askToken("Viewing from another machine needs the token."); }
  loadCameras();
  loadHistory();
}

async function start() {
  loadToken();
  wire();
  await loadAll();
  try {
    const doc = await api("/api/missions?limit=1");
    S.lastSeq = doc.last_seq;
    if (doc.missions.length) await selectMission(doc.missions[0].id);
  } catch (_) { /* token needed */ }
  pollState();
  follow();
}
start();
