// subdiv playground: draws what the server computes. All refinement, curvature and
// analysis come from the JSON API (the library); this file only handles input and drawing.
"use strict";

const W = 800, H = 600;            // world coordinates: x right, y up, origin bottom-left
const HIT = 9;                     // pick radius in canvas pixels
const PALETTE = ["#d9480f", "#2b8a3e", "#7048e8", "#c2255c", "#0b7285", "#e67700", "#495057"];
const DEFAULT_POINTS = [[170, 150], [400, 90], [630, 160], [680, 400], [420, 500], [150, 430]];

const state = {
  scheme: "tan", params: {}, levels: 5, closed: true, polygon: true, comb: false, combScale: 1,
  overlays: [], points: DEFAULT_POINTS.map(p => p.slice()),
  surface: false, sides: 16,
};
let registry = [];                  // /api/schemes entries
let limits = {};                    // the server's caps (/api/schemes "limits")
let curves = {};                    // scheme name -> {points, curvature, error}
let selected = -1, dragging = -1, redraws = 0, refineSeq = 0, analyzeSeq = 0;
let analyzeTimer = 0;

const $ = id => document.getElementById(id);
const canvas = $("canvas"), ctx = canvas.getContext("2d");

// ---------------------------------------------------------------- API
async function api(path, body) {
  const opts = body === undefined ? {} : {
    method: "POST", headers: {"Content-Type": "application/json"}, body: JSON.stringify(body)};
  const res = await fetch(path, opts);
  let data;
  try { data = await res.json(); } catch (e) { data = {error: `bad response from server (${res.status})`}; }
  if (!res.ok) throw new Error(data.error || `HTTP ${res.status}`);
  return data;
}

function specOf(name) { return registry.find(s => s.name === name); }

function paramsFor(name) {
  // Only parameters the user set are sent; the registry supplies the defaults.
  if (name !== state.scheme) return {};
  const out = {};
  for (const [k, v] of Object.entries(state.params)) if (v !== "" && v !== undefined) out[k] = v;
  return out;
}

// ---------------------------------------------------------------- refinement
function coalescer(run) {
  // One request in flight at a time; requests made meanwhile coalesce into one more run
  // with the latest state (a drag sends dozens).
  const c = {busy: false, pending: false};
  c.request = () => {
    if (c.busy) { c.pending = true; return; }
    c.busy = true;
    run().finally(() => {
      c.busy = false;
      if (c.pending) { c.pending = false; c.request(); }
    });
  };
  return c;
}

const refiner = coalescer(refineAll);
function requestRefine() { refiner.request(); }

async function refineAll() {
  const seq = ++refineSeq;
  const names = [state.scheme, ...state.overlays.filter(n => n !== state.scheme)];
  const results = await Promise.all(names.map(async name => {
    try {
      const r = await api("/api/refine", {scheme: name, params: paramsFor(name), points: state.points,
        levels: state.levels, closed: state.closed, curvature: name === state.scheme && state.comb});
      return [name, {points: r.points, curvature: r.curvature || null}];
    } catch (e) {
      return [name, {points: [], curvature: null, error: e.message}];
    }
  }));
  if (seq !== refineSeq) return;
  curves = Object.fromEntries(results);
  const main = curves[state.scheme];
  if (!main) { refiner.pending = true; draw(); return; }   // the scheme changed while this was in flight
  setStatus(main.error ? main.error : `${main.points.length} refined points`, !!main.error && state.points.length > 0);
  draw();
}

function setStatus(text, isError) {
  const el = $("status");
  el.textContent = state.points.length ? text : "click on the canvas to add control points";
  el.classList.toggle("error", !!isError);
}

// ---------------------------------------------------------------- drawing
function toCanvas(p) { return [p[0], H - p[1]]; }

function pathOf(pts, closed) {
  ctx.beginPath();
  pts.forEach((p, i) => { const [x, y] = toCanvas(p); i ? ctx.lineTo(x, y) : ctx.moveTo(x, y); });
  if (closed && pts.length > 2) ctx.closePath();
}

const COMB_QUANTILE = 0.9, COMB_CLIP = 3;

function combSegments(pts, curv) {
  // Teeth point away from the centre of curvature. The length unit is the 90th
  // percentile of |k|, not its maximum, so that one sharp corner does not flatten
  // the comb everywhere else; teeth longer than COMB_CLIP units are cut there and
  // flagged (clipped: true) so the drawing can mark them.
  // Straight runs give |k| of rounding size (1e-12): they are left out of the
  // percentile, and the unit is at least 1/1000 of the largest |k|, so that noise
  // never grows into teeth.
  const n = pts.length, segs = [];
  const all = curv.filter(k => k !== null).map(Math.abs);
  const kmax = all.reduce((a, b) => Math.max(a, b), 0);
  if (!kmax) return segs;
  const mags = all.filter(k => k > 1e-9 * kmax).sort((a, b) => a - b);
  const kq = mags[Math.min(mags.length - 1, Math.floor(COMB_QUANTILE * mags.length))];
  const kref = Math.max(kq, 1e-3 * kmax);
  const unit = 60 * state.combScale;
  for (let i = 0; i < n; i++) {
    const k = curv[i];
    if (k === null) continue;
    const a = pts[(i - 1 + n) % n], b = pts[(i + 1) % n];
    let tx = b[0] - a[0], ty = b[1] - a[1];
    const t = Math.hypot(tx, ty);
    if (!t) continue;
    const nx = -ty / t, ny = tx / t;    // left normal: towards the centre where k > 0
    const r = k / kref, clipped = Math.abs(r) > COMB_CLIP;
    const len = unit * (clipped ? Math.sign(r) * COMB_CLIP : r);
    segs.push({from: pts[i], to: [pts[i][0] - len * nx, pts[i][1] - len * ny], clipped});
  }
  return segs;
}

function draw() {
  const dpr = window.devicePixelRatio || 1;
  if (canvas.width !== W * dpr) { canvas.width = W * dpr; canvas.height = H * dpr; }
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, W, H);
  ctx.strokeStyle = "#eef0f3"; ctx.lineWidth = 1;
  for (let x = 50; x < W; x += 50) { ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, H); ctx.stroke(); }
  for (let y = 50; y < H; y += 50) { ctx.beginPath(); ctx.moveTo(0, y); ctx.lineTo(W, y); ctx.stroke(); }

  const main = curves[state.scheme];
  state.overlays.filter(n => n !== state.scheme).forEach(name => {
    const c = curves[name];
    if (!c || !c.points.length) return;
    ctx.strokeStyle = colorOf(name); ctx.lineWidth = 1.5; ctx.setLineDash([6, 4]);
    pathOf(c.points, state.closed); ctx.stroke();
  });
  ctx.setLineDash([]);
  if (main && state.comb && main.curvature) {
    const segs = combSegments(main.points, main.curvature);
    for (const clipped of [false, true]) {
      ctx.strokeStyle = clipped ? "rgba(200,60,40,0.6)" : "rgba(31,95,191,0.35)"; ctx.lineWidth = 1;
      ctx.beginPath();
      for (const s of segs) {
        if (s.clipped !== clipped) continue;
        const a = toCanvas(s.from), b = toCanvas(s.to);
        ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]);
      }
      ctx.stroke();
    }
    ctx.strokeStyle = "rgba(31,95,191,0.8)";
    pathOf(segs.map(s => s.to), state.closed); ctx.stroke();
  }
  if (state.surface) {   // the axis of the surface of revolution: the left edge, x = 0
    ctx.strokeStyle = "rgb(200,60,40)"; ctx.lineWidth = 2; ctx.setLineDash([8, 6]);
    ctx.beginPath(); ctx.moveTo(2, 0); ctx.lineTo(2, H); ctx.stroke(); ctx.setLineDash([]);
    ctx.fillStyle = "rgba(200,60,40,0.9)"; ctx.font = "12px system-ui, sans-serif";
    ctx.fillText("axis of revolution", 8, 16);
  }
  if (main && main.points.length) {
    ctx.strokeStyle = "#1f5fbf"; ctx.lineWidth = 2.5;
    pathOf(main.points, state.closed); ctx.stroke();
  }
  if (state.polygon && state.points.length) {
    ctx.strokeStyle = "#9aa3b2"; ctx.lineWidth = 1; ctx.setLineDash([3, 3]);
    pathOf(state.points, state.closed); ctx.stroke(); ctx.setLineDash([]);
  }
  state.points.forEach((p, i) => {
    const [x, y] = toCanvas(p);
    ctx.beginPath(); ctx.arc(x, y, i === selected ? 6.5 : 5, 0, 2 * Math.PI);
    ctx.fillStyle = i === selected ? "#d9480f" : "#1d2330"; ctx.fill();
  });
  redraws++;
  canvas.dataset.controlCount = String(state.points.length);
  canvas.dataset.curveCount = String(main ? main.points.length : 0);
  canvas.dataset.scheme = state.scheme;
  canvas.dataset.redraws = String(redraws);
  drawLegend();
}

function colorOf(name) {
  // Fixed per scheme (its registry position), so a scheme keeps its colour as overlays come and go.
  const i = registry.findIndex(s => s.name === name);
  return PALETTE[(i < 0 ? 0 : i) % PALETTE.length];
}

function drawLegend() {
  const el = $("legend");
  el.replaceChildren();
  const items = [[state.scheme + describeParams(), "#1f5fbf"]];
  state.overlays.filter(n => n !== state.scheme).forEach(n => {
    const c = curves[n];
    items.push([n + (c && c.error ? ` (${c.error})` : ""), colorOf(n)]);
  });
  for (const [label, color] of items) {
    const span = document.createElement("span");
    span.dataset.color = color;
    const sw = document.createElement("span");
    sw.className = "swatch"; sw.style.background = color;
    span.append(sw, label);
    el.append(span);
  }
}

function describeParams() {
  const p = paramsFor(state.scheme), keys = Object.keys(p);
  return keys.length ? " (" + keys.map(k => `${k}=${p[k]}`).join(", ") + ")" : "";
}

// ---------------------------------------------------------------- analysis panel
function requestAnalysis(delay = 250) {
  clearTimeout(analyzeTimer);
  $("analysis").dataset.state = "loading";
  analyzeTimer = setTimeout(runAnalysis, delay);
}

async function runAnalysis() {
  const seq = ++analyzeSeq, panel = $("analysis");
  const body = {scheme: state.scheme, params: paramsFor(state.scheme), closed: state.closed};
  if (state.points.length) body.points = state.points;
  try {
    const r = await api("/api/analyze", body);
    if (seq !== analyzeSeq) return;
    renderAnalysis(r);
    panel.dataset.state = r.analysis ? "ok" : "unavailable";
  } catch (e) {
    if (seq !== analyzeSeq) return;
    renderMessage($("analysis-summary"), e.message, "error");
    $("shape").replaceChildren();
    $("proof").replaceChildren();
    $("analysis-raw").textContent = "";
    panel.dataset.state = "error";
  }
  panel.dataset.scheme = state.scheme;
}

function renderMessage(el, text, cls) {
  const p = document.createElement("p");
  p.className = cls; p.textContent = text;
  el.replaceChildren(p);
}

function fmt(v) {
  if (v === null || v === undefined) return "—";
  if (typeof v === "boolean") return v ? "yes" : "no";
  if (Array.isArray(v)) return "[" + v.map(fmt).join(", ") + "]";
  if (typeof v === "object") return Object.entries(v).map(([k, x]) => `${k}: ${fmt(x)}`).join("; ");
  return String(v);
}

const SUMMARY = [                   // label, analysis key (subdiv.analyze(...).to_dict())
  ["reproduction degree", "reproduction_degree"], ["generation degree", "generation_degree"],
  ["support", "support"], ["symmetric", "symmetric"], ["interpolating", "interpolating"],
  ["sum rules", "sum_rules"], ["parametrisation", "parametrisation"], ["exact", "exact"],
];

function continuityText(a) {
  const k = a.continuity;
  if (typeof k !== "number") return fmt(k);
  if (k < 0) return "no smoothness proven";
  return `C^${k}`;
}

function renderAnalysis(r) {
  const dl = $("analysis-summary");
  dl.replaceChildren();
  const a = r.analysis;
  const row = (label, text, key) => {
    const dt = document.createElement("dt"), dd = document.createElement("dd");
    dt.textContent = label; dd.textContent = text;
    if (key) dd.dataset.key = key;
    dl.append(dt, dd);
  };
  if (!a) {
    renderMessage(dl, (r.unavailable || []).find(s => s.startsWith("analysis")) || "analysis unavailable", "unavailable");
  } else {
    row("proven smoothness", continuityText(a), "continuity");
    for (const [label, key] of SUMMARY) if (key in a) row(label, fmt(a[key]), key);
    if (a.holder && (typeof a.holder.lower === "number" || typeof a.holder.upper === "number")) {
      const num = x => typeof x === "number" ? x.toFixed(4) : fmt(x);
      const h = a.holder, range = h.lower === h.upper ? num(h.lower) : `${num(h.lower)} … ${num(h.upper)}`;
      row("Hölder exponent", `${range} (${h.arithmetic} estimate)`, "holder");
    }
    if (a.asymptotic_equivalence) {
      const e = a.asymptotic_equivalence;
      const proves = e.smoothness && e.smoothness.continuity >= 0 ? `proves C^${e.smoothness.continuity} (numerical estimate); ` : "";
      row("asymptotic equivalence", proves + `at m = ${e.m}: ` + (e.summable ? "summable" : "not summable") +
          (e.note ? ` — ${e.note}` : ""), "asymptotic_equivalence");
    }
  }
  const proof = $("proof");
  proof.replaceChildren();
  $("proof-title").textContent = a && a.asymptotic_equivalence
    ? "Proof (asymptotic equivalence, numerical estimate)" : "Proof (divided-difference norm test)";
  for (const step of (a && a.proof) || []) {
    const li = document.createElement("li");
    li.textContent = `C^${step.order}: ${step.reason}`;
    li.className = step.passed ? "verdict-ok" : "unavailable";
    proof.append(li);
  }
  for (const note of (a && a.notes) || []) {
    const li = document.createElement("li");
    li.textContent = "note: " + note; li.className = "small";
    proof.append(li);
  }
  $("analysis-raw").textContent = a ? JSON.stringify(a, null, 1) : "";
  renderShape(r.shape, r.unavailable || []);
}

function renderShape(s, unavailable) {
  const el = $("shape");
  el.replaceChildren();
  const why = unavailable.find(u => u.startsWith("shape"));
  if (why) { renderMessage(el, why, "unavailable"); return; }
  if (!s) { renderMessage(el, "add control points to check them", "unavailable"); return; }
  const add = (text, cls) => { const p = document.createElement("p"); p.textContent = text; if (cls) p.className = cls; el.append(p); };
  for (const kind of ["monotone", "convex"]) {
    const c = s[kind];
    if (c === undefined) continue;
    if (c === null) { add(`${kind}: too few points`, "unavailable"); continue; }
    add(`${c.theorem}: ${c.reason}`, c.holds ? "verdict-ok" : (c.applicable ? "verdict-bad" : "unavailable"));
    if (c.refined && c.refined.error) add(`no refinement check: ${c.refined.error}`, "unavailable");
    else if (c.refined) {
      const v = c.refined;
      add(`refined ${v.levels.length - 1} levels with ${v.scheme}: ` +
          (v.preserved ? `${v.shape} at every level` : `shape lost (${v.failure})`),
          v.preserved ? "verdict-ok" : "verdict-bad");
    }
  }
  if (s.note) add(s.note, "small");
  el.dataset.monotone = s.monotone ? String(s.monotone.holds) : "";
}

// ---------------------------------------------------------------- controls
function buildSchemePicker() {
  const sel = $("scheme");
  sel.replaceChildren();
  for (const s of registry) {
    const o = document.createElement("option");
    o.value = s.name; o.textContent = s.name; o.title = s.summary;
    sel.append(o);
  }
  sel.value = state.scheme;
  const list = $("overlay-list");
  list.replaceChildren();
  for (const s of registry) {
    if (s.name === "custom") continue;           // needs a mask; use it as the main scheme instead
    const label = document.createElement("label"), box = document.createElement("input");
    box.type = "checkbox"; box.value = s.name; box.checked = state.overlays.includes(s.name);
    box.dataset.overlay = s.name;
    box.addEventListener("change", () => {
      state.overlays = [...list.querySelectorAll("input:checked")].map(b => b.value);
      changed({analysis: false});
    });
    label.append(box, " " + s.name);
    list.append(label);
  }
}

function buildParams() {
  const spec = specOf(state.scheme), box = $("params");
  box.replaceChildren();
  $("scheme-summary").textContent = spec ? `${spec.summary}${spec.reference ? " — " + spec.reference : ""}` : "";
  if (!spec) return;
  for (const c of spec.controls) {
    const wrap = document.createElement("div"), label = document.createElement("label");
    wrap.className = "param";
    label.textContent = c.name; label.htmlFor = "param-" + c.name;
    wrap.append(label);
    const row = document.createElement("div");
    row.className = "row";
    const value = state.params[c.name] !== undefined ? state.params[c.name] : (c.default === "None" ? "" : c.default);
    if (c.control === "checkbox") {
      const box = document.createElement("input");
      box.type = "checkbox"; box.id = "param-" + c.name; box.checked = value === true || value === "True" || value === "true";
      box.addEventListener("change", () => { state.params[c.name] = box.checked; changed(); });
      row.append(box);
    } else {
      const text = document.createElement("input");
      text.type = "text"; text.value = value; text.id = "param-" + c.name; text.dataset.param = c.name;
      text.title = "exact values allowed: 1/16, 0.3, pi/6";
      if (c.control === "slider") {
        const slider = document.createElement("input");
        slider.type = "range"; slider.min = c.min; slider.max = c.max; slider.step = c.step;
        slider.dataset.param = c.name; slider.id = "slider-" + c.name;
        const num = Number(evalSimple(value));
        slider.value = Number.isFinite(num) ? num : c.min;
        slider.addEventListener("input", () => {
          // Send the slider's decimal text, so the server keeps it as an exact rational.
          text.value = decimalText(slider.value, c.step);
          state.params[c.name] = text.value; changed();
        });
        text.addEventListener("change", () => {
          state.params[c.name] = text.value.trim();
          const v = Number(evalSimple(text.value));
          if (Number.isFinite(v)) slider.value = v;
          changed();
        });
        row.append(slider, text);
      } else {
        text.className = "wide";
        text.addEventListener("change", () => { state.params[c.name] = text.value.trim(); changed(); });
        row.append(text);
      }
    }
    wrap.append(row);
    if (c.doc) { const d = document.createElement("div"); d.className = "doc"; d.textContent = c.doc; wrap.append(d); }
    box.append(wrap);
  }
}

function decimalText(v, step) {
  const digits = (String(step).split(".")[1] || "").length;
  return String(Number(Number(v).toFixed(digits)));
}

function evalSimple(text) {
  // Only to position a slider next to what the user typed; the server parses the real value.
  const t = String(text).trim(), m = t.match(/^([-+]?[\d.]+)\s*\/\s*([-+]?[\d.]+)$/);
  if (m) return Number(m[1]) / Number(m[2]);
  const pi = t.match(/^([-+]?[\d.]*)\s*\*?\s*pi\s*(?:\/\s*([\d.]+))?$/);
  if (pi) return (pi[1] === "" || pi[1] === "+" ? 1 : pi[1] === "-" ? -1 : Number(pi[1])) * Math.PI / (pi[2] ? Number(pi[2]) : 1);
  return Number(t);
}

function syncControls() {
  $("scheme").value = state.scheme;
  $("levels").value = state.levels; $("levels-value").textContent = state.levels;
  $("closed").checked = state.closed; $("show-polygon").checked = state.polygon;
  $("show-comb").checked = state.comb; $("comb-scale").value = state.combScale;
  $("surface-panel").open = state.surface;
  $("sides").value = state.sides; $("sides-value").textContent = state.sides;
}

function changed({analysis = true, refine = true} = {}) {
  writeHash();
  if (refine) { requestRefine(); requestSurface(); } else draw();
  if (analysis) requestAnalysis();
}

// ---------------------------------------------------------------- shareable URL
function writeHash() {
  const q = new URLSearchParams();
  q.set("scheme", state.scheme);
  for (const [k, v] of Object.entries(paramsFor(state.scheme))) q.set("p." + k, String(v));
  q.set("levels", state.levels);
  q.set("closed", state.closed ? 1 : 0);
  q.set("polygon", state.polygon ? 1 : 0);
  q.set("comb", state.comb ? 1 : 0);
  if (state.combScale !== 1) q.set("combscale", state.combScale);
  if (state.overlays.length) q.set("overlay", state.overlays.join(","));
  if (state.surface) q.set("surface", state.sides);
  q.set("pts", state.points.map(p => p.map(c => +c.toFixed(2)).join(",")).join(";"));
  const url = location.pathname + "#" + q.toString();
  history.replaceState(null, "", url);
  $("share-url").value = location.href;
}

function readHash() {
  if (location.hash.length < 2) return;
  const q = new URLSearchParams(location.hash.slice(1));
  if (q.has("scheme")) state.scheme = q.get("scheme");
  state.params = {};
  for (const [k, v] of q) if (k.startsWith("p.")) state.params[k.slice(2)] = v === "true" ? true : v === "false" ? false : v;
  const lv = parseInt(q.get("levels"), 10);
  if (Number.isInteger(lv) && lv >= 0 && lv <= 8) state.levels = lv;
  if (q.has("closed")) state.closed = q.get("closed") === "1";
  if (q.has("polygon")) state.polygon = q.get("polygon") === "1";
  if (q.has("comb")) state.comb = q.get("comb") === "1";
  const cs = Number(q.get("combscale"));
  if (q.has("combscale") && cs > 0) state.combScale = cs;
  if (q.has("overlay")) state.overlays = q.get("overlay").split(",").filter(Boolean);
  const sides = parseInt(q.get("surface"), 10);
  state.surface = Number.isInteger(sides) && sides >= 5 && sides <= 32;
  if (state.surface) state.sides = sides;
  if (q.has("pts")) {
    const pts = q.get("pts") === "" ? [] : q.get("pts").split(";").map(s => s.split(",").map(Number));
    if (pts.every(p => p.length === 2 && p.every(Number.isFinite))) state.points = pts;
  }
}

// ---------------------------------------------------------------- surface of revolution
const SURFACE_MAX_LEVELS = 4, DRAWN_LINES = 48;
const surfaceCanvas = $("surface"), sctx = surfaceCanvas.getContext("2d");
let surface = null, surfaceSeq = 0, surfaceDraws = 0;
const view = {yaw: 0.6, pitch: 0.45};

function surfaceLevels() {
  // The curve's levels, but no more than the server's vertex cap allows (each level doubles both directions).
  let L = Math.min(state.levels, SURFACE_MAX_LEVELS);
  while (L > 0 && (state.sides << L) * (state.points.length << L) > limits.surface_vertices) L--;
  return L;
}

const surfacer = coalescer(refineSurface);
function requestSurface() {
  if (state.surface && $("surface-panel").open) surfacer.request();
}

async function revolveRequest(extra = {}) {
  return api("/api/revolve", Object.assign({scheme: state.scheme, params: paramsFor(state.scheme),
    points: state.points, levels: surfaceLevels(), closed: state.closed, sides: state.sides}, extra));
}

async function refineSurface() {
  const seq = ++surfaceSeq, el = $("surface-status");
  try {
    const r = await revolveRequest();
    if (seq !== surfaceSeq) return;
    surface = r;
    el.textContent = `${r.shape[0]} rings x ${r.shape[1]} profile points (${r.levels} levels, ${r.sides} sides); ` +
      `largest distance from a ring to its exact circle: ${r.circle_error.toExponential(1)}`;
    el.classList.remove("error");
  } catch (e) {
    if (seq !== surfaceSeq) return;
    surface = null;
    el.textContent = e.message; el.classList.add("error");
  }
  drawSurface();
}

function projector(G) {
  // Orthographic view of the grid, turned by view.yaw about the axis and tilted by view.pitch.
  let rmax = 1, zmin = Infinity, zmax = -Infinity;
  for (const ring of G) for (const p of ring) {
    rmax = Math.max(rmax, Math.hypot(p[0], p[1])); zmin = Math.min(zmin, p[2]); zmax = Math.max(zmax, p[2]);
  }
  const cw = surfaceCanvas.width, ch = surfaceCanvas.height, zmid = (zmin + zmax) / 2;
  const cy = Math.cos(view.yaw), sy = Math.sin(view.yaw), cp = Math.cos(view.pitch), sp = Math.sin(view.pitch);
  const extentY = (zmax - zmin) * cp + 2 * rmax * Math.abs(sp);
  const scale = 0.9 * Math.min(cw / (2 * rmax), ch / Math.max(extentY, 1));
  return p => {
    const x = cy * p[0] - sy * p[1], depth = sy * p[0] + cy * p[1];
    const y = cp * (p[2] - zmid) + sp * depth;
    return [cw / 2 + scale * x, ch / 2 - scale * y, depth * cp - (p[2] - zmid) * sp];
  };
}

function drawSurface() {
  const cw = surfaceCanvas.width, ch = surfaceCanvas.height;
  sctx.fillStyle = "#fff"; sctx.fillRect(0, 0, cw, ch);
  surfaceCanvas.dataset.rings = surface ? surface.shape[0] : 0;
  surfaceCanvas.dataset.draws = ++surfaceDraws;
  if (!surface) return;
  const G = surface.grid, nu = G.length, nv = G[0].length, proj = projector(G);
  const P = G.map(ring => ring.map(proj));
  const du = Math.max(1, Math.round(nu / DRAWN_LINES)), dv = Math.max(1, Math.round(nv / DRAWN_LINES));
  const segs = [];
  for (let i = 0; i < nu; i += du)                       // meridians: the refined profile, turned
    for (let j = 0; j + 1 < nv + (surface.closed_v ? 1 : 0); j++) segs.push([P[i][j], P[i][(j + 1) % nv]]);
  for (let j = 0; j < nv; j += dv)                       // rings: the exact circles
    for (let i = 0; i < nu; i++) segs.push([P[i][j], P[(i + 1) % nu][j]]);
  // back half first and lighter, so the front reads as in front
  for (const front of [false, true]) {
    sctx.strokeStyle = front ? "rgba(31,95,191,0.85)" : "rgba(31,95,191,0.18)";
    sctx.lineWidth = front ? 1 : 0.8;
    sctx.beginPath();
    for (const [a, b] of segs) {
      if ((a[2] + b[2] < 0) !== front) continue;
      sctx.moveTo(a[0], a[1]); sctx.lineTo(b[0], b[1]);
    }
    sctx.stroke();
  }
}

function exportOBJ() {
  revolveRequest({obj: true}).then(r => download(`subdiv-${state.scheme}-revolution.obj`,
    new Blob([r.obj], {type: "text/plain"}))).catch(e => { $("surface-status").textContent = e.message; });
}

function wireSurface() {
  const panel = $("surface-panel");
  panel.open = state.surface;
  panel.addEventListener("toggle", () => { state.surface = panel.open; writeHash(); draw(); requestSurface(); });
  $("sides").value = state.sides; $("sides-value").textContent = state.sides;
  $("sides").addEventListener("input", () => {
    state.sides = Number($("sides").value); $("sides-value").textContent = state.sides; writeHash(); requestSurface();
  });
  $("export-obj").addEventListener("click", exportOBJ);
  let last = null;
  surfaceCanvas.addEventListener("pointerdown", ev => { last = [ev.clientX, ev.clientY]; surfaceCanvas.setPointerCapture(ev.pointerId); });
  surfaceCanvas.addEventListener("pointermove", ev => {
    if (!last) return;
    view.yaw += (ev.clientX - last[0]) * 0.01;
    view.pitch = Math.max(-1.5, Math.min(1.5, view.pitch + (ev.clientY - last[1]) * 0.01));
    last = [ev.clientX, ev.clientY];
    drawSurface();
  });
  surfaceCanvas.addEventListener("pointerup", () => { last = null; });
}

// ---------------------------------------------------------------- export
function download(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name;
  document.body.append(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function mainPoints() { const m = curves[state.scheme]; return m ? m.points : []; }

function exportCSV() {
  // One "x,y" row per refined point: the format `subdiv refine` reads.
  const rows = mainPoints().map(p => p.join(","));
  download(`${state.scheme}-curve.csv`, new Blob(["x,y\n" + rows.join("\n") + "\n"], {type: "text/csv"}));
}

function exportJSON() {
  const doc = {points: mainPoints(), closed: state.closed, scheme: state.scheme, params: paramsFor(state.scheme),
               levels: state.levels, control_points: state.points};
  download(`${state.scheme}-curve.json`, new Blob([JSON.stringify(doc, null, 1) + "\n"], {type: "application/json"}));
}

function svgText() {
  const poly = (pts, closed, attrs) => {
    const d = pts.map(p => { const [x, y] = toCanvas(p); return `${+x.toFixed(3)},${+y.toFixed(3)}`; }).join(" ");
    return `<${closed ? "polygon" : "polyline"} points="${d}" fill="none" ${attrs}/>`;
  };
  const parts = [`<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}">`,
                 `<rect width="${W}" height="${H}" fill="#fff"/>`];
  state.overlays.filter(n => n !== state.scheme).forEach(n => {
    const c = curves[n];
    if (c && c.points.length) parts.push(poly(c.points, state.closed, `stroke="${colorOf(n)}" stroke-width="1.5" stroke-dasharray="6 4"`));
  });
  if (mainPoints().length) parts.push(poly(mainPoints(), state.closed, `stroke="#1f5fbf" stroke-width="2.5"`));
  if (state.polygon && state.points.length) {
    parts.push(poly(state.points, state.closed, `stroke="#9aa3b2" stroke-width="1" stroke-dasharray="3 3"`));
    for (const p of state.points) { const [x, y] = toCanvas(p); parts.push(`<circle cx="${x}" cy="${y}" r="5" fill="#1d2330"/>`); }
  }
  parts.push("</svg>");
  return parts.join("\n") + "\n";
}

function exportSVG() { download(`${state.scheme}-curve.svg`, new Blob([svgText()], {type: "image/svg+xml"})); }
function exportPNG() { canvas.toBlob(b => download(`${state.scheme}-curve.png`, b), "image/png"); }

// ---------------------------------------------------------------- pointer input
function worldAt(ev) {
  const r = canvas.getBoundingClientRect();
  const x = (ev.clientX - r.left) * W / r.width, y = (ev.clientY - r.top) * H / r.height;
  return [Math.round(x * 100) / 100, Math.round((H - y) * 100) / 100];
}

function hitTest(p) {
  let best = -1, bestD = HIT;
  state.points.forEach((q, i) => { const d = Math.hypot(q[0] - p[0], q[1] - p[1]); if (d <= bestD) { best = i; bestD = d; } });
  return best;
}

function nearestEdge(p) {
  // Index after which to insert p: the polygon edge closest to it.
  const n = state.points.length, m = state.closed ? n : n - 1;
  let best = n - 1, bestD = Infinity;
  for (let i = 0; i < m; i++) {
    const a = state.points[i], b = state.points[(i + 1) % n];
    const dx = b[0] - a[0], dy = b[1] - a[1], L = dx * dx + dy * dy;
    const t = L ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L)) : 0;
    const d = Math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1]);
    if (d < bestD) { bestD = d; best = i; }
  }
  return best;
}

function deletePoint(i) {
  if (i < 0) return;
  state.points.splice(i, 1);
  selected = -1;
  changed();
}

canvas.addEventListener("pointerdown", ev => {
  if (ev.button !== 0) return;
  canvas.focus();
  const p = worldAt(ev);
  let i = hitTest(p);
  if (i < 0) {
    if (ev.shiftKey && state.points.length >= 2) { i = nearestEdge(p) + 1; state.points.splice(i, 0, p); }
    else { state.points.push(p); i = state.points.length - 1; }
    changed({analysis: true});
  }
  selected = dragging = i;
  canvas.setPointerCapture(ev.pointerId);
  draw();
});

canvas.addEventListener("pointermove", ev => {
  if (dragging < 0) return;
  state.points[dragging] = worldAt(ev);
  requestRefine();
  draw();
});

canvas.addEventListener("pointerup", () => {
  if (dragging < 0) return;
  dragging = -1;
  changed();
});

canvas.addEventListener("dblclick", ev => deletePoint(hitTest(worldAt(ev))));
canvas.addEventListener("contextmenu", ev => {
  const i = hitTest(worldAt(ev));
  if (i >= 0) { ev.preventDefault(); deletePoint(i); }
});
canvas.addEventListener("keydown", ev => {
  if ((ev.key === "Delete" || ev.key === "Backspace") && selected >= 0) { ev.preventDefault(); deletePoint(selected); }
});

// ---------------------------------------------------------------- wiring
function wire() {
  $("scheme").addEventListener("change", () => {
    state.scheme = $("scheme").value; state.params = {};
    buildParams(); changed();
  });
  $("levels").addEventListener("input", () => {
    state.levels = Number($("levels").value); $("levels-value").textContent = state.levels; changed({analysis: false});
  });
  $("closed").addEventListener("change", () => { state.closed = $("closed").checked; changed(); });
  $("show-polygon").addEventListener("change", () => { state.polygon = $("show-polygon").checked; changed({analysis: false, refine: false}); });
  $("show-comb").addEventListener("change", () => { state.comb = $("show-comb").checked; changed({analysis: false}); });
  $("comb-scale").addEventListener("input", () => { state.combScale = Number($("comb-scale").value); changed({analysis: false, refine: false}); });
  $("clear").addEventListener("click", () => { state.points = []; selected = -1; changed(); });
  $("export-csv").addEventListener("click", exportCSV);
  $("export-json").addEventListener("click", exportJSON);
  $("export-svg").addEventListener("click", exportSVG);
  $("export-png").addEventListener("click", exportPNG);
  $("copy-link").addEventListener("click", async () => {
    writeHash();
    const input = $("share-url");
    try { await navigator.clipboard.writeText(location.href); setStatus("link copied"); }
    catch (e) { input.select(); setStatus("select the link below and copy it"); }
  });
  window.addEventListener("hashchange", () => { readHash(); syncControls(); buildParams(); changed(); });
}

async function init() {
  try {
    ({schemes: registry, limits} = await api("/api/schemes"));
  } catch (e) {
    setStatus("cannot load the scheme registry: " + e.message, true);
    return;
  }
  readHash();
  if (!specOf(state.scheme)) { setStatus(`unknown scheme ${state.scheme} in the link; showing tan`, true); state.scheme = "tan"; state.params = {}; }
  state.overlays = state.overlays.filter(specOf);
  buildSchemePicker(); buildParams(); syncControls(); wire(); wireSurface();
  changed();
  document.body.dataset.ready = "1";
}

// For tests and the console: the page's state, read-only by convention.
window.subdivPlayground = {state, curves: () => curves, svgText, colorOf, combSegments, surface: () => surface};
init();
