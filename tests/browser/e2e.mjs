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
// What it checks, with the real server: the page loads its defaults; a solve streamed through
// the WebSocket (the Stream button) advances step by step and ends with "done" after 300 steps;
// the method table shows the numbers POST /solve {} returns (position_error.max and
// manipulability.mean per method, relative 1e-9; elapsed_us differs between runs and is not
// compared); the plots and the arm view were drawn (pixels in the methods' colours); the
// joint_limits objective brings its own k0; a self-intersecting polygon shows the server's 422
// with the offending field, from POST /solve and from the stream; no page error, and the page
// fits a 375 px phone screen. Screenshots: viewer.png (1280×800, full page), viewer-375.png,
// viewer-error.png. Exit code 0 when everything holds, 1 with the failures listed otherwise.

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

try {
  const page = context.pages()[0] || (await context.newPage());
  page.setDefaultTimeout(30000);
  page.on("pageerror", (e) => { pageErrors.push(e.message); log("page error:", e.message); });
  page.on("console", (m) => {
    if (m.type() === "error") { consoleErrors.push(m.text()); log("console error:", m.text()); }
  });
  const text = (sel) => page.textContent(sel).then((t) => (t || "").trim());
  const waitStatus = (re, timeout) => page.waitForFunction(
    (src) => new RegExp(src).test(document.getElementById("status").textContent), re.source, { timeout });

  // --- load -------------------------------------------------------------------------------
  await page.goto(BASE);
  await waitStatus(/ready|failed/);
  check((await text("#status")).includes("Defaults loaded"), `defaults loaded (status: "${await text("#status")}")`);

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

  // --- a self-intersecting polygon: the server's 422, visible -------------------------------
  // (100, 50), (160, 50), (100, −50), (160, −50): edges 1→2 and 3→0 cross.
  await page.fill("#vertex-2-x", "100");
  await page.fill("#vertex-3-x", "160");
  await page.click("#solve");
  await waitStatus(/error|solved/);
  let st = await text("#status"), errs = await text("#status-errors");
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

  check(pageErrors.length === 0, `no page errors (${pageErrors.join("; ")})`);
  // The two expected 422 responses are logged by Chromium as console errors; nothing else.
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
