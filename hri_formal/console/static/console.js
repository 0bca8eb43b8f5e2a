// hri-formal operator console: plain JavaScript, no build step.
// Talks to the server only through the documented HTTP API (/api/...) and its event stream.
"use strict";
(function () {
  const NS = "http://www.w3.org/2000/svg";
  const params = new URLSearchParams(location.search);
  const token = params.get("token");
  const $ = (id) => document.getElementById(id);
  const esc = (v) => String(v).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;",
    '"': "&quot;", "'": "&#39;" })[c]);
  const app = { scenario: null, state: null, role: null, key: null, drawing: [], request: null,
                arb: {}, arbRobot: null,
                lastEvent: -1, messages: 0, rate: 0, reportsSent: {} };
  window.hri = app;

  function url(path) {
    if (!token) return path;
    return path + (path.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(token);
  }
  async function api(method, path, body) {
    const headers = { "Content-Type": "application/json" };
    if (app.key) headers["X-Operator-Key"] = app.key;
    const res = await fetch(url(path), { method, headers, credentials: "same-origin",
      body: body === undefined ? undefined : JSON.stringify(body) });
    let data = null;
    try { data = await res.json(); } catch (e) { data = { error: res.statusText }; }
    return { ok: res.ok, status: res.status, data };
  }

  // -- the map ---------------------------------------------------------------------------
  const svg = $("map");
  let world = null;           // <g> in metres, y up
  const layers = {};
  function el(tag, attrs, parent) {
    const e = document.createElementNS(NS, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function buildMap() {
    const sc = app.scenario, W = sc.cols * sc.cell_size, H = sc.rows * sc.cell_size, m = 0.3;
    svg.setAttribute("viewBox", `${-m} ${-m} ${W + 2 * m} ${H + 2 * m}`);
    world = el("g", { transform: `matrix(1 0 0 -1 0 ${H})`, id: "world" }, svg);
    for (const name of ["cells", "risky", "obstacles", "goals", "ranges", "plans", "trails",
                        "drawing", "robots"]) layers[name] = el("g", { id: "layer-" + name }, world);
    const cs = sc.cell_size;
    el("rect", { x: 0, y: 0, width: W, height: H, fill: "#fff", stroke: "#333",
                 "stroke-width": 0.03 }, layers.cells);
    for (let i = 0; i <= sc.cols; i++)
      el("line", { x1: i * cs, y1: 0, x2: i * cs, y2: H, stroke: "#dde", "stroke-width": 0.01 }, layers.cells);
    for (let j = 0; j <= sc.rows; j++)
      el("line", { x1: 0, y1: j * cs, x2: W, y2: j * cs, stroke: "#dde", "stroke-width": 0.01 }, layers.cells);
    svg.addEventListener("click", onMapClick);
  }
  app.toWorld = function (clientX, clientY) {
    const p = svg.createSVGPoint(); p.x = clientX; p.y = clientY;
    const q = p.matrixTransform(world.getScreenCTM().inverse());
    return [q.x, q.y];
  };
  app.toClient = function (x, y) {
    const p = svg.createSVGPoint(); p.x = x; p.y = y;
    const q = p.matrixTransform(world.getScreenCTM());
    return { x: q.x, y: q.y };
  };
  function clear(g) { while (g.firstChild) g.removeChild(g.firstChild); }
  function color(rid) {
    const r = app.scenario.robots.find((r) => r.id === rid);
    return r ? r.color : "#888";
  }
  function cellRect(c, attrs, parent) {
    const cs = app.scenario.cell_size;
    return el("rect", Object.assign({ x: c[0] * cs, y: c[1] * cs, width: cs, height: cs }, attrs), parent);
  }
  function pts(list) { return list.map((p) => p[0].toFixed(3) + "," + p[1].toFixed(3)).join(" "); }
  function center(c) { const cs = app.scenario.cell_size; return [(c[0] + 0.5) * cs, (c[1] + 0.5) * cs]; }

  function drawState() {
    const st = app.state, sc = app.scenario;
    clear(layers.risky); clear(layers.obstacles); clear(layers.goals); clear(layers.ranges);
    clear(layers.plans); clear(layers.trails); clear(layers.robots);
    for (const c of st.known_cells) cellRect(c, { fill: "#d9d9d9", class: "known-cell" }, layers.risky);
    for (const c of st.risky) cellRect(c, { fill: "#f4c2cf", class: "risky-cell" }, layers.risky);
    for (const o of st.obstacles) {
      const attrs = o.known
        ? { fill: "#4d4d4d", stroke: "#222", "stroke-width": 0.02, class: "obstacle known" }
        : { fill: "none", stroke: "#999", "stroke-width": 0.03, "stroke-dasharray": "0.08 0.06",
            class: "obstacle unsensed" };
      el("polygon", Object.assign({ points: pts(o.polygon) }, attrs), layers.obstacles);
    }
    const owner = {};
    for (const rid in st.robots) for (const g of st.robots[rid].goals) owner[g] = rid;
    for (const g of sc.goals) {
      const who = st.goals_reached[g.prop] || owner[g.prop];
      const done = g.prop in st.goals_reached;
      for (const c of g.cells) {
        const [x, y] = center(c), r = 0.3 * sc.cell_size;
        el("polygon", { points: pts([[x, y - r], [x + r, y], [x, y + r], [x - r, y]]),
                        fill: done ? (who ? color(who) : "#bbb") : "#fff",
                        stroke: who ? color(who) : "#888", "stroke-width": 0.05,
                        class: "goal" + (done ? " reached" : ""), "data-goal": g.prop }, layers.goals);
      }
    }
    for (const rid in st.robots) {
      const r = st.robots[rid], spec = sc.robots.find((x) => x.id === rid), col = color(rid);
      el("circle", { cx: r.position[0], cy: r.position[1], r: spec.sensor_range, fill: "none",
                     stroke: col, "stroke-width": 0.02, opacity: 0.7 }, layers.ranges);
      el("circle", { cx: r.position[0], cy: r.position[1], r: spec.comm_range, fill: "none",
                     stroke: col, "stroke-width": 0.015, "stroke-dasharray": "0.1 0.1", opacity: 0.5 },
         layers.ranges);
      if (r.trail.length > 1)
        el("polyline", { points: pts(r.trail), fill: "none", stroke: col, "stroke-width": 0.05,
                         opacity: 0.45 }, layers.trails);
      // the robot's own plan (dashed; from the robot only when it follows it now)
      const cells = r.plan.map(center);
      const own = r.mode === "robot" ? [r.position].concat(cells) : cells;
      if (own.length > 1)
        el("polyline", { points: pts(own), fill: "none", stroke: col, "stroke-width": 0.04,
                         "stroke-dasharray": "0.12 0.08", class: "plan" }, layers.plans);
      // the operator's path: solid while followed, dotted while the robot goes back along it
      if (r.human_path && r.human_path.length > 1)
        el("polyline", { points: pts(r.human_path), fill: "none", stroke: col,
                         "stroke-width": r.mode === "human" ? 0.07 : 0.04,
                         "stroke-dasharray": r.mode === "human" ? "none" : "0.03 0.06",
                         class: "human-path " + r.mode }, layers.plans);
      const g = el("g", { class: "robot", "data-robot": rid }, layers.robots);
      el("circle", { cx: r.position[0], cy: r.position[1], r: 0.22 * sc.cell_size, fill: col,
                     stroke: r.mode === "human" ? "#000" : "#fff", "stroke-width": 0.05 }, g);
      const t = el("text", { x: r.position[0], y: -r.position[1] + 0.08, "font-size": 0.24,
                             "text-anchor": "middle", fill: "#fff", transform: "scale(1,-1)" }, g);
      t.textContent = rid.replace(/^r/, "");
    }
    drawDrawing();
  }

  // -- drawing a path ----------------------------------------------------------------------
  function crossedCells(points) {
    const cs = app.scenario.cell_size, out = [];
    for (let i = 0; i + 1 < points.length; i++) {
      const [x0, y0] = points[i], [x1, y1] = points[i + 1];
      const n = Math.max(2, Math.ceil(Math.hypot(x1 - x0, y1 - y0) / (cs / 20)) + 1);
      for (let k = 0; k < n; k++) {
        const x = x0 + (x1 - x0) * k / (n - 1), y = y0 + (y1 - y0) * k / (n - 1);
        const c = [Math.min(app.scenario.cols - 1, Math.floor(x / cs)),
                   Math.min(app.scenario.rows - 1, Math.floor(y / cs))];
        const last = out[out.length - 1];
        if (!last || last[0] !== c[0] || last[1] !== c[1]) out.push(c);
      }
    }
    return out;
  }
  function drawArbitration(req) {
    const jp = req.details.joint_plan;
    if (jp) for (const rid in jp)
      el("polyline", { points: pts(jp[rid].map(center)), fill: "none", stroke: color(rid),
                       "stroke-width": 0.05, "stroke-dasharray": "0.02 0.08", class: "joint-plan" },
         layers.drawing);
    for (const rid in app.arb) {
      const p = app.arb[rid];
      for (const c of crossedCells(p))
        cellRect(c, { fill: color(rid), opacity: 0.18, class: "drawn-cell" }, layers.drawing);
      el("polyline", { points: pts(p), fill: "none", stroke: color(rid), "stroke-width": 0.06,
                       class: "drawn-arb" }, layers.drawing);
    }
  }
  function drawDrawing() {
    clear(layers.drawing);
    const req = app.request;
    if (req && req.kind === "arbitrate") { drawArbitration(req); return; }
    if (!req || req.kind !== "path") return;
    const goal = req.details.goal_cell;
    if (goal) cellRect(goal, { fill: "none", stroke: "#e08a00", "stroke-width": 0.06 }, layers.drawing);
    const p = app.drawing;
    if (!p.length) return;
    for (const c of crossedCells(p))
      cellRect(c, { fill: "#ffd34d", opacity: 0.45, class: "drawn-cell" }, layers.drawing);
    el("polyline", { points: pts(p), fill: "none", stroke: "#e08a00", "stroke-width": 0.06,
                     id: "drawn-path" }, layers.drawing);
    for (const q of p) el("circle", { cx: q[0], cy: q[1], r: 0.07, fill: "#e08a00" }, layers.drawing);
  }
  function onMapClick(ev) {
    if (app.role !== "operator" || !app.request) return;
    const [x, y] = app.toWorld(ev.clientX, ev.clientY);
    const sc = app.scenario;
    if (x < 0 || y < 0 || x > sc.cols * sc.cell_size || y > sc.rows * sc.cell_size) return;
    if (app.request.kind === "arbitrate") {
      const rid = app.arbRobot;
      if (!rid) return;
      const c = [Math.floor(x / sc.cell_size), Math.floor(y / sc.cell_size)];
      if (!app.arb[rid]) app.arb[rid] = [center(app.request.details.cells[rid])];
      app.arb[rid].push(center(c));
      drawDrawing();
      return;
    }
    if (app.request.kind !== "path") return;
    if (!app.drawing.length) app.drawing.push(app.request.details.start.slice());
    app.drawing.push([Math.round(x * 1000) / 1000, Math.round(y * 1000) / 1000]);
    $("request-error").textContent = "";
    drawDrawing();
  }

  // -- requests ----------------------------------------------------------------------------
  function describe(req) {
    const d = req.details;
    if (req.kind === "consent")
      return `Robot <b>${esc(req.robot)}</b> (trust <b>${Number(d.trust).toFixed(2)}</b>) asks you to plan ` +
        `its path to goal <b>${d.goal_cell ? "[" + esc(d.goal_cell) + "]" : ""}</b> through the gap ` +
        `(risky cells ${(d.risky_cells || []).map((c) => "[" + esc(c) + "]").join(" ")}): ` +
        `${esc(d.robot_moves)} moves on its own plan, about ${esc(d.human_moves)} through the gap.`;
    if (req.kind === "path")
      return `Draw the path of robot <b>${esc(req.robot)}</b> from its position to goal cell ` +
        `<b>[${esc(d.goal_cell)}]</b>, keeping <b>${Number(d.clearance).toFixed(2)} m</b> from the obstacles ` +
        `the team knows; it may cross risky cells but no other obstacle cell.`;
    return `Robots <b>${esc(req.robots.join(", "))}</b> are in a conflict the protocol could not clear. ` +
      (d.joint_plan ? "The supervisor has a joint plan for them." : "The supervisor found no joint plan.");
  }
  function showRequest() {
    const open = (app.state.requests || []);
    const req = open.length ? open[0] : null;
    const card = $("request-card");
    if (!req) {
      if (app.request) { app.request = null; app.drawing = []; drawDrawing(); }
      card.hidden = true; svg.classList.remove("drawing"); return;
    }
    if (!app.request || app.request.id !== req.id) {
      app.request = req; app.drawing = []; $("request-error").textContent = "";
      $("request-title").textContent = `Request ${req.id}: ${req.kind}`;
      $("request-text").innerHTML = describe(req);
      $("consent-actions").hidden = req.kind !== "consent";
      $("path-actions").hidden = req.kind !== "path";
      $("arbitrate-actions").hidden = req.kind !== "arbitrate";
      if (req.kind === "arbitrate") buildArbitration(req);
      drawDrawing();
    }
    card.hidden = false;
    card.dataset.kind = req.kind; card.dataset.request = req.id;
    svg.classList.toggle("drawing", req.kind !== "consent" && app.role === "operator");
    const left = Math.max(0, req.deadline - app.state.step);
    $("request-countdown").textContent = app.state.paused
      ? `${left} steps (paused)` : `${(left * app.scenario.dt / app.state.speed).toFixed(1)} s`;
  }
  async function answer(body) {
    const r = await api("POST", "/api/answer", body);
    if (!r.ok) $("request-error").textContent = r.data.error || ("refused (" + r.status + ")");
    else { $("request-error").textContent = ""; }
    return r;
  }
  $("btn-accept").onclick = () => answer({ request: app.request.id, accept: true });
  $("btn-decline").onclick = () => answer({ request: app.request.id, accept: false });
  $("btn-path-decline").onclick = () => answer({ request: app.request.id, accept: false });
  $("btn-arb-accept").onclick = () => answer({ request: app.request.id, accept: true });
  $("btn-arb-decline").onclick = () => answer({ request: app.request.id, accept: false });
  function buildArbitration(req) {
    app.arb = {}; app.arbRobot = req.robots[0];
    $("btn-arb-accept").dataset.none = req.details.joint_plan ? "" : "1";
    const box = $("arb-robots"); box.textContent = "";
    for (const rid of req.robots) {
      const b = document.createElement("button");
      b.className = "act arb-robot"; b.dataset.robot = rid; b.textContent = "draw " + rid;
      b.style.borderColor = color(rid);
      b.onclick = () => { app.arbRobot = rid; markArbRobot(); };
      box.appendChild(b);
    }
    markArbRobot();
  }
  function markArbRobot() {
    document.querySelectorAll(".arb-robot").forEach((b) =>
      b.classList.toggle("selected", b.dataset.robot === app.arbRobot));
  }
  $("btn-arb-wait").onclick = () => {
    const rid = app.arbRobot; if (!rid) return;
    if (!app.arb[rid]) app.arb[rid] = [center(app.request.details.cells[rid])];
    const p = app.arb[rid]; p.push(p[p.length - 1].slice()); drawDrawing();
  };
  $("btn-arb-clear").onclick = () => { app.arb = {}; drawDrawing(); };
  $("btn-arb-submit").onclick = () => answer({ request: app.request.id, paths: app.arb });
  $("btn-undo").onclick = () => { app.drawing.pop(); if (app.drawing.length === 1) app.drawing = []; drawDrawing(); };
  $("btn-clear").onclick = () => { app.drawing = []; drawDrawing(); };
  $("btn-submit").onclick = async () => {
    if (app.drawing.length < 2) { $("request-error").textContent = "click at least one point on the map first"; return; }
    await answer({ request: app.request.id, path: app.drawing });
  };

  // -- controls ----------------------------------------------------------------------------
  const control = (body) => api("POST", "/api/control", body);
  $("btn-start").onclick = () => control({ action: "resume" });
  $("btn-pause").onclick = () => control({ action: app.state && app.state.paused ? "resume" : "pause" });
  $("btn-step").onclick = () => control({ action: "step" });
  $("speed").onchange = (e) => control({ action: "speed", speed: Number(e.target.value) });

  // -- trust -------------------------------------------------------------------------------
  function buildTrust() {
    const box = $("trust-rows");
    for (const r of app.scenario.robots) {
      const row = document.createElement("div");
      row.className = "trust-row"; row.dataset.robot = r.id;
      row.innerHTML = `<span class="name"></span>` +
        `<span class="bar model"><i></i></span><span class="value"></span>` +
        `<span class="yours">yours</span><input type="range" min="0" max="1" step="0.01" class="act" ` +
        `id="trust-${esc(r.id)}" aria-label="your trust in ${esc(r.id)}"><span class="reported"></span>`;
      box.appendChild(row);
      const name = row.querySelector(".name");
      name.textContent = r.id; name.style.color = r.color;
      row.querySelector(".bar.model i").style.background = r.color;
      const input = row.querySelector("input");
      input.addEventListener("change", async () => {
        const v = Number(input.value);
        const res = await api("POST", "/api/trust", { robot: r.id, trust: v });
        if (res.ok) row.querySelector(".reported").textContent = v.toFixed(2);
      });
    }
  }
  function drawTrust() {
    const st = app.state;
    for (const r of app.scenario.robots) {
      const row = document.querySelector(`.trust-row[data-robot="${r.id}"]`);
      const t = st.robots[r.id].trust;
      row.querySelector(".bar.model i").style.width = (100 * t).toFixed(1) + "%";
      row.querySelector(".value").textContent = t.toFixed(2);
      const input = row.querySelector("input");
      if (!input.dataset.touched && document.activeElement !== input) {
        input.value = (st.reports[r.id] !== undefined ? st.reports[r.id] : st.robots[r.id].trust);
      }
      if (st.reports[r.id] !== undefined) row.querySelector(".reported").textContent = st.reports[r.id].toFixed(2);
    }
    const plot = $("trust-plot"); clear(plot);
    const maxStep = Math.max(10, st.step);
    for (const r of app.scenario.robots) {
      const h = st.trust_history[r.id] || [];
      const line = h.map((p) => [300 * p[0] / maxStep, 88 - 86 * p[1]]);
      if (line.length) el("polyline", { points: line.map((p) => p[0].toFixed(1) + "," + p[1].toFixed(1)).join(" "),
                                        fill: "none", stroke: r.color, "stroke-width": 1.5 }, plot);
    }
    $("workload-bar").querySelector("i").style.width = (100 * st.workload).toFixed(1) + "%";
    $("workload-value").textContent = st.workload.toFixed(2);
    $("pairing").textContent = st.pairing || "none";
  }
  document.addEventListener("input", (e) => { if (e.target.type === "range") e.target.dataset.touched = "1"; });

  // -- events ------------------------------------------------------------------------------
  function drawEvents() {
    const list = $("events");
    for (const ev of app.state.events) {
      if (ev.index <= app.lastEvent) continue;
      app.lastEvent = ev.index;
      const li = document.createElement("li");
      li.className = ev.type; li.dataset.type = ev.type;
      li.textContent = `${ev.step}: ${ev.text}`;
      list.insertBefore(li, list.firstChild);
    }
  }

  // -- the whole view ----------------------------------------------------------------------
  function render() {
    const st = app.state;
    $("mission-clock").textContent = `step ${st.step} · ${st.time.toFixed(1)} s`;
    const badge = $("mission-state");
    const label = st.done ? "done" : st.busy ? "planning…" : st.paused ? (st.started ? "paused" : "not started") : "running";
    badge.textContent = label;
    badge.className = "badge " + (st.done ? "done" : st.paused ? "paused" : "running");
    const op = app.role === "operator";
    document.querySelectorAll(".act").forEach((b) => { b.disabled = !op || st.done; });
    if ($("btn-arb-accept").dataset.none === "1") $("btn-arb-accept").disabled = true;
    $("btn-start").hidden = st.started;
    $("btn-pause").hidden = !st.started;
    $("btn-pause").disabled = !op || st.done || !st.started;
    $("btn-pause").textContent = st.paused ? "Resume" : "Pause";
    $("btn-step").disabled = !op || st.done || !st.paused;
    const sel = $("speed"), want = String(st.speed);
    if (![...sel.options].some((o) => o.value === want)) {  // e.g. --speed 4
      const o = document.createElement("option"); o.value = want; o.textContent = want + "×";
      sel.appendChild(o);
    }
    if (document.activeElement !== sel) sel.value = want;
    if (st.done) { $("done-message").hidden = false; $("done-message").textContent = "Mission over: " + st.done_reason; }
    drawState(); drawTrust(); drawEvents(); showRequest();
  }
  function onState(data) { app.state = data; app.messages++; render(); }

  async function start() {
    const sc = await api("GET", "/api/scenario");
    if (!sc.ok) { $("mission-state").textContent = sc.data.error || "error"; return; }
    app.scenario = sc.data;
    $("scenario-name").textContent = "· " + sc.data.name;
    buildMap(); buildTrust();
    const claim = await api("POST", "/api/claim");
    app.role = claim.ok ? "operator" : "viewer";
    if (claim.ok) app.key = claim.data.key;
    $("role").textContent = app.role === "operator" ? "operator" : "read-only";
    $("role").className = "badge " + app.role;
    $("readonly-banner").hidden = app.role === "operator";
    document.body.dataset.role = app.role;
    const first = await api("GET", "/api/state");
    if (first.ok) onState(first.data);
    const es = new EventSource(url("/api/stream" + (app.key ? "?key=" + encodeURIComponent(app.key) : "")));
    es.addEventListener("state", (e) => onState(JSON.parse(e.data)));
    es.addEventListener("tick", (e) => {
      app.messages++;
      const t = JSON.parse(e.data);
      if (app.state) { app.state.busy = t.busy; }
    });
    setInterval(() => { app.rate = app.messages; app.messages = 0; $("rate").textContent = app.rate + " upd/s"; }, 1000);
    window.addEventListener("pagehide", () => {
      if (app.key) navigator.sendBeacon(url("/api/release?key=" + encodeURIComponent(app.key)));
    });
  }
  start();
})();
