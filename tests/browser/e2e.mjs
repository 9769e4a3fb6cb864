// End-to-end test of the web viewer in headless Chromium, driven with playwright-core.
//
//   LASERKIN_URL=http://127.0.0.1:PORT/ node tests/browser/e2e.mjs
//
// tests/browser.rs starts the server in-process and runs this; it can also run against any
// running server. Environment:
//   LASERKIN_URL         the server (required)
//   LASERKIN_CHROMIUM    the browser (default /usr/bin/chromium, Debian's package)
//   LASERKIN_SCREENSHOTS where the screenshots go (default target/browser)
//
// What it checks, with the real server: every ES module of the viewer (the names the OpenAPI
// document lists for /js/{module}) loads with a JavaScript media type and nothing fails to
// load; the page loads its defaults; a solve streamed through the WebSocket (the Stream
// button) advances step by step and ends with "done" after 300 steps; the method table shows
// the numbers POST /solve {} returns (position_error.max and manipulability.mean per method,
// relative 1e-9; elapsed_us differs between runs and is not compared); the plots and the arm
// view were drawn (pixels in the methods' colours); the joint_limits objective brings its own
// k0; the arm view answers the keyboard (orbit, zoom, reset, play and pause), the method
// selector marks the table, a warning's button shows its point, vertices are added and
// removed by keyboard, Cancel stops a stream; a self-intersecting polygon shows the server's
// 422 with the offending field, from POST /solve and from the stream; no page error, and the
// page fits a 375 px phone screen; any arm: the robot picker offers GET /robots, picking the
// Panda (7 joints) or the UR5e finds a task within reach, sizes the joint sliders to the
// joints and their limits, solves, plays back every method, and the sliders jog the arm; a
// URDF file is read into robot.urdf, its error (several leaves) shown, its tip_link set, and
// solved; a panel a module adds lands in the panels' column; a drawing: a DXF plate with two
// holes set on the drawing panel's file input is sent as task.drawing with task.workpiece, the
// solve answers its contours in cut order (holes first) and segments of every job kind (cut,
// travel, leads), the panel numbers the contours in cut order and draws the contours and the
// beam path (pixels in each run's colour and the numbers' ink); a file dropped on the panel
// opens the same way.
// Screenshots: viewer.png (1280×800, full page), viewer-375.png, viewer-error.png, viewer-urdf.png,
// viewer-drawing.png. Exit code
// 0 when everything holds, 1 with the failures listed otherwise.

import { mkdtempSync, mkdirSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";

let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch (e) {
  console.error(`playwright-core is not installed: run \`npm ci\` in tests/browser (${e.message})`);
  process.exit(2);
}

const BASE = process.env.LASERKIN_URL;
if (!BASE) {
  console.error("LASERKIN_URL is not set (e.g. http://127.0.0.1:8080/)");
  process.exit(2);
}
const CHROMIUM = process.env.LASERKIN_CHROMIUM || "/usr/bin/chromium";
const SHOTS = resolve(process.env.LASERKIN_SCREENSHOTS || "target/browser");
mkdirSync(SHOTS, { recursive: true });

const METHODS = ["analytic", "open_loop", "closed_loop", "nullspace"];
const failures = [];
const log = (...a) => console.log(...a);
function check(ok, what) {
  log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
  return ok;
}
const relClose = (a, b, rel) => a === b || Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b));

// The API's own answer for the default task, to compare the table with.
async function postSolve(body) {
  const res = await fetch(new URL("/solve", BASE), {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify(body),
  });
  if (!res.ok) throw new Error(`POST /solve ${res.status}: ${(await res.text()).slice(0, 300)}`);
  return res.json();
}

const profile = mkdtempSync(join(tmpdir(), "laserkin-chromium-"));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: CHROMIUM,
  headless: true,
  viewport: { width: 1280, height: 800 },
  args: [
    "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
    "--disable-sync", "--no-first-run", "--disable-quic",
  ],
});
const pageErrors = [];
const consoleErrors = [];
const failedRequests = [];
const modules = new Map();   // /js/ module name → {status, type}

try {
  const page = context.pages()[0] || (await context.newPage());
  page.setDefaultTimeout(30000);
  page.on("pageerror", (e) => { pageErrors.push(e.message); log("page error:", e.message); });
  page.on("console", (m) => {
    if (m.type() === "error") { consoleErrors.push(m.text()); log("console error:", m.text()); }
  });
  page.on("requestfailed", (r) => { failedRequests.push(`${r.url()}: ${r.failure() && r.failure().errorText}`); });
  page.on("response", (r) => {
    const m = /\/js\/([^/?#]+)$/.exec(new URL(r.url()).pathname);
    if (m) modules.set(m[1], { status: r.status(), type: r.headers()["content-type"] || "" });
  });
  const text = (sel) => page.textContent(sel).then((t) => (t || "").trim());
  const waitStatus = (re, timeout) => page.waitForFunction(
    (src) => new RegExp(src).test(document.getElementById("status").textContent), re.source, { timeout });

  // --- load -------------------------------------------------------------------------------
  await page.goto(BASE);
  await waitStatus(/ready|failed/);
  check((await text("#status")).includes("Defaults loaded"), `defaults loaded (status: "${await text("#status")}")`);

  // --- the modules ------------------------------------------------------------------------
  const doc = await (await fetch(new URL("/openapi.json", BASE))).json();
  const served = doc.paths["/js/{module}"].get.parameters[0].schema.enum;
  check(Array.isArray(served) && served.includes("main.js"), `the document lists the modules (${served})`);
  for (const name of served) {
    const m = modules.get(name);
    check(m && m.status === 200 && m.type.startsWith("text/javascript"), `module ${name} loaded (${JSON.stringify(m)})`);
  }
  check([...modules.keys()].every((n) => served.includes(n)), `no module outside the list requested (${[...modules.keys()]})`);
  check(failedRequests.length === 0, `no request failed (${failedRequests.join("; ")})`);

  // --- the stream ------------------------------------------------------------------------
  const expected = await postSolve({});
  // Record every value #step-count takes, to see the stream advance step by step.
  await page.evaluate(() => {
    window.__stepCounts = [];
    const el = document.getElementById("step-count");
    new MutationObserver(() => window.__stepCounts.push(Number(el.textContent))).observe(el, { childList: true, characterData: true, subtree: true });
  });
  await page.fill("#pace-ms", "3");
  await page.click("#stream");
  await waitStatus(/done$|error|closed/, 60000);
  const status = await text("#status");
  check(/done$/.test(status), `stream ends with "done" (status: "${status}")`);
  check((await text("#step-count")) === "300", `#step-count is 300 (got ${await text("#step-count")})`);
  const counts = await page.evaluate(() => window.__stepCounts);
  check(counts.some((c) => c > 0 && c < 300), `the step count advanced through intermediate values (${counts.length} updates)`);
  check((await text("#status-errors")) === "", "no errors listed under the status");

  // The table: the API's numbers.
  const table = await page.$$eval("#method-table tbody tr[data-method]", (rows) => rows.map((tr) => {
    const o = { method: tr.dataset.method };
    tr.querySelectorAll("td[data-field]").forEach((td) => { o[td.dataset.field] = td.dataset.value === "" ? null : Number(td.dataset.value); });
    return o;
  }));
  check(JSON.stringify(table.map((r) => r.method)) === JSON.stringify(METHODS), `table rows ${table.map((r) => r.method).join(",")}`);
  for (const m of METHODS) {
    const row = table.find((r) => r.method === m) || {};
    const want = expected.results[m].metrics;
    for (const [field, value] of [
      ["position_error_max", want.position_error.max],
      ["manipulability_mean", want.manipulability.mean],
      ["orientation_error_max", want.orientation_error.max],
      ["max_joint_step", want.max_joint_step],
    ]) {
      const got = row[field];
      check(typeof got === "number" && relClose(got, value, 1e-9), `${m} ${field}: table ${got}, API ${value}`);
    }
    check(typeof row.elapsed_us === "number" && row.elapsed_us > 0, `${m} elapsed_us shown (${row.elapsed_us})`);
  }
  const gain = await page.getAttribute("#manipulability-gain", "data-value");
  const wantGain = expected.results.nullspace.nullspace.manipulability_gain;
  check(gain !== null && Math.abs(Number(gain) - wantGain) <= 1e-9, `manipulability gain ${gain}, API ${wantGain}`);
  check(expected.warnings.some((w) => w.code === "nullspace_inactive") && (await page.$("#nullspace-inactive-explanation")) !== null,
    "the inactive null-space objective is explained");
  check(await page.$$eval("#warnings li[data-code=nullspace_inactive]", (l) => l.length) === 1, "the nullspace_inactive warning is listed");

  // The plots: drawn, with data in the methods' colours (sampled from the canvas pixels).
  const COLORS = { analytic: [0x1f, 0x77, 0xb4], open_loop: [0xe8, 0x71, 0x0a], closed_loop: [0x2c, 0xa0, 0x2c], nullspace: [0x8e, 0x44, 0xad] };
  const pixels = (id, rgb) => page.evaluate(([id, rgb]) => {
    const c = document.getElementById(id);
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let colored = 0, nonWhite = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] < 245 || d[i + 1] < 245 || d[i + 2] < 245) nonWhite++;
      if (Math.abs(d[i] - rgb[0]) < 24 && Math.abs(d[i + 1] - rgb[1]) < 24 && Math.abs(d[i + 2] - rgb[2]) < 24) colored++;
    }
    return { colored, nonWhite, total: d.length / 4 };
  }, [id, rgb]);
  for (const [id, method, min] of [
    // The inactive objective leaves nullspace on its baseline: the dashed closed_loop line lies
    // on top of it, and the nullspace line shows through the gaps.
    ["plot-manipulability", "nullspace", 100],
    ["plot-manipulability", "closed_loop", 300],
    ["plot-position-error", "open_loop", 300],
    ["plot-position-error", "nullspace", 300],
    ["plot-orientation-error", "analytic", 300],
    ["plot-joints", "analytic", 200],
    ["plot-gradient", "nullspace", 200],
  ]) {
    const p = await pixels(id, COLORS[method]);
    check(p.colored >= min && p.nonWhite > p.total * 0.02, `${id}: ${p.colored} ${method}-coloured pixels, ${p.nonWhite} of ${p.total} not white`);
  }
  const sing = await pixels("plot-singularity", [0xd6, 0x27, 0x28]);
  check(sing.colored >= 200, `plot-singularity: ${sing.colored} elbow-coloured pixels`);
  const arm = await pixels("arm-view", [0x34, 0x49, 0x5e]);
  check(arm.colored >= 100, `arm view: ${arm.colored} link-coloured pixels`);

  // Scrub the timeline: the label and the readout follow.
  await page.fill("#timeline", "150");
  await page.dispatchEvent("#timeline", "input");
  await page.waitForFunction(() => /point 150 /.test(document.getElementById("timeline-label").textContent));
  check(/q = \[/.test(await text("#joint-readout")), `timeline at point 150: "${await text("#timeline-label")}"`);

  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: join(SHOTS, "viewer.png"), fullPage: true });
  log(`screenshot ${join(SHOTS, "viewer.png")}`);

  // --- k0 follows the objective ------------------------------------------------------------
  await page.selectOption("#ns-objective", "joint_limits");
  check((await page.inputValue("#ns-k0")) === "100", `joint_limits sets k0 to 100 (got ${await page.inputValue("#ns-k0")})`);
  await page.selectOption("#ns-objective", "manipulability");
  check(Number(await page.inputValue("#ns-k0")) === 1e-5, `manipulability sets k0 back to 1e-5 (got ${await page.inputValue("#ns-k0")})`);

  let st;
  // --- the keyboard and the controls ---------------------------------------------------------
  // The arm view with focus: arrows orbit, + zooms, 0 resets the camera (the same picture as
  // before), space plays and pauses.
  const armHash = () => page.evaluate(() => {
    const c = document.getElementById("arm-view");
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let h = 0;
    for (let i = 0; i < d.length; i += 7) h = (h * 31 + d[i]) >>> 0;
    return h;
  });
  const frame = () => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await page.fill("#timeline", "0");
  await page.dispatchEvent("#timeline", "input");
  await page.focus("#arm-view");
  await frame();
  const home = await armHash();
  await page.keyboard.press("ArrowLeft");
  await frame();
  const orbited = await armHash();
  await page.keyboard.press("+");
  await frame();
  const zoomed = await armHash();
  await page.keyboard.press("0");
  await frame();
  check(orbited !== home && zoomed !== orbited && (await armHash()) === home, "arrow orbits, + zooms, 0 resets the arm view");
  await page.keyboard.press(" ");
  await frame(); // the button shows the state at the next render
  check((await text("#play")) === "Pause" && (await page.getAttribute("#play", "aria-pressed")) === "true", "space plays");
  await page.waitForFunction(() => Number(document.getElementById("timeline").value) >= 30);
  await page.keyboard.press(" ");
  await frame();
  const paused = await page.inputValue("#timeline");
  await page.waitForTimeout(200);
  check((await text("#play")) === "Play" && (await page.inputValue("#timeline")) === paused, `space pauses (at point ${paused})`);
  // The method selector: the table marks the shown method.
  await page.selectOption("#method-select", "open_loop");
  await frame();
  check(await page.$eval("#method-table tr.selected", (tr) => tr.dataset.method) === "open_loop", "the table marks the method selected");
  await page.selectOption("#method-select", "nullspace");
  // A warning's "show" button: its point, the focus on the arm view. A square around the
  // base axis passes the shoulder singularity: warnings at points.
  for (const [i, [x, y]] of [[-20, -20], [20, -20], [20, 20], [-20, 20]].entries()) {
    await page.fill(`#vertex-${i}-x`, String(x));
    await page.fill(`#vertex-${i}-y`, String(y));
  }
  await page.click("#solve");
  await waitStatus(/solved|error/);
  const goto = await page.$("#warnings li[data-code] button.goto >> nth=-1");
  check(goto !== null, `warnings with a point: "${await text("#warnings > p")}"`);
  if (goto) {
    const label = await goto.getAttribute("aria-label");
    await goto.click();
    await frame();
    const [, at, method] = /point (\d+)(?: of (\w+))?/.exec(label);
    check((await text("#timeline-label")).startsWith(`point ${at} `) && (await page.evaluate(() => document.activeElement.id)) === "arm-view" &&
      (!method || (await page.inputValue("#method-select")) === method), `"${label}" shows point ${at} and focuses the arm view`);
  }
  await page.click("#preset-rectangle");
  // Adding a vertex by keyboard focuses its x field; removing it focuses the next Remove.
  await page.focus("#add-vertex");
  await page.keyboard.press("Enter");
  check(await page.evaluate(() => document.activeElement.id) === "vertex-4-x", "Add vertex focuses the new vertex");
  await page.click("button[aria-label='Remove vertex 5']");
  check(await page.$$eval("#vertex-rows tr", (r) => r.length) === 4 &&
    (await page.evaluate(() => document.activeElement.getAttribute("aria-label"))) === "Remove vertex 4", "Remove keeps the focus in the table");

  // --- cancelling a stream ------------------------------------------------------------------
  await page.fill("#pace-ms", "50");
  await page.click("#stream");
  await waitStatus(/Streaming/);
  await page.click("#cancel");
  st = await text("#status");
  check(/^Stream cancelled after \d+ steps$/.test(st) && !(await page.isDisabled("#solve")), `Cancel stops the stream: "${st}"`);
  check((await text("#method-table tbody")) === "Stream cancelled before the result.", "the table says the stream was cancelled");
  await page.fill("#pace-ms", "3");

  // --- a self-intersecting polygon: the server's 422, visible -------------------------------
  // (100, 50), (160, 50), (100, −50), (160, −50): edges 1→2 and 3→0 cross.
  await page.fill("#vertex-2-x", "100");
  await page.fill("#vertex-3-x", "160");
  await page.click("#solve");
  await waitStatus(/error|solved/);
  st = await text("#status");
  let errs = await text("#status-errors");
  check(/error 422/.test(st) && /task\.polygon/.test(errs), `POST /solve with a bowtie: "${st}" / "${errs}"`);
  check(await page.$eval("#polygon-canvas", (c) => c.getAttribute("aria-invalid") === "true"), "the polygon editor is marked invalid");
  await page.click("#stream");
  await waitStatus(/Stream: error/);
  await page.waitForFunction(() => /closed 1008/.test(document.getElementById("status").textContent), null, { timeout: 5000 }).catch(() => {});
  st = await text("#status"); errs = await text("#status-errors");
  check(/Stream: error 422/.test(st) && /1008/.test(st) && /task\.polygon/.test(errs), `stream with a bowtie: "${st}" / "${errs}"`);
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: join(SHOTS, "viewer-error.png") });

  // --- a phone-width screen ----------------------------------------------------------------
  await page.click("#preset-rectangle");
  await page.setViewportSize({ width: 375, height: 800 });
  await page.click("#solve");
  await waitStatus(/solved|error/);
  check(/solved/.test(await text("#status")), `solve at 375 px: "${await text("#status")}"`);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
  check(overflow <= 0, `no horizontal page overflow at 375 px (${overflow} px)`);
  await page.screenshot({ path: join(SHOTS, "viewer-375.png"), fullPage: true });

  // --- a drawing: a DXF plate with two holes, from the file input and by drag and drop ----------
  await page.setViewportSize({ width: 1280, height: 800 });
  // A 60 × 40 mm plate (a closed LWPOLYLINE) with two CIRCLE holes of 5 mm radius, on a sheet
  // placed by the workpiece field at (70, −20, −50) in the base frame.
  const plate = [
    "0", "SECTION", "2", "ENTITIES",
    "0", "LWPOLYLINE", "5", "1A", "8", "CUT", "90", "4", "70", "1",
    "10", "0", "20", "0", "10", "60", "20", "0", "10", "60", "20", "40", "10", "0", "20", "40",
    "0", "CIRCLE", "5", "20", "8", "CUT", "10", "15", "20", "20", "40", "5",
    "0", "CIRCLE", "5", "21", "8", "CUT", "10", "45", "20", "20", "40", "5",
    "0", "ENDSEC", "0", "EOF",
  ].join("\n") + "\n";
  const sheetT = [[1, 0, 0, 70], [0, 1, 0, -20], [0, 0, 1, -50], [0, 0, 0, 1]];
  // The arm view's sheet is not checked here: at the default camera its 5 mm holes cover a few
  // pixels, fewer than the red the arm's own pose changes (counted on settled frames).
  await page.setInputFiles("#job-file", { name: "plate.dxf", mimeType: "application/dxf", buffer: Buffer.from(plate) });
  await waitStatus(/Opened plate\.dxf|not a DXF/);
  check(/^plate\.dxf \(DXF, \d+ bytes\)/.test(await text("#job-file-name")), `the file input opens the DXF: "${await text("#job-file-name")}"`);
  await page.fill("#job-workpiece", JSON.stringify(sheetT));
  await page.selectOption("#job-lead-out", "line");
  const solveReply = page.waitForResponse((r) => new URL(r.url()).pathname === "/solve" && r.request().method() === "POST", { timeout: 60000 });
  await page.click("#solve");
  const reply = await solveReply;
  await waitStatus(/solved|error/, 60000);
  check(/solved/.test(await text("#status")), `the drawing solves: "${await text("#status")}"`);
  const sent = reply.request().postDataJSON();
  check(sent.task && sent.task.drawing && sent.task.drawing.format === "dxf" && sent.task.drawing.content === plate &&
    JSON.stringify(sent.task.workpiece) === JSON.stringify(sheetT) && !("polygon" in sent.task),
  "the request carries task.drawing (the file's text) and task.workpiece instead of the polygon");
  const job = reply.status() === 200 ? await reply.json() : {};
  const kinds = (job.contours || []).map((c) => c.kind);
  check(JSON.stringify(kinds) === JSON.stringify(["hole", "hole", "outer"]), `contours in cut order: ${kinds} (holes before the outer)`);
  const segKinds = new Set(((job.trajectory || {}).segments || []).map((x) => x.kind));
  check(["approach", "cut", "lead_in", "lead_out", "travel"].every((k) => segKinds.has(k)), `segment kinds ${[...segKinds]}`);
  // The panel: the contours numbered in cut order, the drawing and the beam path drawn.
  const summary = await text("#job-summary");
  check(/^1\. hole .* · 2\. hole .* · 3\. outer /.test(summary) && (summary.match(/offset -0\.1 mm/g) || []).length === 2 &&
    /3\. outer [^·]*offset 0\.1 mm/.test(summary), `the summary numbers the contours in cut order: "${summary}"`);
  for (const [id, what, rgb, min] of [
    ["job-drawing", "outer-contour blue", [0x0a, 0x58, 0xca], 150],
    ["job-drawing", "hole red", [0xc6, 0x28, 0x28], 100],
    ["job-path", "cut blue", [0x0a, 0x58, 0xca], 150],
    ["job-path", "lead-in green", [0x2e, 0x9d, 0x43], 6],
    ["job-path", "lead-out amber", [0xb0, 0x6a, 0x00], 3],
    ["job-path", "travel grey", [0x8d, 0x99, 0xa8], 20],
    // The pierce dots and the cut order numbers beside them.
    ["job-path", "cut-order number", [0x17, 0x20, 0x2c], 30],
  ]) {
    const p = await pixels(id, rgb);
    check(p.colored >= min, `${id}: ${p.colored} ${what} pixels`);
  }
  await page.screenshot({ path: join(SHOTS, "viewer-drawing.png"), fullPage: true });
  // Drag and drop: a file dropped on the panel opens like one from the input.
  await page.click("#job-clear");
  check((await text("#job-file-name")).startsWith("No drawing open"), "Back to the polygon closes the drawing");
  const dropped = await page.evaluateHandle((t) => {
    const dt = new DataTransfer();
    dt.items.add(new File([t], "dropped-plate.dxf", { type: "application/dxf" }));
    return dt;
  }, plate);
  await page.dispatchEvent("#drawing-panel", "dragover", { dataTransfer: dropped });
  check(await page.$eval("#drawing-panel", (s) => s.classList.contains("drop-target")), "dragging over the panel marks it as a drop target");
  await page.dispatchEvent("#drawing-panel", "drop", { dataTransfer: dropped });
  await waitStatus(/Opened dropped-plate\.dxf|not a DXF/);
  check(/^dropped-plate\.dxf \(DXF, \d+ bytes\)/.test(await text("#job-file-name")) &&
    !(await page.$eval("#drawing-panel", (s) => s.classList.contains("drop-target"))), `a dropped file opens: "${await text("#job-file-name")}"`);
  await page.click("#job-clear");
  await page.fill("#job-workpiece", "");

  // --- any arm: a preset from GET /robots, the joint sliders, a URDF file ------------------------
  const sliderCount = () => page.$$eval("#joint-sliders input[type=range]", (l) => l.length);
  const shownQ = async () => {
    const m = /q = \[([^\]]*)\]/.exec(await text("#joint-readout"));
    return m ? m[1].split(",").map(Number) : [];
  };
  const { robots } = await (await fetch(new URL("/robots", BASE))).json();
  const options = await page.$$eval("#robot-preset option", (o) => o.map((x) => x.value).filter(Boolean));
  check(JSON.stringify(options) === JSON.stringify(robots.map((r) => r.id)), `the picker offers GET /robots (${options})`);
  for (const [id, dof, methods] of [["panda", 7, ["open_loop", "closed_loop", "nullspace"]], ["ur5e", 6, METHODS]]) {
    await page.selectOption("#robot-preset", id);
    await waitStatus(/press Solve|error/, 60000);
    check(/task: a 60 mm square/.test(await text("#status")), `${id}: a task within reach ("${await text("#status")}")`);
    check((await sliderCount()) === dof, `${id}: ${await sliderCount()} joint sliders`);
    const limits = robots.find((r) => r.id === id).robot.joint_limits;
    const ranges = await page.$$eval("#joint-sliders input[type=range]", (l) => l.map((x) => [Number(x.min), Number(x.max)]));
    check(JSON.stringify(ranges) === JSON.stringify(limits), `${id}: the sliders span the joint limits`);
    check((await page.isDisabled("#method-analytic")) === (dof !== 6), `${id}: analytic ${dof === 6 ? "offered" : "off (not six joints)"}`);
    await page.click("#solve");
    await waitStatus(/solved|error/, 60000);
    check(new RegExp(`${methods.length} methods`).test(await text("#status")), `${id} solved: "${await text("#status")}"`);
    // Every method plays back: the arm is drawn at a later point with that method's joints.
    for (const m of methods) {
      await page.selectOption("#method-select", m);
      await page.fill("#timeline", "150");
      await page.dispatchEvent("#timeline", "input");
      await frame();
      const q = await shownQ();
      const links = await pixels("arm-view", [0x34, 0x49, 0x5e]);
      check(q.length === dof && links.colored >= 100, `${id} ${m} at point 150: ${q.length} joint values, ${links.colored} link pixels`);
    }
    // The sliders follow the shown point and jog the arm.
    await frame();
    const before = await armHash();
    const values = await page.$$eval("#joint-sliders output", (l) => l.map((o) => Number(o.textContent)));
    const q = await shownQ();
    check(values.length === dof && values.every((v, i) => Math.abs(v - q[i]) < 1e-3), `${id}: the sliders show the point's joints`);
    await page.fill("#joint-slider-0", String((limits[0][0] + limits[0][1]) / 2 + 0.5));
    await page.dispatchEvent("#joint-slider-0", "input");
    await frame();
    check((await armHash()) !== before && !(await page.isDisabled("#jog-off")), `${id}: a slider jogs the arm`);
    await page.click("#jog-off");
    await frame();
    check((await armHash()) === before, `${id}: back to the result`);
  }
  // A URDF file: several leaves without tip_link are the server's error, named; with it, a solve.
  const { readFileSync } = await import("node:fs");
  const ur5 = JSON.parse(readFileSync(new URL("../fixtures/urdf_fk.json", import.meta.url), "utf8")).urdf.find((r) => r.name === "ur5");
  await page.fill("#urdf-tip-link", "");
  await page.setInputFiles("#urdf-file", { name: "ur5.urdf", mimeType: "text/xml", buffer: Buffer.from(ur5.urdf) });
  await waitStatus(/rejects|press Solve/, 60000);
  check(/rejects it — robot\.tip_link: .*several leaf links.*tool0/.test(await text("#status")), `a URDF with several leaves: "${await text("#status")}"`);
  await page.fill("#urdf-tip-link", "tool0");
  await page.dispatchEvent("#urdf-tip-link", "change");
  await page.waitForFunction(() => /6 joints \(shoulder_pan_joint/.test(document.getElementById("robot-model").textContent));
  check(JSON.parse(await page.inputValue("#robot-json")).tip_link === "tool0", "tip_link goes into the robot JSON");
  check((await page.$eval("#joint-sliders label", (l) => l.textContent)).startsWith("shoulder_pan_joint"), "the sliders carry the URDF's joint names");
  await page.click("#fit-task");
  await waitStatus(/press Solve|error|No task/, 60000);
  await page.click("#solve");
  await waitStatus(/solved|error/, 60000);
  check(/4 methods/.test(await text("#status")), `the URDF arm solved: "${await text("#status")}"`);
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: join(SHOTS, "viewer-urdf.png") });

  // --- a panel added by a module lands in the panels' column --------------------------------
  const box = await page.evaluate(async () => {
    const { addPanel } = await import("/js/dom.js");
    const section = addPanel("probe-panel", "Probe");
    const r = (el) => { const b = el.getBoundingClientRect(); return { x: b.x, w: b.width, top: b.top }; };
    return { probe: r(section), results: r(document.querySelector(".results")), form: r(document.getElementById("request-form")),
      title: document.getElementById("probe-panel-title").textContent };
  });
  check(box.title === "Probe" && box.probe.x === box.results.x && box.probe.w === box.results.w &&
    box.probe.x > box.form.x + box.form.w && box.probe.top > box.results.top, `addPanel puts a panel under the results (${JSON.stringify(box)})`);

  check(pageErrors.length === 0, `no page errors (${pageErrors.join("; ")})`);
  check(failedRequests.length === 0, `no request failed (${failedRequests.join("; ")})`);
  // The expected 422 responses (the bowtie polygon, the URDF without its tip_link) are logged by
  // Chromium as console errors; nothing else.
  const unexpected = consoleErrors.filter((m) => !/status of 422/.test(m));
  check(unexpected.length === 0, `no unexpected console errors (${unexpected.join("; ")})`);
} catch (e) {
  failures.push(`exception: ${e.stack || e}`);
  console.error(e);
} finally {
  await context.close();
  rmSync(profile, { recursive: true, force: true });
}

if (failures.length) {
  console.error(`\n${failures.length} check(s) failed:\n  ${failures.join("\n  ")}`);
  process.exit(1);
}
log("\nall checks passed");
