/* laserkin viewer — plain browser JavaScript, no dependencies, no build step.
 *
 * The file is embedded into the service binary and served as a classic script, so everything
 * lives in one IIFE, split into sections of plain functions:
 *
 *   1. Constants and state
 *   2. Math: vectors, 4x4 matrices, standard-DH forward kinematics
 *   3. Formatting, DOM and canvas helpers, the status area
 *   4. The request form: defaults, presets, polygon editor, request building
 *   5. Talking to the server: POST /solve, WebSocket /ws/solve
 *   6. The 3D arm view: own camera and projection on a 2D canvas
 *   7. Plots: own line-plot code with axes, ticks and legends
 *   8. Results: method table, null-space summary, warnings
 *   9. Playback, timeline, rendering schedule and wiring
 */
"use strict";
(function () {

  /* ======================================================================================
   * 1. Constants and state
   * ==================================================================================== */

  const METHODS = ["analytic", "open_loop", "closed_loop", "nullspace"];
  const METHOD_COLORS = {
    analytic: "#1f77b4",
    open_loop: "#e8710a",
    closed_loop: "#2ca02c",
    nullspace: "#8e44ad",
  };
  const EXTRA_COLORS = ["#d62728", "#17becf", "#7f7f7f", "#bcbd22"];
  /* Log plots cannot show 0; exact zeros (the analytic method often hits them) are clamped here,
   * and the captions say so. */
  const LOG_FLOOR = 1e-17;
  const NOZZLE_TOOL = [[1, 0, 0, 30], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
  const IDENTITY = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
  const PI = Math.PI;

  /* Used only when GET /defaults fails, so the page is still usable; the status says so. */
  const FALLBACK_DEFAULTS = {
    robot: {
      dh: [
        { alpha: PI / 2, a: 0, d: 0, offset: 0 },
        { alpha: 0, a: 100, d: 0, offset: 0 },
        { alpha: PI / 2, a: 0, d: 0, offset: 0 },
        { alpha: -PI / 2, a: 0, d: 100, offset: 0 },
        { alpha: PI / 2, a: 0, d: 0, offset: 0 },
        { alpha: 0, a: 0, d: 50, offset: 0 },
      ],
      base: IDENTITY,
      tool: IDENTITY,
      joint_limits: [[-PI, PI], [-PI, PI], [-PI, PI], [-PI, PI], [-PI, PI], [-PI, PI]],
    },
    task: {
      polygon: [[100, 50], [160, 50], [160, -50], [100, -50]],
      cut_z: -50, approach_height: 30, points_per_side: 70, points_approach: 10,
      dt: 0.01, time_scaling: "trapezoidal",
    },
    methods: METHODS.slice(),
    configuration: { shoulder: "front", elbow: "up", wrist: "negative" },
    closed_loop: { gain: 50, refine: true, tolerance: 1e-12, max_iterations: 20 },
    nullspace: { objective: "manipulability", k0: 1e-5, gradient: "analytic" },
    singularity_thresholds: { elbow: 0.05, shoulder: 5, wrist: 0.05 },
  };
  /* The server's k0 default per objective (SolveRequest.nullspace.k0: "1e-5 for manipulability,
   * 100 for joint_limits"). GET /defaults only shows the default objective's, so the others are
   * written down here; the one /defaults returns wins for its objective. */
  const OBJECTIVE_K0 = { manipulability: 1e-5, joint_limits: 100 };

  const state = {
    defaults: null,        // the SolveRequest from GET /defaults (or the fallback)
    polygon: [],           // [[x, y], ...] as edited
    refineKind: "boolean", // closed_loop.refine is rendered as a checkbox or a number, after /defaults
    solved: null,          // {robot, task} of the request that produced `response`
    response: null,        // last SolveResponse (POST, or the WS "result"), or the live skeleton
    live: null,            // per-step arrays while a stream runs
    lastStepCount: 0,
    method: "",            // method shown in the arm view and the singularity plot
    index: 0,              // current point
    playing: false,
    playClock: 0,          // simulated time (s) during playback
    busy: null,            // "solve" | "stream" | null
    ws: null,
    wsSession: null,       // {phase} of the stream that owns the page; older sockets are ignored
    abort: null,
    camera: null,
    k0Defaults: Object.assign({}, OBJECTIVE_K0), // k0 per objective (the /defaults one wins)
    k0Edited: false,       // the user typed into k0: switching the objective keeps their value
    stale: "",             // why the shown result is not the form's (a later request failed)
    streamBaseline: null,  // the closed-loop manipulability streamed with the steps
    follow: true,          // the arm and the timeline follow the streamed steps
  };

  /* ======================================================================================
   * 2. Math
   * ==================================================================================== */

  const V = {
    add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
    sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
    scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
    dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
    cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
    norm: (a) => Math.hypot(a[0], a[1], a[2]),
    unit(a) { const n = V.norm(a); return n > 0 ? V.scale(a, 1 / n) : [0, 0, 0]; },
    dist: (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]),
  };

  function mat4Mul(A, B) {
    const C = [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]];
    for (let i = 0; i < 4; i++) {
      for (let j = 0; j < 4; j++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += A[i][k] * B[k][j];
        C[i][j] = s;
      }
    }
    return C;
  }
  const mat4Origin = (T) => [T[0][3], T[1][3], T[2][3]];
  const mat4Axis = (T, c) => [T[0][c], T[1][c], T[2][c]];

  function isMat4(T) {
    return Array.isArray(T) && T.length === 4 &&
      T.every((r) => Array.isArray(r) && r.length === 4 && r.every(Number.isFinite));
  }

  /* Standard DH: A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha). */
  function dhTransform(alpha, a, d, theta) {
    const ct = Math.cos(theta), st = Math.sin(theta);
    const ca = Math.cos(alpha), sa = Math.sin(alpha);
    return [
      [ct, -st * ca, st * sa, a * ct],
      [st, ct * ca, -ct * sa, a * st],
      [0, sa, ca, d],
      [0, 0, 0, 1],
    ];
  }

  /* All frames: frames[0] = base, frames[i] = base * A_1 ... A_i; tool = frames[n] * tool.
   * theta_i = q_i + offset_i. */
  function forwardKinematics(robot, q) {
    const base = isMat4(robot.base) ? robot.base : IDENTITY;
    const tool = isMat4(robot.tool) ? robot.tool : IDENTITY;
    const frames = [base];
    let T = base;
    robot.dh.forEach((link, i) => {
      const theta = (Number(q[i]) || 0) + (Number(link.offset) || 0);
      T = mat4Mul(T, dhTransform(Number(link.alpha) || 0, Number(link.a) || 0, Number(link.d) || 0, theta));
      frames.push(T);
    });
    return { frames, tool: mat4Mul(T, tool) };
  }

  /* A rough reach of the arm (sum of link lengths), to size grids and views. */
  function robotReach(robot) {
    let r = 0;
    if (robot && Array.isArray(robot.dh)) {
      robot.dh.forEach((l) => { r += Math.abs(Number(l.a) || 0) + Math.abs(Number(l.d) || 0); });
    }
    if (robot && isMat4(robot.tool)) r += V.norm(mat4Origin(robot.tool));
    return r > 0 ? r : 250;
  }

  /* ======================================================================================
   * 3. Formatting, DOM and canvas helpers, the status area
   * ==================================================================================== */

  const $ = (id) => document.getElementById(id);

  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    if (attrs) {
      for (const [k, v] of Object.entries(attrs)) {
        if (v === undefined || v === null) continue;
        if (k === "text") e.textContent = v;
        else if (k === "class") e.className = v;
        else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
        else e.setAttribute(k, v);
      }
    }
    (children || []).forEach((c) => e.append(c));
    return e;
  }

  const isNum = (v) => typeof v === "number" && Number.isFinite(v);

  /* Numbers for people: exponent notation for tiny/huge values, 4 significant digits otherwise. */
  function fmt(v, digits) {
    if (!isNum(v)) return "—";
    if (v === 0) return "0";
    const a = Math.abs(v);
    if (a < 1e-3 || a >= 1e7) return v.toExponential(digits === undefined ? 3 : digits - 1);
    // Never round away integer digits (902820 must not read 902800).
    const sig = Math.min(21, Math.max(digits || 4, Math.floor(Math.log10(a)) + 1));
    return Number(v.toPrecision(sig)).toString();
  }

  const methodColor = (m, i) => METHOD_COLORS[m] || EXTRA_COLORS[(i || 0) % EXTRA_COLORS.length];

  function methodOrder(results) {
    const keys = Object.keys(results || {});
    return METHODS.filter((m) => keys.includes(m)).concat(keys.filter((k) => !METHODS.includes(k)));
  }

  const clone = (x) => JSON.parse(JSON.stringify(x));

  /* Size a canvas's backing store to its CSS box times devicePixelRatio, so lines stay crisp. */
  function prepareCanvas(canvas) {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (!w || !h) return null;
    const dpr = window.devicePixelRatio || 1;
    const bw = Math.round(w * dpr), bh = Math.round(h * dpr);
    if (canvas.width !== bw || canvas.height !== bh) { canvas.width = bw; canvas.height = bh; }
    const ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { ctx, w, h };
  }

  /* The status area is the one place where progress and every error end up.
   * kind: info | busy | ok | error. `errors` is a list of {path, message}. */
  function setStatus(text, kind, errors) {
    const s = $("status");
    s.textContent = text;
    s.className = "status-" + (kind || "info");
    const ul = $("status-errors");
    ul.replaceChildren();
    (errors || []).forEach((e) => {
      const path = e && e.path !== undefined && e.path !== "" ? String(e.path) + ": " : "";
      ul.append(el("li", { text: path + (e && e.message !== undefined ? String(e.message) : String(e)) }));
    });
  }

  /* RFC 9457 problem details, from HTTP or from a WS {"type":"error"} message. */
  function showProblem(problem, httpStatus, prefix) {
    const p = problem && typeof problem === "object" ? problem : {};
    const status = p.status || httpStatus || "";
    const title = p.title || "Request failed";
    const detail = p.detail ? ": " + p.detail : "";
    const errors = Array.isArray(p.errors) ? p.errors : [];
    setStatus(`${prefix ? prefix + " " : ""}error ${status} ${title}${detail}`.replace(/\s+/g, " ").trim(),
      "error", errors);
    markInvalid(errors);
  }

  /* The form control an error path (`task.cut_z`, `task.polygon[2][0]`, `robot.dh[1].a`, …)
   * points at, or null. */
  const PATH_FIELDS = {
    "task.cut_z": "cut-z", "task.approach_height": "approach-height", "task.points_per_side": "points-per-side",
    "task.points_approach": "points-approach", "task.dt": "dt", "task.time_scaling": "time-scaling",
    "configuration.shoulder": "cfg-shoulder", "configuration.elbow": "cfg-elbow", "configuration.wrist": "cfg-wrist",
    "closed_loop.gain": "cl-gain", "closed_loop.refine": "cl-refine", "closed_loop.tolerance": "cl-tolerance",
    "closed_loop.max_iterations": "cl-max-iterations",
    "nullspace.k0": "ns-k0", "nullspace.objective": "ns-objective", "nullspace.gradient": "ns-gradient",
    "pace_ms": "pace-ms", "methods": "method-analytic",
  };
  function fieldsForPath(path) {
    const p = String(path || "");
    if (PATH_FIELDS[p]) return [$(PATH_FIELDS[p])];
    const v = /^task\.polygon\[(\d+)\](?:\[([01])\])?/.exec(p);
    if (v) {
      const axes = v[2] === undefined ? ["x", "y"] : [v[2] === "0" ? "x" : "y"];
      return axes.map((a) => $(`vertex-${v[1]}-${a}`));
    }
    if (p === "task.polygon" || p.startsWith("task.polygon")) return [$("polygon-canvas")];
    if (p === "robot" || p.startsWith("robot.") || p.startsWith("robot[")) {
      $("robot-json").closest("details").open = true;
      return [$("robot-json")];
    }
    if (p.startsWith("methods")) return [$("method-analytic")];
    return [];
  }

  /* Mark the controls the server's (or our own) errors name; cleared before every request. */
  function markInvalid(errors) {
    clearInvalid();
    (errors || []).forEach((e) => fieldsForPath(e && e.path).forEach((f) => {
      if (!f) return;
      f.classList.add("invalid");
      f.setAttribute("aria-invalid", "true");
    }));
  }
  function clearInvalid() {
    document.querySelectorAll(".invalid").forEach((f) => { f.classList.remove("invalid"); f.removeAttribute("aria-invalid"); });
  }

  /* ======================================================================================
   * 4. The request form
   * ==================================================================================== */

  function setValue(id, v) {
    const e = $(id);
    if (!e || v === undefined || v === null) return;
    if (e.type === "checkbox") e.checked = Boolean(v);
    else e.value = String(v);
  }

  /* closed_loop.refine: the contract names it but not its type. Render whatever /defaults uses. */
  function setupRefineField(v) {
    const input = $("cl-refine");
    if (typeof v === "number") {
      state.refineKind = "number";
      input.type = "number";
      input.step = "any";
    } else {
      state.refineKind = "boolean";
      input.type = "checkbox";
    }
  }

  /* Pretty-print the robot with one DH row or matrix row per line: easy to edit by hand. */
  function formatRobot(robot) {
    const lines = ["{"];
    const keys = Object.keys(robot);
    keys.forEach((k, ki) => {
      const v = robot[k];
      const comma = ki < keys.length - 1 ? "," : "";
      if (Array.isArray(v) && v.length && (Array.isArray(v[0]) || typeof v[0] === "object")) {
        lines.push(`  ${JSON.stringify(k)}: [`);
        v.forEach((row, i) => lines.push("    " + JSON.stringify(row) + (i < v.length - 1 ? "," : "")));
        lines.push("  ]" + comma);
      } else {
        lines.push(`  ${JSON.stringify(k)}: ${JSON.stringify(v)}${comma}`);
      }
    });
    lines.push("}");
    return lines.join("\n");
  }

  /* Parse the robot textarea; null (and an inline message) when it is not usable. */
  function readRobot() {
    const errBox = $("robot-json-error");
    try {
      const r = JSON.parse($("robot-json").value);
      if (!r || typeof r !== "object" || Array.isArray(r)) throw new Error("robot must be a JSON object");
      errBox.textContent = "";
      return r;
    } catch (e) {
      errBox.textContent = "robot JSON: " + e.message;
      return null;
    }
  }

  /* A robot good enough to draw (the server validates the real thing). */
  function drawableRobot(r) {
    return r && Array.isArray(r.dh) && r.dh.length > 0 && r.dh.every((l) => l && typeof l === "object") ? r : null;
  }

  function fillForm(req) {
    const t = req.task || {};
    state.polygon = Array.isArray(t.polygon) ? t.polygon.map((p) => [Number(p[0]), Number(p[1])]) : [];
    setValue("cut-z", t.cut_z);
    setValue("approach-height", t.approach_height);
    setValue("points-per-side", t.points_per_side);
    setValue("points-approach", t.points_approach);
    setValue("dt", t.dt);
    setValue("time-scaling", t.time_scaling);

    if (Array.isArray(req.methods)) {
      METHODS.forEach((m) => { $("method-" + m).checked = req.methods.includes(m); });
    }
    const c = req.configuration || {};
    setValue("cfg-shoulder", c.shoulder);
    setValue("cfg-elbow", c.elbow);
    setValue("cfg-wrist", c.wrist);

    const cl = req.closed_loop || {};
    setValue("cl-gain", cl.gain);
    setupRefineField(cl.refine);
    setValue("cl-refine", cl.refine);
    setValue("cl-tolerance", cl.tolerance);
    setValue("cl-max-iterations", cl.max_iterations);

    const ns = req.nullspace || {};
    if (ns.objective && isNum(ns.k0)) state.k0Defaults[ns.objective] = ns.k0;
    setValue("ns-k0", ns.k0);
    setValue("ns-objective", ns.objective);
    setValue("ns-gradient", ns.gradient);
    state.k0Edited = false;
    updateK0Hint();

    if (req.robot) $("robot-json").value = formatRobot(req.robot);
    $("robot-json-error").textContent = "";

    renderVertexTable();
    fitPolygonView();
    drawPolygonCanvas();
    resetCamera();
    requestRender();
  }

  /* Build the SolveRequest. Start from a copy of /defaults so fields this form does not know
   * about are passed through untouched; only parse-level problems are caught here, the server
   * validates the meaning (and its 422 is shown in the status area). */
  function buildRequest() {
    const errors = [];
    const num = (id, path) => {
      const e = $(id);
      const raw = e.value.trim();
      const v = Number(raw);
      if (raw === "" || !Number.isFinite(v)) {
        errors.push({ path, message: "must be a number" });
        return null;
      }
      return v;
    };
    const req = clone(state.defaults || FALLBACK_DEFAULTS);

    const robot = readRobot();
    if (!robot) errors.push({ path: "robot", message: $("robot-json-error").textContent });
    else req.robot = robot;

    const polygon = state.polygon.map((p, i) => {
      if (!Number.isFinite(p[0])) errors.push({ path: `task.polygon[${i}][0]`, message: "must be a number" });
      if (!Number.isFinite(p[1])) errors.push({ path: `task.polygon[${i}][1]`, message: "must be a number" });
      return [p[0], p[1]];
    });
    req.task = Object.assign(req.task || {}, {
      polygon,
      cut_z: num("cut-z", "task.cut_z"),
      approach_height: num("approach-height", "task.approach_height"),
      points_per_side: num("points-per-side", "task.points_per_side"),
      points_approach: num("points-approach", "task.points_approach"),
      dt: num("dt", "task.dt"),
      time_scaling: $("time-scaling").value,
    });
    req.methods = METHODS.filter((m) => $("method-" + m).checked);
    req.configuration = Object.assign(req.configuration || {}, {
      shoulder: $("cfg-shoulder").value,
      elbow: $("cfg-elbow").value,
      wrist: $("cfg-wrist").value,
    });
    req.closed_loop = Object.assign(req.closed_loop || {}, {
      gain: num("cl-gain", "closed_loop.gain"),
      refine: state.refineKind === "number" ? num("cl-refine", "closed_loop.refine") : $("cl-refine").checked,
      tolerance: num("cl-tolerance", "closed_loop.tolerance"),
      max_iterations: num("cl-max-iterations", "closed_loop.max_iterations"),
    });
    req.nullspace = Object.assign(req.nullspace || {}, {
      objective: $("ns-objective").value,
      k0: num("ns-k0", "nullspace.k0"),
      gradient: $("ns-gradient").value,
    });
    if (errors.length) {
      setStatus("Invalid input — nothing sent", "error", errors);
      markInvalid(errors);
      return null;
    }
    clearInvalid();
    return req;
  }

  function applyPreset(kind) {
    const d = state.defaults || FALLBACK_DEFAULTS;
    const robot = readRobot() || clone(d.robot);
    if (kind === "nozzle") {
      robot.tool = clone(NOZZLE_TOOL);
    } else {
      robot.tool = clone(isMat4(d.robot && d.robot.tool) ? d.robot.tool : IDENTITY);
    }
    $("robot-json").value = formatRobot(robot);
    $("robot-json-error").textContent = "";
    state.polygon = clone(d.task.polygon);
    setValue("cut-z", d.task.cut_z);
    setValue("approach-height", d.task.approach_height);
    // The presets show the default objective at work (with the nozzle it acts: about +40 %
    // mean manipulability over closed_loop), so they reset the null-space settings too.
    const ns = d.nullspace || {};
    setValue("ns-objective", ns.objective);
    setValue("ns-k0", ns.k0);
    setValue("ns-gradient", ns.gradient);
    state.k0Edited = false;
    updateK0Hint();
    renderVertexTable();
    fitPolygonView();
    drawPolygonCanvas();
    requestRender();
    setStatus(kind === "nozzle"
      ? "Preset: default rectangle with a 30 mm nozzle offset along x6 (robot.tool), default null-space settings — press Solve or Stream"
      : "Preset: default rectangle, default tool, default null-space settings — press Solve or Stream", "info");
  }

  /* k0 follows the objective (each has its own scale: 1e-5 for manipulability, 100 for
   * joint_limits) until the user types a k0 of their own. */
  function onObjectiveChange() {
    const objective = $("ns-objective").value;
    const d = state.k0Defaults[objective];
    if (isNum(d) && (!state.k0Edited || $("ns-k0").value.trim() === "")) {
      setValue("ns-k0", d);
      state.k0Edited = false;
    }
    updateK0Hint();
  }

  function updateK0Hint() {
    const objective = $("ns-objective").value;
    const d = state.k0Defaults[objective];
    $("ns-k0-hint").textContent = isNum(d)
      ? `Default k0 for ${objective}: ${fmt(d)}` + (state.k0Edited ? " (yours is kept when the objective changes)." : ".")
      : "";
  }

  /* ---------- polygon editor: the vertex table ---------- */

  function renderVertexTable() {
    const tbody = $("vertex-rows");
    tbody.replaceChildren();
    state.polygon.forEach((p, i) => {
      const mk = (axis, k) => {
        const id = `vertex-${i}-${axis}`;
        const input = el("input", {
          id, type: "number", step: "any", inputmode: "decimal", value: String(p[k]),
          oninput: (ev) => {
            const raw = ev.target.value.trim();
            state.polygon[i][k] = raw === "" ? NaN : Number(raw);
            drawPolygonCanvas();
            requestRender();
          },
          onchange: () => { fitPolygonView(); drawPolygonCanvas(); },
        });
        return el("td", null, [el("label", { for: id, class: "sr-only", text: `Vertex ${i + 1} ${axis} (mm)` }), input]);
      };
      const remove = el("button", {
        type: "button", text: "Remove", "aria-label": `Remove vertex ${i + 1}`,
        onclick: () => removeVertex(i),
      });
      tbody.append(el("tr", null, [el("th", { scope: "row", text: String(i + 1) }), mk("x", 0), mk("y", 1), el("td", null, [remove])]));
    });
    if (!state.polygon.length) {
      tbody.append(el("tr", null, [el("td", { colspan: "4", class: "hint", text: "No vertices: click the top view or press Add vertex." })]));
    }
  }

  function removeVertex(i) {
    state.polygon.splice(i, 1);
    renderVertexTable();
    drawPolygonCanvas();
    requestRender();
    // Keep keyboard users in place: focus the Remove button that took this row's spot.
    const buttons = $("vertex-rows").querySelectorAll("button");
    (buttons[Math.min(i, buttons.length - 1)] || $("add-vertex")).focus();
  }

  function addVertex(x, y, focusNew) {
    state.polygon.push([x, y]);
    renderVertexTable();
    drawPolygonCanvas();
    requestRender();
    if (focusNew) {
      const e = $(`vertex-${state.polygon.length - 1}-x`);
      if (e) e.focus();
    }
  }

  /* A new vertex from the button: continue the last edge (or start near the default task). */
  function addVertexFromButton() {
    const P = state.polygon;
    let x = 100, y = 0;
    if (P.length >= 2) {
      const a = P[P.length - 2], b = P[P.length - 1];
      x = Math.round(b[0] + (b[0] - a[0]) * 0.5); y = Math.round(b[1] + (b[1] - a[1]) * 0.5);
    } else if (P.length === 1) {
      x = P[0][0] + 50; y = P[0][1];
    }
    addVertex(x, y, true);
  }

  /* ---------- polygon editor: the top view ---------- */

  const polyView = { cx: 80, cy: 0, span: 300 };

  /* Fit the view to the polygon plus the base at the origin. Not refitted on canvas clicks,
   * so the point under the mouse does not jump while the user is clicking vertices in. */
  function fitPolygonView() {
    const pts = state.polygon.filter((p) => Number.isFinite(p[0]) && Number.isFinite(p[1])).concat([[0, 0]]);
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    pts.forEach(([x, y]) => { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); });
    polyView.cx = (x0 + x1) / 2;
    polyView.cy = (y0 + y1) / 2;
    polyView.span = Math.max(x1 - x0, y1 - y0, 100) * 1.35;
  }

  function polyTransform(w, h) {
    const s = Math.min(w, h) / polyView.span;
    return {
      s,
      toScreen: (x, y) => [w / 2 + (x - polyView.cx) * s, h / 2 - (y - polyView.cy) * s],
      toWorld: (sx, sy) => [polyView.cx + (sx - w / 2) / s, polyView.cy - (sy - h / 2) / s],
    };
  }

  function drawPolygonCanvas() {
    const c = prepareCanvas($("polygon-canvas"));
    if (!c) return;
    const { ctx, w, h } = c;
    const tr = polyTransform(w, h);
    ctx.clearRect(0, 0, w, h);
    ctx.fillStyle = "#fbfcfe";
    ctx.fillRect(0, 0, w, h);

    // Grid with labelled lines every `step` mm.
    const [wx0, wy1] = tr.toWorld(0, 0), [wx1, wy0] = tr.toWorld(w, h);
    const step = niceStep((wx1 - wx0) / 6);
    ctx.font = "10px system-ui, sans-serif";
    ctx.lineWidth = 1;
    for (let x = Math.ceil(wx0 / step) * step; x <= wx1; x += step) {
      const [sx] = tr.toScreen(x, 0);
      ctx.strokeStyle = Math.abs(x) < 1e-9 ? "#9fb0c6" : "#e4e9f0";
      ctx.beginPath(); ctx.moveTo(sx, 0); ctx.lineTo(sx, h); ctx.stroke();
      ctx.fillStyle = "#7a8798"; ctx.textAlign = "center"; ctx.textBaseline = "bottom";
      if (sx > 24) ctx.fillText(tickLabel(x, step), sx, h - 2);  // leave the corner to the y labels
    }
    for (let y = Math.ceil(wy0 / step) * step; y <= wy1; y += step) {
      const [, sy] = tr.toScreen(0, y);
      ctx.strokeStyle = Math.abs(y) < 1e-9 ? "#9fb0c6" : "#e4e9f0";
      ctx.beginPath(); ctx.moveTo(0, sy); ctx.lineTo(w, sy); ctx.stroke();
      ctx.fillStyle = "#7a8798"; ctx.textAlign = "left"; ctx.textBaseline = "middle";
      if (sy < h - 16 && sy > 8) ctx.fillText(tickLabel(y, step), 2, sy);
    }
    ctx.fillStyle = "#566273"; ctx.textAlign = "right"; ctx.textBaseline = "top";
    ctx.fillText("x, y in mm", w - 4, 4);

    // Reach of the arm (sum of link lengths), as a rough guide only.
    const robot = drawableRobot(readRobotQuiet());
    const reach = robotReach(robot);
    const [ox, oy] = tr.toScreen(0, 0);
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = "#b8c4d4";
    ctx.beginPath(); ctx.arc(ox, oy, reach * tr.s, 0, 2 * PI); ctx.stroke();
    ctx.setLineDash([]);

    // The robot base at the origin, with its x (red) and y (green) axes.
    drawArrow2d(ctx, ox, oy, ox + 28, oy, "#d62728");
    drawArrow2d(ctx, ox, oy, ox, oy - 28, "#2ca02c");
    ctx.fillStyle = "#34495e";
    ctx.beginPath(); ctx.arc(ox, oy, 7, 0, 2 * PI); ctx.fill();
    ctx.fillStyle = "#34495e"; ctx.textAlign = "left"; ctx.textBaseline = "top";
    ctx.fillText("base", ox + 8, oy + 4);

    // The polygon, closed, with numbered vertices; vertex 1 is where the cut starts.
    const P = state.polygon.filter((p) => Number.isFinite(p[0]) && Number.isFinite(p[1]));
    if (P.length) {
      ctx.beginPath();
      P.forEach(([x, y], i) => { const [sx, sy] = tr.toScreen(x, y); if (i) ctx.lineTo(sx, sy); else ctx.moveTo(sx, sy); });
      if (P.length > 2) ctx.closePath();
      ctx.fillStyle = "rgba(10, 88, 202, 0.12)";
      if (P.length > 2) ctx.fill();
      ctx.strokeStyle = "#0a58ca"; ctx.lineWidth = 2; ctx.stroke();
      P.forEach(([x, y], i) => {
        const [sx, sy] = tr.toScreen(x, y);
        ctx.fillStyle = i === 0 ? "#d62728" : "#0a58ca";
        ctx.beginPath(); ctx.arc(sx, sy, i === 0 ? 5 : 4, 0, 2 * PI); ctx.fill();
        ctx.fillStyle = "#17202c"; ctx.textAlign = "left"; ctx.textBaseline = "bottom";
        ctx.font = "11px system-ui, sans-serif";
        ctx.fillText(String(i + 1) + (i === 0 ? " start" : ""), sx + 5, sy - 3);
      });
    }
  }

  function readRobotQuiet() {
    try { return JSON.parse($("robot-json").value); } catch (e) { return null; }
  }

  function drawArrow2d(ctx, x0, y0, x1, y1, color) {
    ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
    const a = Math.atan2(y1 - y0, x1 - x0);
    ctx.beginPath();
    ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - 7 * Math.cos(a - 0.4), y1 - 7 * Math.sin(a - 0.4));
    ctx.lineTo(x1 - 7 * Math.cos(a + 0.4), y1 - 7 * Math.sin(a + 0.4));
    ctx.closePath(); ctx.fill();
  }

  function onPolygonClick(ev) {
    const canvas = $("polygon-canvas");
    const r = canvas.getBoundingClientRect();
    const tr = polyTransform(canvas.clientWidth, canvas.clientHeight);
    const [x, y] = tr.toWorld(ev.clientX - r.left, ev.clientY - r.top);
    addVertex(Math.round(x), Math.round(y), false);
    setStatus(`Vertex ${state.polygon.length} added at (${Math.round(x)}, ${Math.round(y)}) mm`, "info");
  }

  /* ======================================================================================
   * 5. Talking to the server
   * ==================================================================================== */

  /* The contract's absolute paths (GET /defaults, POST /solve, /ws/solve) on the page's own host. */
  const endpoint = (path) => new URL("/" + path, window.location.href);

  async function loadDefaults() {
    setStatus("Loading defaults…", "busy");
    try {
      const res = await fetch(endpoint("defaults"), { headers: { Accept: "application/json" } });
      const body = await readBody(res);
      if (!res.ok) {
        state.defaults = clone(FALLBACK_DEFAULTS);
        fillForm(state.defaults);
        showProblem(body, res.status, "GET /defaults failed (the form holds built-in defaults):");
        return;
      }
      state.defaults = body;
      fillForm(body);
      setStatus("Defaults loaded — ready", "info");
    } catch (e) {
      state.defaults = clone(FALLBACK_DEFAULTS);
      fillForm(state.defaults);
      setStatus(`GET /defaults failed (${e.message}); the form holds built-in defaults`, "error");
    }
  }

  /* JSON when possible, else the text wrapped as a problem so it still reaches the status area. */
  async function readBody(res) {
    const text = await res.text();
    try { return JSON.parse(text); } catch (e) {
      return { title: res.statusText || "Unexpected response", detail: text.slice(0, 300) };
    }
  }

  function setBusy(kind) {
    state.busy = kind;
    $("solve").disabled = Boolean(kind);
    $("stream").disabled = Boolean(kind);
    $("cancel").disabled = !kind;
  }

  async function solve() {
    if (state.busy) return;
    const req = buildRequest();
    if (!req) return;
    stopPlayback();
    setBusy("solve");
    setStatus("Solving…", "busy");
    const ctrl = new AbortController();
    state.abort = ctrl;
    const t0 = performance.now();
    try {
      const res = await fetch(endpoint("solve"), {
        method: "POST",
        headers: { "Content-Type": "application/json", Accept: "application/json, application/problem+json" },
        body: JSON.stringify(req),
        signal: ctrl.signal,
      });
      const body = await readBody(res);
      if (!res.ok) {
        showProblem(body, res.status, "POST /solve:");
        markStale("POST /solve failed");
        return;
      }
      setResponse(body, req);
      const ms = (performance.now() - t0).toFixed(0);
      const nWarn = Array.isArray(body.warnings) ? body.warnings.length : 0;
      const nMeth = methodOrder(body.results).length;
      setStatus(`${body.points} points, ${nMeth} method${nMeth === 1 ? "" : "s"}, ${nWarn} warning${nWarn === 1 ? "" : "s"}, ${ms} ms round trip — solved`, "ok");
    } catch (e) {
      if (e.name === "AbortError") setStatus("Solve cancelled", "info");
      else { setStatus(`POST /solve failed: ${e.message}`, "error"); markStale("POST /solve failed"); }
    } finally {
      state.abort = null;
      setBusy(null);
    }
  }

  function wsUrl() {
    const u = endpoint("ws/solve");
    u.protocol = window.location.protocol === "https:" ? "wss:" : "ws:";
    return u.toString();
  }

  function stream() {
    if (state.busy) return;
    const req = buildRequest();
    if (!req) return;
    const paceRaw = $("pace-ms").value.trim();
    const pace = Number(paceRaw);
    if (paceRaw === "" || !Number.isFinite(pace)) {
      const errors = [{ path: "pace_ms", message: "must be a number" }];
      setStatus("Invalid input — nothing sent", "error", errors);
      markInvalid(errors);
      return;
    }
    req.pace_ms = pace;
    stopPlayback();
    setBusy("stream");
    state.lastStepCount = 0;
    $("step-count").textContent = "0";

    // `phase` tells the close handler whether a close was expected.
    const session = { phase: "connecting" };
    let ws;
    try {
      ws = new WebSocket(wsUrl());
    } catch (e) {
      setStatus(`WebSocket failed: ${e.message}`, "error");
      setBusy(null);
      return;
    }
    state.ws = ws;
    state.wsSession = session;
    setStatus("Connecting to /ws/solve…", "busy");

    ws.onopen = () => {
      session.phase = "sent";
      ws.send(JSON.stringify(req));
      setStatus("Request sent, waiting for the server…", "busy");
    };
    ws.onmessage = (ev) => {
      if (state.wsSession !== session) return;                // an older stream
      let msg;
      try { msg = JSON.parse(ev.data); } catch (e) {
        setStatus(`Stream: unreadable message from the server (${e.message})`, "error");
        return;
      }
      onStreamMessage(msg, req, session);
    };
    // No onerror handler: browsers give no detail there; the close event that follows carries
    // the code, and onclose reports it.
    ws.onclose = (ev) => {
      if (state.wsSession !== session) return;                // a newer stream owns the page
      state.ws = null;
      state.wsSession = null;
      setBusy(null);
      if (session.phase === "done") return;                  // status already says "… done"
      if (session.phase === "error") {                       // keep the server's error visible
        const s = $("status");
        if (!/closed/.test(s.textContent)) s.textContent += ` (socket closed ${ev.code})`;
        return;
      }
      const why = ev.reason ? `, reason "${ev.reason}"` : "";
      const where = session.phase === "connecting" ? " before it opened" : " before the stream was done";
      setStatus(`Stream: connection closed unexpectedly${where} (code ${ev.code}${why})`, "error");
      endLive("interrupted", "the stream was interrupted");
    };
  }

  function onStreamMessage(msg, req, session) {
    switch (msg.type) {
      case "started": {
        session.phase = "started";
        startLive(msg, req);
        setStatus(`Streaming ${msg.points} points…`, "busy");
        break;
      }
      case "step": {
        if (session.phase === "result") break;   // steps after the result would only reset it
        if (!state.live) startLive({ points: 0, methods: ["nullspace"], trajectory: null }, req);
        applyStep(msg);
        state.lastStepCount += 1;
        $("step-count").textContent = String(state.lastStepCount);
        if (state.lastStepCount % 10 === 0 || state.lastStepCount === state.response.points) {
          setStatus(`Streaming: step ${msg.index + 1} of ${state.response.points}…`, "busy");
        }
        break;
      }
      case "result": {
        session.phase = "result";
        const body = Object.assign({}, msg);
        delete body.type;
        // The closed-loop baseline arrives with the steps even when closed_loop itself was not
        // requested (and so is not in the result): keep it for the manipulability plot.
        const b = state.live && state.live.manipulability_baseline;
        state.streamBaseline = b && b.some(isNum) ? b.slice() : null;
        state.live = null;
        setResponse(body, req, true);
        setStatus(`Result received (${body.points} points), waiting for done…`, "busy");
        break;
      }
      case "done": {
        session.phase = "done";
        const n = state.response ? state.response.points : "?";
        setStatus(`Stream finished: ${state.lastStepCount} step messages, ${n} points — done`, "ok");
        break;
      }
      case "error": {
        session.phase = "error";
        showProblem(msg, msg.status, "Stream:");
        endLive("failed", "the stream failed");
        break;
      }
      default:
        // Unknown message types are not fatal; the contract allows the server to add some.
        break;
    }
  }

  /* Cancel closes the socket (the server then stops computing) and frees the page at once,
   * without waiting for the closing handshake; late messages of that stream are ignored. */
  function cancel() {
    if (state.ws) {
      const ws = state.ws;
      state.ws = null;
      state.wsSession = null;
      ws.onmessage = null;
      ws.onclose = null;
      ws.close(1000, "cancelled by the user");
      if (state.response && state.response.live === true) state.response.live = "cancelled";
      renderTable();
      renderWarnings();
      setBusy(null);
      setStatus(`Stream cancelled after ${state.lastStepCount} steps`, "info");
    }
    if (state.abort) state.abort.abort();
  }

  /* A stream that ends without its result: the skeleton stays (its steps are real) but says
   * so; a stream that failed before it started leaves the previous result, marked stale. */
  function endLive(kind, why) {
    if (state.response && state.response.live === true) {
      state.response.live = kind;
      renderTable();
      renderNullspace();
      renderWarnings();
      requestRender();
    } else {
      markStale(why);
    }
  }

  /* The result on screen is not the answer to the form any more (the last request failed). */
  function markStale(why) {
    if (!state.response || state.response.live) return;
    state.stale = why;
    requestRender();
  }

  /* ---------- live data: a response skeleton filled step by step ---------- */

  function startLive(msg, req) {
    const n = Number(msg.points) || (msg.trajectory && msg.trajectory.time ? msg.trajectory.time.length : 0);
    const arr = () => new Array(n).fill(null);
    const live = {
      joints: arr(), position_error: arr(), orientation_error: arr(), manipulability: arr(),
      manipulability_baseline: arr(), projected_gradient_norm: arr(),
    };
    state.live = live;
    const results = {};
    if (!Array.isArray(msg.methods) || msg.methods.includes("nullspace")) {
      results.nullspace = {
        joints: live.joints,
        per_step: {
          position_error: live.position_error,
          orientation_error: live.orientation_error,
          manipulability: live.manipulability,
          singularity: null,
          projected_gradient_norm: live.projected_gradient_norm,
        },
      };
    }
    state.response = { points: n, trajectory: msg.trajectory || { time: [], positions: [] }, warnings: [], results, live: true };
    state.stale = "";
    state.streamBaseline = null;
    state.follow = true;
    state.solved = { robot: req.robot, task: req.task, singularity_thresholds: req.singularity_thresholds };
    state.index = 0;
    updateMethodSelect();
    if (results.nullspace) selectMethod("nullspace");
    updateTimeline();
    renderTable();
    renderNullspace();
    renderWarnings();
    requestRender();
  }

  function applyStep(msg) {
    const L = state.live;
    const i = msg.index;
    if (!Number.isInteger(i) || i < 0) return;
    if (i >= L.joints.length) {             // more steps than announced: grow rather than drop
      for (const k of Object.keys(L)) while (L[k].length <= i) L[k].push(null);
      state.response.points = L.joints.length;
      updateTimeline();
    }
    L.joints[i] = msg.joints;
    L.position_error[i] = msg.position_error;
    L.orientation_error[i] = msg.orientation_error;
    L.manipulability[i] = msg.manipulability;
    L.manipulability_baseline[i] = msg.manipulability_baseline;
    L.projected_gradient_norm[i] = msg.projected_gradient_norm;
    if (state.follow) {                      // follow the stream, unless the user took the timeline
      state.index = i;
      $("timeline").value = String(i);
    }
    requestRender();
  }

  function setResponse(body, req, fromStream) {
    state.response = body;
    state.stale = "";
    if (!fromStream) state.streamBaseline = null;
    state.solved = { robot: req.robot, task: req.task, singularity_thresholds: req.singularity_thresholds };
    if (!fromStream) state.live = null;
    state.index = Math.min(state.index, Math.max(0, (body.points || 1) - 1));
    if (!fromStream) state.index = 0;
    updateMethodSelect();
    updateTimeline();
    renderTable();
    renderNullspace();
    renderWarnings();
    requestRender();
  }

  /* ======================================================================================
   * 6. The 3D arm view
   * ==================================================================================== */

  /* Orbit camera around a target: azimuth/elevation in rad, distance in mm. z is up. */
  function defaultCamera() {
    const robot = drawableRobot(readRobotQuiet()) || FALLBACK_DEFAULTS.robot;
    const reach = robotReach(robot);
    const P = state.polygon.filter((p) => Number.isFinite(p[0]) && Number.isFinite(p[1]));
    let cx = 0, cy = 0;
    P.forEach((p) => { cx += p[0]; cy += p[1]; });
    if (P.length) { cx /= P.length; cy /= P.length; }
    const cutZ = Number($("cut-z").value) || 0;
    return {
      az: -2.2, el: 0.5, dist: reach * 2.1,
      target: [cx * 0.45, cy * 0.45, cutZ * 0.5 + reach * 0.1],
      perspective: $("perspective").checked,
    };
  }

  function resetCamera() {
    state.camera = defaultCamera();
    requestRender();
  }

  function makeProjector(cam, w, h) {
    const ce = Math.cos(cam.el), se = Math.sin(cam.el);
    const eye = V.add(cam.target, [cam.dist * ce * Math.cos(cam.az), cam.dist * ce * Math.sin(cam.az), cam.dist * se]);
    const fwd = V.unit(V.sub(cam.target, eye));
    const right = V.unit(V.cross(fwd, [0, 0, 1]));
    const up = V.cross(right, fwd);
    const focal = Math.min(w, h) * 1.25;
    /* Returns [sx, sy, depth] or null for points behind the camera. Orthographic uses the
     * perspective scale at the target distance, so toggling keeps the size about the same. */
    return (p) => {
      const v = V.sub(p, eye);
      const z = V.dot(v, fwd);
      let s;
      if (cam.perspective) {
        if (z < 1) return null;
        s = focal / z;
      } else {
        s = focal / cam.dist;
      }
      return [w / 2 + V.dot(v, right) * s, h / 2 - V.dot(v, up) * s, z];
    };
  }

  function line3d(ctx, proj, a, b, color, width, dash) {
    const pa = proj(a), pb = proj(b);
    if (!pa || !pb) return;
    ctx.strokeStyle = color;
    ctx.lineWidth = width || 1;
    ctx.setLineDash(dash || []);
    ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke();
    ctx.setLineDash([]);
  }

  function polyline3d(ctx, proj, pts, color, width, closed) {
    ctx.strokeStyle = color;
    ctx.lineWidth = width || 1;
    ctx.beginPath();
    let pen = false;
    pts.forEach((p) => {
      const q = p && proj(p);
      if (!q) { pen = false; return; }
      if (pen) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]);
      pen = true;
    });
    if (closed && pen) ctx.closePath();
    ctx.stroke();
  }

  function dot3d(ctx, proj, p, r, fill, stroke) {
    const q = proj(p);
    if (!q) return;
    ctx.beginPath(); ctx.arc(q[0], q[1], r, 0, 2 * PI);
    ctx.fillStyle = fill; ctx.fill();
    if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1.5; ctx.stroke(); }
  }

  function label3d(ctx, proj, p, text, color, dx, dy) {
    const q = proj(p);
    if (!q) return;
    ctx.fillStyle = color;
    ctx.fillText(text, q[0] + (dx || 0), q[1] + (dy || 0));
  }

  function axes3d(ctx, proj, T, len, width, labels) {
    const o = mat4Origin(T);
    const cols = ["#d62728", "#2ca02c", "#1f5fbf"];
    ["x", "y", "z"].forEach((name, c) => {
      const tip = V.add(o, V.scale(mat4Axis(T, c), len));
      line3d(ctx, proj, o, tip, cols[c], width);
      if (labels) label3d(ctx, proj, tip, labels + name, cols[c], 3, 3);
    });
  }

  /* Joints of the selected method at the current point, or null when there is nothing there
   * (no result yet, a point not streamed yet, or a point the method could not solve). */
  function currentJoints() {
    const r = state.response && state.response.results && state.response.results[state.method];
    const q = r && Array.isArray(r.joints) ? r.joints[state.index] : null;
    return Array.isArray(q) && q.every(isNum) ? q : null;
  }

  function drawArmView() {
    const c = prepareCanvas($("arm-view"));
    if (!c) return;
    const { ctx, w, h } = c;
    if (!state.camera) state.camera = defaultCamera();
    state.camera.perspective = $("perspective").checked;
    const proj = makeProjector(state.camera, w, h);

    ctx.clearRect(0, 0, w, h);
    const g = ctx.createLinearGradient(0, 0, 0, h);
    g.addColorStop(0, "#fbfcfe"); g.addColorStop(1, "#e8edf4");
    ctx.fillStyle = g; ctx.fillRect(0, 0, w, h);
    ctx.font = "11px system-ui, sans-serif";
    ctx.textBaseline = "top"; ctx.textAlign = "left";

    // What to draw: the solved request when there is a result, else what the form holds.
    const solved = state.response && state.solved;
    const robot = drawableRobot(solved ? solved.robot : readRobotQuiet());
    const task = solved ? solved.task : { polygon: state.polygon, cut_z: Number($("cut-z").value) };
    const cutZ = isNum(task.cut_z) ? task.cut_z : 0;
    const reach = robotReach(robot);

    // Ground grid on the cutting plane.
    const step = niceStep(reach / 6);
    const ext = Math.ceil(reach * 0.8 / step) * step;
    for (let v = -ext; v <= ext + 1e-9; v += step) {
      const major = Math.abs(v) < 1e-9;
      line3d(ctx, proj, [v, -ext, cutZ], [v, ext, cutZ], major ? "#aab6c6" : "#d6dde7", 1);
      line3d(ctx, proj, [-ext, v, cutZ], [ext, v, cutZ], major ? "#aab6c6" : "#d6dde7", 1);
    }

    // The polygon on the cutting plane.
    const P = (task.polygon || []).filter((p) => Array.isArray(p) && isNum(p[0]) && isNum(p[1]));
    if (P.length > 1) {
      const pts = P.map((p) => proj([p[0], p[1], cutZ]));
      if (pts.every(Boolean)) {
        ctx.beginPath();
        pts.forEach((q, i) => (i ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1])));
        ctx.closePath();
        ctx.fillStyle = "rgba(10, 88, 202, 0.10)"; ctx.fill();
        ctx.strokeStyle = "rgba(10, 88, 202, 0.55)"; ctx.lineWidth = 1.5; ctx.stroke();
      }
    }

    // Pedestal from the plane up to the base, and the base axes.
    const base = robot && isMat4(robot.base) ? robot.base : IDENTITY;
    const baseO = mat4Origin(base);
    line3d(ctx, proj, [baseO[0], baseO[1], cutZ], baseO, "#8d99a8", 6);
    axes3d(ctx, proj, base, reach * 0.22, 2.5, "");

    // The planned tool path (all of it faint, the part already cut strong).
    const traj = state.response && state.response.trajectory;
    const path = traj && Array.isArray(traj.positions) ? traj.positions : [];
    if (path.length) {
      polyline3d(ctx, proj, path, "rgba(120, 130, 145, 0.7)", 1);
      polyline3d(ctx, proj, path.slice(0, state.index + 1), "#e8710a", 2.5);
      const target = path[state.index];
      if (Array.isArray(target)) dot3d(ctx, proj, target, 3.5, "#fff", "#e8710a");
    }

    // The arm.
    const hud = [];
    let q = currentJoints();
    const npts = state.response ? state.response.points : 0;
    let caption = state.method ? `${state.method}, point ${state.index} of 0–${Math.max(0, npts - 1)}` : "";
    if (state.stale && caption) caption += ` — previous result (${state.stale})`;
    if (!q && !state.response) { q = robot ? robot.dh.map(() => 0) : null; caption = "home pose, q = 0 (no result yet)"; }
    if (robot && q) {
      drawArm(ctx, proj, robot, q, cutZ, reach);
    } else if (state.response) {
      hud.push("no joint values for this point" + (state.method ? ` (${state.method})` : ""));
    }
    if (caption) hud.unshift(caption);
    hud.push(`grid on the cutting plane z = ${fmt(cutZ)} mm, ${fmt(step)} mm squares`);
    hud.push("drag: orbit · wheel/pinch or +/−: zoom · arrows: orbit");
    ctx.textAlign = "left"; ctx.textBaseline = "top";
    hud.forEach((t, i) => {
      ctx.font = i === 0 ? "600 12px system-ui, sans-serif" : "11px system-ui, sans-serif";
      ctx.fillStyle = i === 0 ? (state.stale ? "#b00020" : "#17202c") : "#566273";
      ctx.fillText(t, 8, 8 + i * 15);
    });
  }

  function drawArm(ctx, proj, robot, q, cutZ, reach) {
    const { frames, tool } = forwardKinematics(robot, q);
    const origins = frames.map(mat4Origin);
    const n = robot.dh.length;

    // Links: origins of consecutive frames (coincident ones collapse to nothing).
    for (let i = 0; i < n; i++) {
      if (V.dist(origins[i], origins[i + 1]) < 1e-6) continue;
      line3d(ctx, proj, origins[i], origins[i + 1], "#34495e", 7);
      line3d(ctx, proj, origins[i], origins[i + 1], "#7f95ad", 3);
    }
    // The nozzle: flange to tool point (e.g. the 30 mm offset).
    const toolO = mat4Origin(tool);
    if (V.dist(origins[n], toolO) > 1e-6) line3d(ctx, proj, origins[n], toolO, "#7a4b00", 4);

    // The laser beam: along the tool z axis, down to the cutting plane.
    const beamDir = V.unit(mat4Axis(tool, 2));
    let beamEnd = null;
    if (beamDir[2] < -1e-9) {
      const t = (cutZ - toolO[2]) / beamDir[2];
      if (t >= -1e-6) beamEnd = V.add(toolO, V.scale(beamDir, t));
    }
    const beamDrawn = beamEnd || V.add(toolO, V.scale(beamDir, reach * 0.25));
    line3d(ctx, proj, toolO, beamDrawn, "rgba(255, 40, 40, 0.35)", 6);
    line3d(ctx, proj, toolO, beamDrawn, "#ff1a1a", 2, beamEnd ? null : [5, 4]);
    if (beamEnd) {
      const s = proj(beamEnd);
      if (s) {
        const glow = ctx.createRadialGradient(s[0], s[1], 0, s[0], s[1], 10);
        glow.addColorStop(0, "rgba(255,60,40,0.95)"); glow.addColorStop(1, "rgba(255,60,40,0)");
        ctx.fillStyle = glow; ctx.beginPath(); ctx.arc(s[0], s[1], 10, 0, 2 * PI); ctx.fill();
      }
    }

    // Joints: joint i turns about z_{i-1}, at the origin of frame i-1.
    for (let i = 0; i < n; i++) {
      const o = origins[i];
      const z = V.scale(mat4Axis(frames[i], 2), reach * 0.035);
      line3d(ctx, proj, V.sub(o, z), V.add(o, z), "#1f5fbf", 3);
      dot3d(ctx, proj, o, 5, "#f4c542", "#6b5200");
    }
    // Wrist centre: where the last three axes meet; for standard DH with a_n = 0 it is the
    // origin of frame n-1 (here frames 4 and 5 coincide there).
    if (n >= 4) {
      const wc = origins[n - 1];
      dot3d(ctx, proj, wc, 7, "rgba(142, 68, 173, 0.25)", "#8e44ad");
      ctx.font = "11px system-ui, sans-serif";
      label3d(ctx, proj, wc, "wrist centre", "#6c3483", 9, -6);
    }
    dot3d(ctx, proj, origins[n], 4, "#34495e");
    // Tool frame.
    axes3d(ctx, proj, tool, reach * 0.12, 2, "");
    dot3d(ctx, proj, toolO, 4, "#ff1a1a", "#7a0000");
    label3d(ctx, proj, toolO, "tool", "#7a0000", 7, 2);
  }

  /* ---------- camera interaction: pointer drag, pinch, wheel, keyboard ---------- */

  function setupCameraControls() {
    const canvas = $("arm-view");
    const pointers = new Map();
    let pinchStart = null;

    canvas.addEventListener("pointerdown", (ev) => {
      canvas.setPointerCapture(ev.pointerId);
      pointers.set(ev.pointerId, [ev.clientX, ev.clientY]);
      if (pointers.size === 2) {
        const [a, b] = [...pointers.values()];
        pinchStart = { d: Math.hypot(a[0] - b[0], a[1] - b[1]), dist: state.camera.dist };
      }
    });
    canvas.addEventListener("pointermove", (ev) => {
      if (!pointers.has(ev.pointerId)) return;
      const prev = pointers.get(ev.pointerId);
      pointers.set(ev.pointerId, [ev.clientX, ev.clientY]);
      if (pointers.size === 1) {
        orbit(-(ev.clientX - prev[0]) * 0.01, (ev.clientY - prev[1]) * 0.01);
      } else if (pointers.size === 2 && pinchStart) {
        const [a, b] = [...pointers.values()];
        const d = Math.hypot(a[0] - b[0], a[1] - b[1]);
        if (d > 0) { state.camera.dist = clampDist(pinchStart.dist * pinchStart.d / d); requestRender(); }
      }
    });
    const up = (ev) => { pointers.delete(ev.pointerId); if (pointers.size < 2) pinchStart = null; };
    canvas.addEventListener("pointerup", up);
    canvas.addEventListener("pointercancel", up);
    canvas.addEventListener("wheel", (ev) => {
      ev.preventDefault();
      zoom(Math.exp(ev.deltaY * (ev.deltaMode === 1 ? 0.05 : 0.0015)));
    }, { passive: false });
    canvas.addEventListener("keydown", (ev) => {
      let handled = true;
      switch (ev.key) {
        case "ArrowLeft": orbit(0.1, 0); break;
        case "ArrowRight": orbit(-0.1, 0); break;
        case "ArrowUp": orbit(0, 0.08); break;
        case "ArrowDown": orbit(0, -0.08); break;
        case "+": case "=": case "Add": zoom(1 / 1.15); break;
        case "-": case "_": case "Subtract": zoom(1.15); break;
        case "0": case "Home": resetCamera(); break;
        case " ": togglePlay(); break;
        default: handled = false;
      }
      if (handled) ev.preventDefault();  // keep the page from scrolling
    });
  }

  const clampDist = (d) => {
    const reach = robotReach(drawableRobot(readRobotQuiet()));
    return Math.min(Math.max(d, reach * 0.4), reach * 20);
  };
  function orbit(dAz, dEl) {
    const cam = state.camera;
    cam.az += dAz;
    cam.el = Math.min(Math.max(cam.el + dEl, -1.45), 1.45);  // stay off the poles (up vector)
    requestRender();
  }
  function zoom(f) {
    state.camera.dist = clampDist(state.camera.dist * f);
    requestRender();
  }

  /* ======================================================================================
   * 7. Plots
   * ==================================================================================== */

  function niceStep(raw) {
    if (!(raw > 0) || !Number.isFinite(raw)) return 1;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const f = raw / mag;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
  }

  function tickLabel(v, step) {
    if (Math.abs(v) < step * 1e-9) return "0";
    const a = Math.abs(v);
    if (a >= 1e5 || a < 1e-3) return v.toExponential(1).replace("e+", "e");
    const decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return v.toFixed(Math.min(decimals, 6));
  }

  function decadeLabel(k) {
    if (k === 0) return "1";
    if (k === 1) return "10";
    return "1e" + k;
  }

  /* Y axis plan for a set of series: range, ticks and the value transform.
   * On a log scale values < LOG_FLOOR (exact zeros included) are clamped to it. */
  function planYAxis(cfg, ph) {
    const tf = cfg.log ? (v) => Math.log10(Math.max(v, LOG_FLOOR)) : (v) => v;
    let lo = Infinity, hi = -Infinity, clamped = false;
    const extra = (cfg.hlines || []).map((l) => l.value).filter(isNum);
    cfg.series.concat([{ values: extra }]).forEach((s) => (s.values || []).forEach((v) => {
      if (!isNum(v)) return;
      if (cfg.log && v < LOG_FLOOR) clamped = true;
      const t = tf(v);
      if (t < lo) lo = t;
      if (t > hi) hi = t;
    }));
    const ticks = [];
    if (lo > hi) { lo = cfg.log ? -3 : 0; hi = cfg.log ? 0 : 1; }
    if (cfg.log) {
      lo = Math.floor(lo); hi = Math.ceil(hi);
      if (hi === lo) hi = lo + 1;
      const stride = Math.max(1, Math.ceil((hi - lo) / Math.max(1, Math.floor(ph / 22))));
      for (let k = lo; k <= hi; k += stride) ticks.push({ v: k, label: decadeLabel(k) });
      if (clamped && ticks.length && ticks[0].v === Math.log10(LOG_FLOOR)) ticks[0].label = "≤" + ticks[0].label;
    } else {
      if (hi === lo) { const pad = Math.abs(hi) > 0 ? Math.abs(hi) * 0.1 : 1; lo -= pad; hi += pad; }
      const step = niceStep((hi - lo) / Math.max(1, Math.floor(ph / 40)));
      lo = Math.floor(lo / step + 1e-9) * step;
      hi = Math.ceil(hi / step - 1e-9) * step;
      for (let v = lo; v <= hi + step * 1e-6; v += step) ticks.push({ v, label: tickLabel(v, step) });
    }
    return { tf, lo, hi, ticks };
  }

  /* Lay out the legend in rows across `width`; returns the items and the number of rows. */
  function layoutLegend(ctx, series, width) {
    const items = [];
    let lx = 0, rows = 1;
    series.forEach((s) => {
      const iw = ctx.measureText(s.label).width + 30;
      if (lx + iw > width && lx > 0) { rows++; lx = 0; }
      items.push({ s, x: lx, row: rows - 1 });
      lx += iw;
    });
    return { items, rows: series.length ? rows : 0 };
  }

  /* One plot (axes, ticks, grid, series, cursor, legend) inside rectangle R of a canvas.
   * cfg: {series:[{label, color, values, dash}], n, log, xLabel, yLabel, cursor, empty,
   *       showX (default true), left (fixed left margin, to align stacked plots)}.
   * null/NaN values leave gaps in the lines. */
  function drawPlotArea(ctx, R, cfg) {
    ctx.font = "11px system-ui, sans-serif";
    const showX = cfg.showX !== false;
    const legend = layoutLegend(ctx, cfg.series, R.w - 16);
    const top = 6 + legend.rows * 15 + (legend.rows ? 6 : 2);
    const bottom = showX ? 34 : 6;
    const ph = R.h - top - bottom;
    if (ph < 16 || R.w < 80) return;
    const axis = planYAxis(cfg, ph);
    const labelW = Math.max(0, ...axis.ticks.map((t) => ctx.measureText(t.label).width));
    const left = cfg.left || Math.max(44, Math.ceil(labelW) + 26);
    const m = { l: R.x + left, t: R.y + top };
    const n = Math.max(cfg.n || 0, ...cfg.series.map((s) => (s.values || []).length));
    const xMax = Math.max(n - 1, 1);
    // Room on the right for half of the widest x label (5-digit point indices).
    const pw = R.w - left - Math.max(12, Math.ceil(ctx.measureText(String(Math.round(xMax))).width / 2) + 4);
    if (pw < 30) return;
    const X = (i) => m.l + (i / xMax) * pw;
    const Y = (t) => m.t + ph - ((t - axis.lo) / (axis.hi - axis.lo)) * ph;

    // Grid, ticks, labels.
    ctx.strokeStyle = "#e9edf2"; ctx.lineWidth = 1;
    ctx.fillStyle = "#3c4654"; ctx.textAlign = "right"; ctx.textBaseline = "middle";
    axis.ticks.forEach((t) => {
      const y = Y(t.v);
      ctx.beginPath(); ctx.moveTo(m.l, y); ctx.lineTo(m.l + pw, y); ctx.stroke();
      ctx.fillText(t.label, m.l - 5, y);
    });
    const xStep = Math.max(1, niceStep(xMax / Math.max(2, Math.floor(pw / 60))));
    ctx.textAlign = "center"; ctx.textBaseline = "top";
    for (let i = 0; i <= xMax + 1e-9; i += xStep) {
      const x = X(i);
      ctx.beginPath(); ctx.moveTo(x, m.t); ctx.lineTo(x, m.t + ph); ctx.stroke();
      if (showX) ctx.fillText(String(Math.round(i)), x, m.t + ph + 4);
    }
    ctx.strokeStyle = "#7d8896";
    ctx.strokeRect(m.l + 0.5, m.t + 0.5, pw, ph);

    // Axis titles.
    ctx.fillStyle = "#566273";
    if (showX) ctx.fillText(cfg.xLabel || "point index", m.l + pw / 2, R.y + R.h - 14);
    if (cfg.yLabel) {
      ctx.save();
      ctx.translate(R.x + 10, m.t + ph / 2); ctx.rotate(-PI / 2);
      ctx.textAlign = "center"; ctx.textBaseline = "middle";
      ctx.fillText(cfg.yLabel, 0, 0);
      ctx.restore();
    }

    // Series, clipped to the plot area.
    ctx.save();
    ctx.beginPath(); ctx.rect(m.l, m.t, pw, ph); ctx.clip();
    let any = false;
    cfg.series.forEach((s) => {
      ctx.strokeStyle = s.color; ctx.lineWidth = s.width || 1.6;
      ctx.setLineDash(s.dash || []);
      ctx.beginPath();
      let pen = false, lastX = 0, lastY = 0, segLen = 0;
      const lone = [];
      (s.values || []).forEach((v, i) => {
        if (!isNum(v)) { if (pen && segLen === 0) lone.push([lastX, lastY]); pen = false; return; }
        any = true;
        const x = X(i), y = Y(axis.tf(v));
        if (pen) { ctx.lineTo(x, y); segLen++; } else { ctx.moveTo(x, y); segLen = 0; }
        pen = true; lastX = x; lastY = y;
      });
      ctx.stroke();
      if (pen && segLen === 0) lone.push([lastX, lastY]);  // a lone point still shows
      lone.forEach(([x, y]) => dotAt(ctx, x, y, s.color));
    });
    ctx.setLineDash([]);
    (cfg.hlines || []).forEach((l) => {
      if (!isNum(l.value)) return;
      const y = Y(axis.tf(l.value));
      ctx.strokeStyle = l.color || "#b00020"; ctx.lineWidth = 1; ctx.setLineDash([2, 3]);
      ctx.beginPath(); ctx.moveTo(m.l, y); ctx.lineTo(m.l + pw, y); ctx.stroke();
      ctx.setLineDash([]);
      if (l.label) {
        const above = y - 13 >= m.t;
        ctx.fillStyle = l.color || "#b00020"; ctx.textAlign = "right"; ctx.textBaseline = above ? "bottom" : "top";
        ctx.fillText(l.label, m.l + pw - 3, above ? y - 1 : y + 2);
      }
    });
    if (isNum(cfg.cursor) && n > 0) {
      ctx.strokeStyle = "rgba(23, 32, 44, 0.45)"; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(X(cfg.cursor), m.t); ctx.lineTo(X(cfg.cursor), m.t + ph); ctx.stroke();
    }
    ctx.restore();

    if (!any) {
      ctx.fillStyle = "#6b7788"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
      ctx.font = "12px system-ui, sans-serif";
      // Word-wrap the message to the plot width.
      const lines = [];
      (cfg.empty || "no data yet").split(" ").forEach((word) => {
        const last = lines.length ? lines[lines.length - 1] : null;
        if (last !== null && ctx.measureText(last + " " + word).width <= pw - 16) lines[lines.length - 1] = last + " " + word;
        else lines.push(word);
      });
      lines.forEach((line, i) => ctx.fillText(line, m.l + pw / 2, m.t + ph / 2 + (i - (lines.length - 1) / 2) * 15));
    }

    // Legend, above the plot area.
    ctx.font = "11px system-ui, sans-serif";
    ctx.textAlign = "left"; ctx.textBaseline = "middle";
    legend.items.forEach(({ s, x, row }) => {
      const y = R.y + 6 + row * 15 + 6, x0 = R.x + 8 + x;
      ctx.strokeStyle = s.color; ctx.lineWidth = 2.5; ctx.setLineDash(s.dash || []);
      ctx.beginPath(); ctx.moveTo(x0, y); ctx.lineTo(x0 + 20, y); ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = "#17202c";
      ctx.fillText(s.label, x0 + 24, y);
    });
  }

  function clearPlotCanvas(canvas) {
    const c = prepareCanvas(canvas);
    if (!c) return null;
    c.ctx.clearRect(0, 0, c.w, c.h);
    c.ctx.fillStyle = "#fff"; c.ctx.fillRect(0, 0, c.w, c.h);
    return c;
  }

  function drawLinePlot(canvas, cfg) {
    const c = clearPlotCanvas(canvas);
    if (c) drawPlotArea(c.ctx, { x: 0, y: 0, w: c.w, h: c.h }, cfg);
  }

  /* Several plots stacked over one shared x axis: for measures with different units and
   * ranges (the singularity measures), which would flatten each other on one y axis. */
  function drawStackedPlot(canvas, bands, common) {
    const c = clearPlotCanvas(canvas);
    if (!c) return;
    if (!bands.length) { drawPlotArea(c.ctx, { x: 0, y: 0, w: c.w, h: c.h }, Object.assign({ series: [] }, common)); return; }
    c.ctx.font = "11px system-ui, sans-serif";
    // One left margin for all bands so their x axes line up.
    let labelW = 0;
    bands.forEach((b) => planYAxis(b, 40).ticks.forEach((t) => { labelW = Math.max(labelW, c.ctx.measureText(t.label).width); }));
    const left = Math.max(44, Math.ceil(labelW) + 26);
    const xBand = 28;                                // the last band also holds the x axis
    const bh = (c.h - xBand) / bands.length;
    bands.forEach((b, i) => {
      const last = i === bands.length - 1;
      drawPlotArea(c.ctx, { x: 0, y: i * bh, w: c.w, h: bh + (last ? xBand : 0) },
        Object.assign({}, common, b, { showX: last, left }));
    });
  }

  function dotAt(ctx, x, y, color) {
    ctx.save(); ctx.fillStyle = color; ctx.beginPath(); ctx.arc(x, y, 1.8, 0, 2 * PI); ctx.fill(); ctx.restore();
  }

  function perStep(method, field) {
    const r = state.response && state.response.results && state.response.results[method];
    return r && r.per_step ? r.per_step[field] : null;
  }

  /* What an empty plot says. */
  function emptyText(resp, normal) {
    if (!resp) return "no result yet";
    if (resp.live === true) return "waiting for the stream…";
    if (resp.live) return liveText(resp.live, normal);
    return normal;
  }

  /* Same values to relative 1e-9 (the inactive objective leaves the baseline untouched). */
  function sameSeries(a, b) {
    if (!Array.isArray(a) || !Array.isArray(b) || a.length !== b.length || !a.some(isNum)) return false;
    return a.every((v, i) => (isNum(v) && isNum(b[i]) ? Math.abs(v - b[i]) <= 1e-9 * Math.max(Math.abs(v), Math.abs(b[i])) : !isNum(v) && !isNum(b[i])));
  }

  function drawPlots() {
    const resp = state.response;
    const n = resp ? resp.points : 0;
    const results = resp ? resp.results || {} : {};
    const methods = methodOrder(results);
    const cursor = resp ? state.index : null;

    // Manipulability: with (nullspace) and without (closed_loop) the null-space term. While a
    // stream runs, the step messages carry the baseline themselves.
    const mSeries = [];
    const nsM = perStep("nullspace", "manipulability");
    if (nsM) mSeries.push({ label: "nullspace (optimised)", color: METHOD_COLORS.nullspace, values: nsM });
    if (state.live && state.live.manipulability_baseline.some(isNum)) {
      mSeries.push({ label: "closed_loop baseline (streamed)", color: METHOD_COLORS.closed_loop, values: state.live.manipulability_baseline, dash: [5, 3] });
    } else if (perStep("closed_loop", "manipulability")) {
      mSeries.push({ label: "closed_loop (no null-space term)", color: METHOD_COLORS.closed_loop, values: perStep("closed_loop", "manipulability"), dash: [5, 3] });
    } else if (nsM && state.streamBaseline) {
      mSeries.push({ label: "closed_loop baseline (streamed)", color: METHOD_COLORS.closed_loop, values: state.streamBaseline, dash: [5, 3] });
    }
    if (mSeries.length === 2 && resp && resp.live !== true && sameSeries(mSeries[0].values, mSeries[1].values)) {
      mSeries[0].label += ", identical to the baseline";
    }
    if (!mSeries.length) {  // neither method requested: show what there is
      methods.forEach((m, i) => { const v = perStep(m, "manipulability"); if (v) mSeries.push({ label: m, color: methodColor(m, i), values: v }); });
    }
    drawLinePlot($("plot-manipulability"), {
      series: mSeries, n, yLabel: "manipulability", cursor,
      empty: emptyText(resp, "no manipulability data (select nullspace and closed_loop)"),
    });

    const errSeries = (field) => methods
      .map((m, i) => ({ label: m, color: methodColor(m, i), values: perStep(m, field) }))
      .filter((s) => Array.isArray(s.values));
    drawLinePlot($("plot-position-error"), {
      series: errSeries("position_error"), n, log: true, yLabel: "position error (mm)", cursor,
      empty: emptyText(resp, "no position errors"),
    });
    drawLinePlot($("plot-orientation-error"), {
      series: errSeries("orientation_error"), n, log: true, yLabel: "orientation error (rad)", cursor,
      empty: emptyText(resp, "no orientation errors"),
    });

    const sing = perStep(state.method, "singularity");
    const bands = [];
    const thresholds = (state.solved && state.solved.singularity_thresholds) || {};
    if (sing && typeof sing === "object") {
      [["elbow", "#d62728"], ["shoulder", "#1f77b4"], ["wrist", "#2ca02c"]].forEach(([k, col]) => {
        if (!Array.isArray(sing[k])) return;
        const th = thresholds[k];
        bands.push({
          series: [{ label: `${k} (${state.method})`, color: col, values: sing[k] }],
          hlines: isNum(th) ? [{ value: th, label: `warning below ${fmt(th)}` }] : [],
        });
      });
    }
    drawStackedPlot($("plot-singularity"), bands, {
      n, cursor,
      empty: resp && resp.live === true ? "singularity measures arrive with the result"
        : emptyText(resp, `no singularity measures for ${state.method || "this method"} (null: robot outside the arm family)`),
    });

    // Joint angles of the selected method; for nullspace, the closed-loop q6 too: the null
    // space of the default task is q6 alone, so that is where an objective shows.
    const jr = resp && resp.results && resp.results[state.method];
    const joints = jr && Array.isArray(jr.joints) ? jr.joints : [];
    const nj = joints.reduce((k, q) => (Array.isArray(q) ? Math.max(k, q.length) : k), 0);
    const jSeries = [];
    const JOINT_COLORS = ["#1f77b4", "#e8710a", "#2ca02c", "#d62728", "#8c564b", "#8e44ad", "#17becf", "#7f7f7f"];
    for (let j = 0; j < nj; j++) {
      jSeries.push({ label: `q${j + 1}`, color: JOINT_COLORS[j % JOINT_COLORS.length], values: joints.map((q) => (Array.isArray(q) ? q[j] : null)) });
    }
    const cl = resp && resp.results && resp.results.closed_loop;
    if (state.method === "nullspace" && nj && cl && Array.isArray(cl.joints)) {
      jSeries.push({ label: `q${nj} closed_loop`, color: "#7f7f7f", dash: [5, 3], values: cl.joints.map((q) => (Array.isArray(q) ? q[nj - 1] : null)) });
    }
    drawLinePlot($("plot-joints"), {
      series: jSeries, n, yLabel: `joints of ${state.method || "—"} (rad)`, cursor,
      empty: emptyText(resp, "no joint values"),
    });

    // The null-space term's size: |(I − J⁺J)∇w| per point, live from the steps.
    const pgn = (state.live && state.live.projected_gradient_norm) || perStep("nullspace", "projected_gradient_norm");
    const nsInfo = resp && resp.results && resp.results.nullspace && resp.results.nullspace.nullspace;
    drawLinePlot($("plot-gradient"), {
      series: Array.isArray(pgn) ? [{ label: "nullspace |(I − J⁺J)∇w|", color: METHOD_COLORS.nullspace, values: pgn }] : [],
      hlines: nsInfo && isNum(nsInfo.gradient_norm_max) && nsInfo.gradient_norm_max > 0
        ? [{ value: nsInfo.gradient_norm_max, label: "largest |∇w|", color: "#566273" }] : [],
      n, log: true, yLabel: "projected gradient norm", cursor,
      empty: emptyText(resp, "no null-space result (nullspace was not among the methods)"),
    });
  }

  /* ======================================================================================
   * 8. Results: table, null-space summary, warnings
   * ==================================================================================== */

  const TABLE_FIELDS = [
    ["position_error_max", (r) => r.metrics && r.metrics.position_error && r.metrics.position_error.max],
    ["position_error_rms", (r) => r.metrics && r.metrics.position_error && r.metrics.position_error.rms],
    ["orientation_error_max", (r) => r.metrics && r.metrics.orientation_error && r.metrics.orientation_error.max],
    ["orientation_error_rms", (r) => r.metrics && r.metrics.orientation_error && r.metrics.orientation_error.rms],
    ["manipulability_mean", (r) => r.metrics && r.metrics.manipulability && r.metrics.manipulability.mean],
    ["max_joint_step", (r) => r.metrics && r.metrics.max_joint_step],
    ["deviation_max", (r, m, resp) => resp.comparison && resp.comparison[m] && resp.comparison[m].max],
    ["elapsed_us", (r) => r.elapsed_us],
  ];

  /* What a stream that has no result yet (or will have none) shows in place of it. */
  function liveText(live, running) {
    switch (live) {
      case "cancelled": return "Stream cancelled before the result.";
      case "failed": return "The stream failed before the result (the error is in the status bar).";
      case "interrupted": return "The stream was interrupted before the result (see the status bar).";
      default: return running;
    }
  }

  function renderTable() {
    const tbody = $("method-table").tBodies[0];
    tbody.replaceChildren();
    const resp = state.response;
    if (!resp || resp.live) {
      const text = !resp ? "No result yet." : liveText(resp.live, "Streaming… the table fills in with the result.");
      tbody.append(el("tr", { class: "empty" }, [el("td", { colspan: "9", text })]));
      return;
    }
    const methods = methodOrder(resp.results);
    methods.forEach((m, i) => {
      const r = resp.results[m] || {};
      const tr = el("tr", { "data-method": m, class: m === state.method ? "selected" : "" });
      const head = [el("span", { class: "swatch", style: `background:${methodColor(m, i)}`, "aria-hidden": "true" }), m];
      if (r.outcome && r.outcome !== "completed") {
        head.push(el("span", { class: "outcome", text: ` ${r.outcome}` + (isNum(r.diverged_at) ? ` at point ${r.diverged_at}` : "") }));
      }
      tr.append(el("th", { scope: "row", "data-outcome": r.outcome || "" }, head));
      TABLE_FIELDS.forEach(([field, get]) => {
        const v = get(r, m, resp);
        const text = field === "elapsed_us" && isNum(v) ? (Math.abs(v) >= 1e6 ? fmt(v) : String(Math.round(v * 10) / 10)) : fmt(v);
        tr.append(el("td", { "data-field": field, "data-value": isNum(v) ? String(v) : "", text }));
      });
      tbody.append(tr);
    });
    if (!methods.length) tbody.append(el("tr", { class: "empty" }, [el("td", { colspan: "9", text: "The response holds no method results." })]));
  }

  function renderNullspace() {
    const box = $("nullspace-info");
    box.replaceChildren();
    const resp = state.response;
    const r = resp && resp.results && resp.results.nullspace;
    const ns = r && r.nullspace;
    if (!ns) {
      const live = state.live;
      if (live && live.projected_gradient_norm.some(isNum)) {
        const g = live.projected_gradient_norm;
        let k = g.length - 1;
        while (k > 0 && !isNum(g[k])) k--;
        const lead = resp && resp.live === true ? "Streaming" : "No result; streamed";
        box.append(el("p", { text: `${lead}: projected-gradient norm at point ${k} ${fmt(g[k])}.` }));
      } else {
        box.append(el("p", { text: resp && !resp.live ? "No null-space result (nullspace was not among the methods)." : "No null-space result yet." }));
      }
      return;
    }
    const pg = ns.projected_gradient_norm || {};
    const dl = el("dl");
    const row = (k, v) => { dl.append(el("dt", { text: k })); dl.append(el("dd", null, [v])); };
    row("objective", String(ns.objective));
    row("active", el("span", { class: "badge " + (ns.active ? "yes" : "no"), text: ns.active ? "yes" : "no (inactive)" }));
    row("k0 (used)", fmt(ns.k0));
    row("projected gradient norm", `min ${fmt(pg.min)} · max ${fmt(pg.max)} · mean ${fmt(pg.mean)} · rms ${fmt(pg.rms)}`);
    row("largest |∇w| (its scale)", fmt(ns.gradient_norm_max));
    // manipulability_gain: mean manipulability over the closed-loop baseline's, minus 1.
    const g = ns.manipulability_gain;
    const a = r.metrics && r.metrics.manipulability && r.metrics.manipulability.mean;
    const cl = resp.results.closed_loop;
    const b = cl && cl.metrics && cl.metrics.manipulability && cl.metrics.manipulability.mean;
    const pct = isNum(g) ? g * 100 : null;
    const pctText = pct === null ? "— (no closed-loop baseline)"
      : `${pct >= 0 ? "+" : ""}${pct !== 0 && Math.abs(pct) < 0.01 ? pct.toExponential(2) : pct.toFixed(2)} %`;
    row("mean manipulability vs closed_loop",
      el("span", { id: "manipulability-gain", "data-value": isNum(g) ? String(g) : "",
        text: pctText + (isNum(a) && isNum(b) ? ` (${fmt(a)} vs ${fmt(b)})` : isNum(a) ? ` (mean ${fmt(a)})` : "") }));
    box.append(dl);
  }

  /* The inactive-objective warning, whatever exact code the server uses for it. */
  function isInactiveWarning(w) {
    const code = String(w.code || ""), msg = String(w.message || "");
    return /inactive/i.test(code) || (/null.?space/i.test(code) && /inactive|exactly zero|zero gradient/i.test(msg));
  }

  function renderWarnings() {
    const box = $("warnings");
    box.replaceChildren();
    const resp = state.response;
    if (!resp || resp.live) {
      box.append(el("p", { text: !resp ? "No warnings." : liveText(resp.live, "Warnings arrive with the result.") }));
      return;
    }
    const list = Array.isArray(resp.warnings) ? resp.warnings : [];
    const ns = resp.results && resp.results.nullspace && resp.results.nullspace.nullspace;
    const inactive = list.some(isInactiveWarning) || (ns && ns.active === false);

    if (inactive) {
      box.append(el("div", { class: "explain", id: "nullspace-inactive-explanation" }, [
        el("strong", { text: "The null-space objective is inactive. " }),
        "With the tool on the z6 axis and the beam vertical, the task Jacobian's 6th column is zero: " +
        "the null space is q6 alone, and manipulability does not depend on q6, so the projected gradient " +
        "is exactly zero and the optimisation cannot change anything. Use the joint_limits objective, or " +
        "a nozzle offset (preset \"Nozzle offset 30 mm\"), to make the redundancy act.",
      ]));
    }
    if (!list.length) {
      box.append(el("p", { text: inactive ? "The server sent no warning list entries." : "No warnings." }));
      return;
    }
    // Summary by code (a trajectory can produce one warning per point).
    const counts = {};
    list.forEach((w) => { const k = String(w.code || "warning"); counts[k] = (counts[k] || 0) + 1; });
    box.append(el("p", { text: `${list.length} warning${list.length > 1 ? "s" : ""}: ` + Object.entries(counts).map(([k, c]) => `${k} ×${c}`).join(", ") }));
    const ul = el("ul");
    const MAX = 200;
    list.slice(0, MAX).forEach((w) => {
      const where = [w.method ? `method ${w.method}` : "", isNum(w.index) ? `point ${w.index}` : ""].filter(Boolean).join(", ");
      const li = el("li", { "data-code": String(w.code || "") }, [
        el("span", { class: "code", text: String(w.code || "warning") }),
        where ? ` (${where})` : "",
        ": " + String(w.message || ""),
      ]);
      if (isNum(w.index)) {
        li.append(" ", el("button", { type: "button", class: "goto", text: "show",
          "aria-label": `Show point ${w.index}` + (w.method ? ` of ${w.method}` : ""),
          onclick: () => goToPoint(w.method, w.index) }));
      }
      ul.append(li);
    });
    if (list.length > MAX) ul.append(el("li", { text: `… and ${list.length - MAX} more.` }));
    box.append(ul);
  }

  /* ======================================================================================
   * 9. Playback, timeline, rendering schedule, wiring
   * ==================================================================================== */

  function updateMethodSelect() {
    const sel = $("method-select");
    const methods = methodOrder(state.response && state.response.results);
    const keep = methods.includes(state.method) ? state.method : (methods.includes("nullspace") ? "nullspace" : methods[0] || "");
    sel.replaceChildren();
    if (!methods.length) sel.append(el("option", { value: "", text: "(no result yet)" }));
    methods.forEach((m) => sel.append(el("option", { value: m, text: m })));
    selectMethod(keep);
  }

  function selectMethod(m) {
    state.method = m;
    $("method-select").value = m;
    document.querySelectorAll("#method-table tbody tr[data-method]").forEach((tr) => {
      tr.classList.toggle("selected", tr.dataset.method === m);
    });
    requestRender();
  }

  function updateTimeline() {
    const n = state.response ? state.response.points || 0 : 0;
    const tl = $("timeline");
    tl.max = String(Math.max(0, n - 1));
    tl.value = String(state.index);
    tl.disabled = n === 0;
  }

  function updateTimelineLabel() {
    const resp = state.response;
    const out = $("timeline-label");
    const readout = $("joint-readout");
    if (!resp || !resp.points) { out.textContent = "–"; readout.textContent = ""; return; }
    const t = resp.trajectory && Array.isArray(resp.trajectory.time) ? resp.trajectory.time[state.index] : null;
    // 0-based, like the plots' x axis and the server's warnings ("point 184").
    const seg = segmentAt(resp.trajectory, state.index);
    out.textContent = `point ${state.index} / ${resp.points - 1}` + (isNum(t) ? ` · t ${t.toFixed(3)} s` : "") + (seg ? ` · ${seg}` : "");
    const q = currentJoints();
    const pe = perStep(state.method, "position_error");
    const oe = perStep(state.method, "orientation_error");
    const parts = [];
    if (q) parts.push("q = [" + q.map((v) => v.toFixed(4)).join(", ") + "] rad");
    const p = resp.trajectory && resp.trajectory.positions ? resp.trajectory.positions[state.index] : null;
    if (Array.isArray(p)) parts.push("target = (" + p.map((v) => fmt(v)).join(", ") + ") mm");
    if (pe && isNum(pe[state.index])) parts.push(`position error ${fmt(pe[state.index])} mm`);
    if (oe && isNum(oe[state.index])) parts.push(`orientation error ${fmt(oe[state.index])} rad`);
    readout.textContent = parts.join(" · ");
  }

  /* The path segment a point lies on, from trajectory.segments [{kind, side?, start, len}]. */
  function segmentAt(traj, i) {
    const segs = traj && Array.isArray(traj.segments) ? traj.segments : [];
    const s = segs.find((g) => isNum(g.start) && isNum(g.len) && i >= g.start && i < g.start + g.len);
    if (!s) return "";
    return s.kind === "side" && isNum(s.side) ? `side ${s.side + 1}` : String(s.kind || "");
  }

  /* Show point `i` of `method` (a warning's "go to"). */
  function goToPoint(method, i) {
    stopPlayback();
    if (method && state.response && state.response.results && state.response.results[method]) selectMethod(method);
    state.index = Math.max(0, Math.min(i, (state.response ? state.response.points : 1) - 1));
    $("timeline").value = String(state.index);
    const time = state.response && state.response.trajectory && state.response.trajectory.time;
    state.playClock = Array.isArray(time) && isNum(time[state.index]) ? time[state.index] : state.index / 60;
    requestRender();
    $("arm-view").focus({ preventScroll: true });
    $("viewer").scrollIntoView({ block: "nearest" });
  }

  /* Playback follows trajectory.time (scaled by the speed selector); without times, 60 points/s. */
  let lastFrame = 0;
  function togglePlay() {
    if (state.playing) { stopPlayback(); return; }
    const resp = state.response;
    if (!resp || !resp.points) return;
    if (state.live) state.follow = false;
    if (state.index >= resp.points - 1) state.index = 0;
    const time = resp.trajectory && resp.trajectory.time;
    state.playClock = Array.isArray(time) && isNum(time[state.index]) ? time[state.index] : state.index / 60;
    state.playing = true;
    $("play").textContent = "Pause";
    $("play").setAttribute("aria-pressed", "true");
    lastFrame = performance.now();
    requestAnimationFrame(playFrame);
  }

  function stopPlayback() {
    state.playing = false;
    $("play").textContent = "Play";
    $("play").setAttribute("aria-pressed", "false");
  }

  function playFrame(now) {
    if (!state.playing) return;
    const resp = state.response;
    if (!resp || !resp.points) { stopPlayback(); return; }
    const dt = Math.min((now - lastFrame) / 1000, 0.1);
    lastFrame = now;
    state.playClock += dt * Number($("speed").value || 1);
    const time = resp.trajectory && resp.trajectory.time;
    let i;
    if (Array.isArray(time) && time.length === resp.points && time.every(isNum) && time[time.length - 1] > time[0]) {
      i = state.index;
      while (i < resp.points - 1 && time[i + 1] <= state.playClock) i++;
    } else {
      i = Math.min(resp.points - 1, Math.floor(state.playClock * 60));
    }
    if (i !== state.index) { state.index = i; $("timeline").value = String(i); requestRender(); }
    if (i >= resp.points - 1) { stopPlayback(); return; }
    requestAnimationFrame(playFrame);
  }

  /* One render per animation frame at most: step messages can arrive much faster than that. */
  let renderQueued = false;
  function requestRender() {
    if (renderQueued) return;
    renderQueued = true;
    requestAnimationFrame(() => {
      renderQueued = false;
      try {
        drawArmView();
        drawPlots();
        updateTimelineLabel();
        if (state.live) renderNullspace();   // live projected-gradient readout
      } catch (e) {
        setStatus(`Viewer error: ${e.message}`, "error");
        throw e;
      }
    });
  }

  function wire() {
    $("solve").addEventListener("click", solve);
    $("stream").addEventListener("click", stream);
    $("cancel").addEventListener("click", cancel);
    $("request-form").addEventListener("submit", (ev) => { ev.preventDefault(); solve(); });
    $("preset-rectangle").addEventListener("click", () => applyPreset("rectangle"));
    $("preset-nozzle").addEventListener("click", () => applyPreset("nozzle"));
    $("add-vertex").addEventListener("click", addVertexFromButton);
    $("clear-vertices").addEventListener("click", () => {
      state.polygon = [];
      renderVertexTable(); drawPolygonCanvas(); requestRender();
      setStatus("Polygon cleared: click the top view to add vertices", "info");
    });
    $("fit-polygon").addEventListener("click", () => { fitPolygonView(); drawPolygonCanvas(); });
    $("polygon-canvas").addEventListener("click", onPolygonClick);
    $("robot-json").addEventListener("change", () => { readRobot(); drawPolygonCanvas(); requestRender(); });
    $("cut-z").addEventListener("input", requestRender);
    $("ns-objective").addEventListener("change", onObjectiveChange);
    $("ns-k0").addEventListener("input", () => { state.k0Edited = true; updateK0Hint(); });

    $("method-select").addEventListener("change", (ev) => selectMethod(ev.target.value));
    $("timeline").addEventListener("input", (ev) => {
      if (state.live) state.follow = false;   // scrubbing during a stream stops following it
      state.index = Number(ev.target.value) || 0;
      const time = state.response && state.response.trajectory && state.response.trajectory.time;
      state.playClock = Array.isArray(time) && isNum(time[state.index]) ? time[state.index] : state.index / 60;
      requestRender();
    });
    $("play").addEventListener("click", togglePlay);
    $("perspective").addEventListener("change", requestRender);
    $("reset-view").addEventListener("click", resetCamera);
    setupCameraControls();

    // Redraw canvases when their boxes change size (layout switches, rotation, zoom).
    const ro = new ResizeObserver(() => { drawPolygonCanvas(); requestRender(); });
    ["polygon-canvas", "arm-view", "plot-manipulability", "plot-position-error", "plot-orientation-error", "plot-singularity", "plot-joints", "plot-gradient"]
      .forEach((id) => ro.observe($(id)));

    // Errors in this script must not vanish into the console either.
    window.addEventListener("error", (ev) => setStatus(`Viewer error: ${ev.message}`, "error"));
    window.addEventListener("unhandledrejection", (ev) => setStatus(`Viewer error: ${ev.reason && ev.reason.message ? ev.reason.message : ev.reason}`, "error"));
  }

  function init() {
    wire();
    state.camera = defaultCamera();
    loadDefaults();
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", init);
  else init();
})();
