// Walker page check in headless Chromium: the shipped torque policy loads, Train produces
// iterations from the worker that match the native run bit for bit, corrupt and wrong-task
// policy files are refused, Pause→Train cannot start a second loop, a push is applied, the λ
// race runs two workers, worker failures show an error, frame times are measured, and with
// prefers-reduced-motion the replay starts paused until Play is pressed. Then the bugs of issue
// 18: blocked storage, Reset during training and during a race, a task change mid-iteration,
// and the download's blob URL revoked at once. Last, the quadruped and getting-up tasks (issue 17).
// Usage: node tests/walker_page.mjs SITE_DIR
//
// The browser trains until it has the first COMPARED iterations of the native seed-1 record, however
// long that takes here: a timed wait compared only what a slow machine reached, and a difference
// at iteration 41 went unseen on machines that stopped at 35.
import { serve, launch, downloadText } from "./smoke.mjs";
import { readFile } from "node:fs/promises";

const dir = process.argv[2] || "site";
const server = await serve(dir);
const url = `http://127.0.0.1:${server.address().port}/walker.html`;
const browser = await launch();
const page = await browser.newPage({ acceptDownloads: true });
const problems = [];
page.on("console", (m) => { if (m.type() === "error") problems.push("console: " + m.text()); });
page.on("pageerror", (e) => problems.push("exception: " + e.message));
page.on("response", (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
await page.goto(url, { waitUntil: "load" });
await page.waitForFunction(() => /Shipped policy|Last policy/.test(document.getElementById("how").textContent), null, { timeout: 30000 });
console.log("policy:", await page.textContent("#how"));
if ((await page.inputValue("#task")) !== "torque") problems.push("the default task is not the torque task");
if (!/torque task/.test(await page.textContent("#how"))) problems.push("the shipped policy is not a torque policy");
// The form's numbers come from the Rust settings.
const form = await page.evaluate(() => ["gamma", "lambda", "max_kl", "batch"].map((id) => {
  const e = document.getElementById(id); return [id, e.min, e.max, e.value];
}));
console.log("form from the Rust settings:", JSON.stringify(form));
if (form.some(([, min, max, v]) => min === "" || max === "" || v === "")) problems.push("form ranges not set: " + JSON.stringify(form));
// The prose's numbers come from the walker module too: every placeholder is filled.
const facts = await page.evaluate(() => [...document.querySelectorAll("[data-fact], [data-about], [data-walk-test], [data-race-lambda], [data-setting], [data-hidden]")]
  .map((e) => [Object.keys(e.dataset)[0] + "=" + Object.values(e.dataset)[0], e.textContent.trim()]));
const unfilled = facts.filter(([, t]) => t === "" || t === "–" || /undefined|NaN/.test(t));
console.log(`prose from the walker module: ${facts.length} numbers and phrases filled, e.g. ${facts.slice(0, 4).map(([k, t]) => `${k} "${t.slice(0, 20)}"`).join(", ")}`);
if (facts.length < 30 || unfilled.length) problems.push("prose placeholders not filled: " + JSON.stringify(unfilled) + ` (${facts.length} in all)`);

// A PD-target policy offered to the torque task is refused, saying why.
{
  await page.evaluate(() => { document.getElementById("note").textContent = ""; });
  const msg = await offered(page, "walker-policy-pd.json");
  if (!/refused/.test(msg) || !/pd-target task/.test(msg)) problems.push("a PD policy was not refused by the torque task: " + msg);
  console.log("wrong task:", msg.slice(0, 160));
  await page.evaluate(() => { document.getElementById("note").textContent = ""; });
}

// A quadruped policy offered to the torque task is refused too: another body.
{
  const msg = await offered(page, "walker-policy-quadruped.json");
  if (!/refused/.test(msg) || !/quadruped/.test(msg) || !/different body/.test(msg)) problems.push("a quadruped policy was not refused by the torque task: " + msg);
  console.log("wrong body:", msg.slice(0, 160));
  await page.evaluate(() => { document.getElementById("note").textContent = ""; });
}

// A push: drag forward on the walker.
{
  const box = await page.locator("#stage").boundingBox();
  const y = box.y + box.height * 0.45, x = box.x + box.width / 2;
  await page.mouse.move(x, y); await page.mouse.down(); await page.mouse.move(x + 60, y); await page.mouse.up();
  await page.waitForTimeout(100);
  const g = await page.textContent("#gait");
  if (!/pushed with/.test(g)) problems.push("a drag on the walker did not push it: " + g);
  console.log("push:", g);
}

// Physics alone: the browser's torso trajectory against the native one (cargo test writes it).
try {
  const native = (await readFile(new URL("../target/walker-fingerprint-native.txt", import.meta.url), "utf8")).split(" ");
  const web = (await page.evaluate(async () => (await import("./pkg/gae_walker.js")).walker_fingerprint(7, 60))).split(" ");
  const first = native.findIndex((v, i) => v !== web[i]);
  if (first < 0 && native.length === web.length) console.log(`physics: native and browser trajectories identical over ${native.length} steps`);
  else problems.push(`physics: native and browser trajectories first differ at control step ${first + 1}`);
} catch (e) {
  // No silent skip: the native fingerprint comes from `cargo test`, which runs first.
  problems.push("physics comparison could not run: " + e.message);
}

// Refuse a corrupt file and keep the current policy.
await page.setInputFiles("#load", { name: "bad.json", mimeType: "application/json", buffer: Buffer.from('{"kind": "gae-explained/walker-policy", "format": 1, "agent": ') });
// The page reads the file asynchronously: wait for its verdict rather than racing it.
await page.waitForFunction(() => document.getElementById("note").textContent !== "", null, { timeout: 10000 }).catch(() => {});
const refused = await page.textContent("#note");
if (!/refused/.test(refused)) problems.push("corrupt file not refused: " + refused);
console.log("corrupt file:", refused);

// Save and load round-trip: the downloaded file loads back and names itself.
{
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#save")]);
  const saved = await downloadText(download);
  const kind = JSON.parse(saved).kind;
  await page.setInputFiles("#load", { name: "round-trip.json", mimeType: "application/json", buffer: Buffer.from(saved) });
  await page.waitForFunction(() => /Loaded round-trip\.json/.test(document.getElementById("how").textContent), null, { timeout: 10000 })
    .catch(() => problems.push("a saved policy did not load back: " + kind));
  console.log("save/load:", kind, "→", (await page.textContent("#how")).slice(0, 80));
}

await page.waitForTimeout(3000);
const idle = await page.textContent("#measured");
console.log("idle:", idle);

// The native seed-1 record (`walker train --seed 1`, run until it walks): its first COMPARED
// iterations, about 40 s of training here.
const COMPARED = 80;
const csv = (await readFile(new URL("../www/assets/walker-train-seed1.csv", import.meta.url), "utf8")).trim().split("\n");
const cols = csv[0].split(",");
const native = csv.slice(1, 1 + COMPARED).map((l) => Number(l.split(",")[cols.indexOf("mean_return")]));
await page.waitForFunction(() => !document.getElementById("train").disabled, null, { timeout: 30000 });
// Two workers share each batch (the learner and one collector); 1 and 3 are checked below.
await page.fill("#collectors", "2");
await page.dispatchEvent("#collectors", "change");
await page.click("#train");
const t0 = Date.now();
const its = [];
page.on("console", (m) => { if (m.type() === "log" && m.text().startsWith("iteration")) its.push(m.text()); });
await page.waitForFunction((n) => window.walkerHistory.length >= n, native.length, { timeout: 300000, polling: 250 })
  .catch(() => problems.push(`the browser did not reach ${native.length} training iterations within 300 s`));
const how = await page.textContent("#how");
const update = await page.textContent("#update");
const measured = await page.textContent("#measured");
console.log(`after ${(Date.now() - t0) / 1000} s of training: ${how}`);
console.log(update);
console.log(measured);
// Seed 1 in the browser must retrace the native seed-1 run bit for bit (same code, same seeds):
// compare the mean return of every iteration with the native CSV.
const browser_returns = await page.evaluate(() => window.walkerHistory.map((s) => s.mean_return));
const n = Math.min(native.length, browser_returns.length);
let same = 0;
for (let i = 0; i < n; i++) if (native[i] === browser_returns[i]) same++; else { problems.push(`iteration ${i + 1}: native mean return ${native[i]} vs browser ${browser_returns[i]}`); break; }
console.log(`native vs browser: ${same}/${n} iterations with identical mean return`);
if (n < native.length) problems.push(`only ${n} of the native record's ${native.length} iterations compared`);
const workersLine = await page.textContent("#workers");
console.log("workers:", workersLine);
if (!/^2 workers collecting/.test(workersLine)) problems.push("the page does not say that 2 workers collect: " + workersLine);
// The same run with 1 and with 3 collecting workers: the same bits as the native record. The
// evaluation episode after each step ran on the collector (one iteration late) with 2 and 3
// workers and on the learner with 1: the same distances, each on its own iteration.
const FIRST = 12;
const evaluations = async () => page.evaluate((k) => window.walkerHistory.slice(0, k).map((s) => `${s.eval_distance}/${s.eval_fell}`), FIRST);
const evaluatedBy2 = await evaluations();
if (new Set(evaluatedBy2).size < FIRST / 2) problems.push("the evaluation distances barely change over the first iterations: " + evaluatedBy2.join(" "));
for (const workers of [1, 3]) {
  await page.fill("#collectors", String(workers));
  await page.dispatchEvent("#collectors", "change");
  await page.click("#reset");
  // With 3 workers the collector's first evaluation order is spoilt: it refuses it, and the
  // learner evaluates that policy itself, to the same numbers.
  if (workers === 3) await page.evaluate(() => window.walkerProbe.spoilEvaluation());
  await page.click("#train");
  await page.waitForFunction((k) => window.walkerHistory.length >= k, FIRST, { timeout: 120000 })
    .catch(() => problems.push(`with ${workers} workers the browser did not reach ${FIRST} iterations within 120 s`));
  const got = await page.evaluate((k) => window.walkerHistory.slice(0, k).map((s) => s.mean_return), FIRST);
  const same = got.filter((v, i) => v === native[i]).length;
  console.log(`${workers} worker(s) collecting: ${same}/${FIRST} iterations identical to the native record (${await page.textContent("#workers")})`);
  if (same !== FIRST) problems.push(`with ${workers} collecting workers only ${same} of the first ${FIRST} iterations match the native record`);
  const evaluated = await evaluations();
  const alike = evaluated.filter((e, i) => e === evaluatedBy2[i]).length;
  const recovered = (await page.evaluate(() => window.walkerProbe.phases()))?.recovered;
  console.log(`${workers} worker(s) collecting: ${alike}/${FIRST} evaluation episodes identical to the 2-worker run's; evaluations a collector failed, run by the learner: ${recovered}`);
  if (workers === 3 && recovered !== 1) problems.push(`with 3 workers the spoilt evaluation order was not run by the learner (recovered: ${recovered})`);
  if (alike !== FIRST) problems.push(`with ${workers} workers the evaluation episodes differ from the 2-worker run's: ${evaluated.join(" ")} vs ${evaluatedBy2.join(" ")}`);
}
// A NaN injected into the next batch: that batch is discarded, counted on screen, and
// training goes on (after the comparison above, since it changes the run from here on).
{
  const before = await page.evaluate(() => window.walkerHistory.at(-1).iteration);
  await page.click("#fault");
  await page.waitForFunction(() => /batches discarded for NaN\/inf: [1-9]/.test(document.getElementById("update").textContent), null, { timeout: 20000 })
    .catch(() => problems.push("an injected NaN was not reported as a discarded batch"));
  await page.waitForFunction((b) => window.walkerHistory.at(-1).iteration >= b + 3, before, { timeout: 20000 })
    .catch(() => problems.push("training did not go on after the injected NaN"));
  const line = (await page.textContent("#update")).split("\n").find((l) => l.startsWith("batches discarded"));
  console.log("fault:", line);
}
// Pause then Train at once: one training loop afterwards (every report from one generation).
{
  await page.click("#pause");
  await page.click("#train");
  const n0 = await page.evaluate(() => window.walkerHistory.length);
  await page.waitForFunction((n) => window.walkerHistory.length >= n + 4, n0, { timeout: 30000 })
    .catch(() => problems.push("training did not resume after Pause→Train"));
  const gens = (await page.evaluate(() => window.walkerProbe.generations())).slice(-3);
  if (new Set(gens).size !== 1) problems.push("more than one training loop after Pause→Train: generations " + gens);
  console.log("pause→train: last reports from generation(s)", [...new Set(gens)].join(", "));
}
// An exception inside the worker shows an error and leaves Train usable.
{
  await page.evaluate(() => window.walkerProbe.throwInWorker());
  await page.waitForFunction(() => /injected worker fault/.test(document.getElementById("note").textContent), null, { timeout: 10000 })
    .catch(() => problems.push("an exception in the worker was not shown"));
  const t = await page.textContent("#note");
  console.log("worker exception:", t);
  if (await page.isDisabled("#train")) problems.push("Train is dead after a worker exception");
}
// The λ race: two workers, each reporting iterations.
{
  // An out-of-range λ is clamped, with a message saying so.
  await page.fill("#race-lambda-b", "1.5");
  await page.click("#race-start");
  await page.waitForFunction(() => /outside/.test(document.getElementById("race-note").textContent), null, { timeout: 20000 })
    .catch(() => problems.push("an out-of-range race λ was not reported"));
  console.log("race clamp:", await page.textContent("#race-note"));
  await page.waitForFunction(() => window.walkerProbe.race().every((l) => l.history.length >= 2), null, { timeout: 60000 })
    .catch(() => problems.push("the race workers did not both report iterations"));
  const st = [await page.textContent("#race-status-a"), await page.textContent("#race-status-b")];
  console.log("race:", st.join(" | "));
  if (!st.every((x) => /iteration \d+/.test(x))) problems.push("race status missing: " + st);
  await page.waitForTimeout(2500);
  await page.screenshot({ path: "/tmp/walker-page.png", fullPage: true });
  await page.click("#race-stop");
}
// A worker that cannot load shows an error instead of a dead button.
{
  const p2 = await browser.newPage();
  await p2.route("**/walker-worker.js", (r) => r.fulfill({ status: 200, contentType: "text/javascript", body: "throw new Error('broken worker script');" }));
  await p2.goto(url, { waitUntil: "load" });
  await p2.waitForFunction(() => /cannot train/.test(document.getElementById("note").textContent), null, { timeout: 20000 })
    .catch(() => problems.push("a worker that fails to load did not show an error"));
  console.log("broken worker:", (await p2.textContent("#note")).slice(0, 160));
  await p2.close();
}
// Race workers that cannot load: the race says so and Start race works again, and once the
// worker script is back a second press starts a race that trains.
{
  const p4 = await browser.newPage();
  p4.on("pageerror", (e) => problems.push("race fault page exception: " + e.message));
  let served = 0;
  // Interception turns the HTTP cache off, so every worker's script passes through here: the
  // main trainer's (the first) loads, the two racers' fail.
  await p4.route("**/walker-worker.js", (r) => (++served === 1 || served > 3 ? r.continue()
    : r.fulfill({ status: 200, contentType: "text/javascript", body: "throw new Error('broken race worker');" })));
  await p4.goto(url, { waitUntil: "load" });
  await p4.waitForFunction(() => !document.getElementById("race-start").disabled, null, { timeout: 30000 });
  await p4.click("#race-start");
  await p4.waitForFunction(() => /race stopped/.test(document.getElementById("race-note").textContent) && !document.getElementById("race-start").disabled, null, { timeout: 20000 })
    .catch(() => problems.push("a race worker that fails to load left no message or a dead Start race button"));
  console.log("broken race worker:", (await p4.textContent("#race-note")).slice(0, 160));
  await p4.click("#race-start");
  await p4.waitForFunction(() => window.walkerProbe.race().every((l) => l.history.length >= 1), null, { timeout: 60000 })
    .catch(() => problems.push("after a failed start, Start race did not start a race that trains"));
  console.log("race after the failed start:", await p4.textContent("#race-status-a"), `(${served} worker scripts requested)`);
  await p4.close();
}
// prefers-reduced-motion: the replay starts paused, says why, and plays only when asked.
{
  const ctx = await browser.newContext({ reducedMotion: "reduce" });
  const p3 = await ctx.newPage();
  await p3.goto(url, { waitUntil: "load" });
  await p3.waitForFunction(() => /Shipped policy|Last policy/.test(document.getElementById("how").textContent), null, { timeout: 30000 });
  const before = await p3.evaluate(() => window.walkerProbe.replay());
  await p3.waitForTimeout(1500);
  const still = await p3.evaluate(() => window.walkerProbe.replay());
  const note = await p3.isVisible("#motion-note") ? await p3.textContent("#motion-note") : "";
  const label = await p3.textContent("#play");
  if (still.playing || still.time !== before.time || still.time !== 0) problems.push(`reduced motion: the replay moved (${JSON.stringify(before)} → ${JSON.stringify(still)})`);
  if (!/reduced motion/.test(note)) problems.push("reduced motion: no note says why the replay is paused");
  if (!(await p3.isVisible("#play")) || !/Play/.test(label)) problems.push(`reduced motion: no visible Play control (button reads "${label}")`);
  await p3.click("#play");
  await p3.waitForTimeout(1000);
  const played = await p3.evaluate(() => window.walkerProbe.replay());
  if (!(played.time > 0.5)) problems.push(`reduced motion: Play did not start the replay (${JSON.stringify(played)})`);
  console.log(`reduced motion: replay time ${before.time} s → ${still.time} s after 1.5 s paused ("${label}" shown); ${played.time.toFixed(2)} s 1 s after Play`);
  await ctx.close();
}
// Without the preference, the replay plays from the start.
{
  const r = await page.evaluate(() => window.walkerProbe.replay());
  if (!r.playing) problems.push("the replay is paused without prefers-reduced-motion");
}
if (!/iteration \d+/.test(how)) problems.push("no training iteration arrived: " + how);

// A fresh page of its own (a new browser context: its own storage), ready to train.
async function freshPage(init) {
  const p = await browser.newPage({ acceptDownloads: true });
  p.on("pageerror", (e) => problems.push("exception: " + e.message));
  if (init) await p.addInitScript(init);
  await p.goto(url, { waitUntil: "load" });
  await p.waitForFunction(() => /Shipped policy|Last policy|could not start/.test(document.getElementById("how").textContent), null, { timeout: 30000 });
  return p;
}
// Runs `act` in the page 100 ms after the next report of `lane()` arrives, so that the worker is
// inside its next iteration (one takes 160 ms or more) and posts it after `act`.
const midIteration = (p, lane, act) => p.evaluate(([lane, act]) => new Promise((done) => {
  const history = () => new Function("return " + lane)()();
  const n = history().length;
  const tick = () => {
    if (history().length > n) setTimeout(() => { new Function(act)(); done(); }, 100);
    else setTimeout(tick, 0);
  };
  tick();
}), [lane, act]);
const dropped = (p) => p.evaluate(() => (window.walkerProbe.dropped ? window.walkerProbe.dropped() : []));
// Waits (up to 90 s) until lane `i` has dropped a message of an older run; false if it never did.
const untilDropped = (p, i) => p.waitForFunction((i) => window.walkerProbe.dropped()[i] >= 1, i, { timeout: 90000 })
  .then(() => true, () => false);

// Storage blocked (privacy settings, sandboxed frames: every access throws): the page still
// starts, shows the shipped policy and trains.
{
  const p = await freshPage(() => {
    Object.defineProperty(window, "localStorage", { configurable: true, get() { throw new DOMException("storage is blocked", "SecurityError"); } });
  });
  const shown = await p.textContent("#how");
  if (!/Shipped policy/.test(shown)) problems.push("with storage blocked the page does not start: " + shown);
  else {
    await p.waitForFunction(() => !document.getElementById("train").disabled, null, { timeout: 30000 });
    await p.click("#train");
    await p.waitForFunction(() => window.walkerHistory.length >= 1, null, { timeout: 60000 })
      .catch(() => problems.push("with storage blocked, Train produced no iteration"));
  }
  console.log("storage blocked:", shown.slice(0, 80));
  await p.close();
}
// Reset while the worker computes an iteration: that iteration belongs to the old run and must
// not reach the new run's history (nor its player, nor "walked at").
{
  const p = await freshPage();
  await p.waitForFunction(() => !document.getElementById("train").disabled, null, { timeout: 30000 });
  await p.click("#train");
  await p.waitForFunction(() => window.walkerHistory.length >= 1, null, { timeout: 60000 });
  await midIteration(p, "() => window.walkerHistory", 'document.getElementById("reset").click()');
  // The old run's iteration arrives when the worker finishes it: seconds on a loaded machine.
  await untilDropped(p, 0);
  const left = await p.evaluate(() => window.walkerHistory.map((s) => s.iteration));
  if (left.length) problems.push(`after Reset during training, the new run shows iteration(s) ${left} of the old run`);
  const d = await dropped(p);
  if (!left.length && !(d[0] >= 1)) problems.push("Reset during training: the worker was not caught mid-iteration, so nothing was tested");
  console.log(`reset during training: history after reset [${left}], stale messages dropped ${d[0]}`);
  await p.close();
}
// Stop the race and start it again while both racers compute: each new race starts at iteration 1.
{
  const p = await freshPage();
  await p.waitForFunction(() => !document.getElementById("race-start").disabled, null, { timeout: 30000 });
  await p.click("#race-start");
  await p.waitForFunction(() => window.walkerProbe.race().every((l) => l.history.length >= 1), null, { timeout: 90000 });
  await midIteration(p, "() => window.walkerProbe.race()[0].history",
    'document.getElementById("race-stop").click(); document.getElementById("race-start").click()');
  await p.waitForFunction(() => window.walkerProbe.race().every((l) => l.history.length >= 2), null, { timeout: 90000 })
    .catch(() => problems.push("the restarted race did not train"));
  const its = await p.evaluate(() => window.walkerProbe.race().map((l) => l.history.map((s) => s.iteration)));
  if (its.some((h) => h.some((v, i) => v !== i + 1))) problems.push(`a race restarted mid-iteration shows iterations ${JSON.stringify(its)}, not 1, 2, …`);
  const d = await dropped(p);
  console.log(`race restarted mid-iteration: iterations ${JSON.stringify(its)}, stale messages dropped ${d.slice(1)}`);
  await p.close();
}
// A task change while the worker computes a torque iteration: no torque policy may be kept under
// the PD task's key.
{
  const p = await freshPage();
  await p.waitForFunction(() => !document.getElementById("train").disabled, null, { timeout: 30000 });
  await p.click("#train");
  await p.waitForFunction(() => window.walkerHistory.length >= 1, null, { timeout: 60000 });
  await midIteration(p, "() => window.walkerHistory",
    'const t = document.getElementById("task"); t.value = "pd-target"; t.dispatchEvent(new Event("change"))');
  if (!(await untilDropped(p, 0))) problems.push("task change: the worker was not caught mid-iteration, so nothing was tested");
  const saved = await p.evaluate(() => localStorage.getItem("gae-walker-policy-pd-target"));
  const kept = saved ? JSON.parse(saved).env.task : "nothing";
  if (saved && kept !== "pd-target") problems.push(`after a task change, a ${kept} policy was saved under the pd-target task's key`);
  console.log(`task change mid-iteration: the pd-target key holds ${kept}`);
  await p.close();
}
// Save policy: the download's blob URL outlives the click (revoking it at once can cancel the
// download), and the file still downloads.
{
  const p = await freshPage(() => {
    window.revokedUrls = [];
    const revoke = URL.revokeObjectURL.bind(URL);
    URL.revokeObjectURL = (u) => { window.revokedUrls.push(u); revoke(u); };
  });
  const [download, atOnce] = await Promise.all([
    p.waitForEvent("download"),
    p.evaluate(() => { document.getElementById("save").click(); return window.revokedUrls.length; }),
  ]);
  if (atOnce) problems.push("Save policy revokes the download's blob URL in the same task as the click");
  const text = await downloadText(download);
  if (!/walker-policy/.test(text)) problems.push("Save policy downloaded no policy file");
  console.log(`save: ${atOnce} blob URL(s) revoked with the click; downloaded ${text.length} bytes`);
  await p.close();
}
// The mean returns of a native training CSV (`walker … --csv`), the record a browser run must
// repeat bit for bit.
async function nativeReturns(url) {
  const rows = (await readFile(url, "utf8")).trim().split("\n");
  const at = rows[0].split(",").indexOf("mean_return");
  return rows.slice(1).map((l) => Number(l.split(",")[at]));
}
// Trains `label` on page `p` from Reset with 2 and then 3 workers, checking the first
// iterations' returns against `native`.
async function matchesNative(p, label, native) {
  await p.waitForFunction(() => !document.getElementById("train").disabled, null, { timeout: 30000 });
  for (const [workers, FIRST] of [[2, 6], [3, 4]]) {
    await p.fill("#collectors", String(workers));
    await p.dispatchEvent("#collectors", "change");
    await p.click("#reset");
    await p.click("#train");
    await p.waitForFunction((k) => window.walkerHistory.length >= k, FIRST, { timeout: 120000 })
      .catch(() => problems.push(`${label} with ${workers} workers: fewer than ${FIRST} iterations within 120 s`));
    const got = await p.evaluate((k) => window.walkerHistory.slice(0, k).map((s) => s.mean_return), FIRST);
    const same = got.filter((v, i) => v === native[i]).length;
    console.log(`${label}, ${workers} worker(s) collecting: ${same}/${FIRST} iterations identical to the native record; ${(await p.textContent("#update")).split("\n").at(-1)}`);
    if (same !== FIRST) problems.push(`${label} with ${workers} workers: only ${same} of the first ${FIRST} iterations match the native record (${got} vs ${native.slice(0, FIRST)})`);
  }
  await p.click("#pause");
}
// Offers page `p` the policy file `asset` of another task; resolves with the note it shows.
async function offered(p, asset) {
  const file = await readFile(new URL("../www/assets/" + asset, import.meta.url));
  await p.setInputFiles("#load", { name: asset, mimeType: "application/json", buffer: file });
  await p.waitForFunction(() => document.getElementById("note").textContent !== "", null, { timeout: 10000 }).catch(() => {});
  return p.textContent("#note");
}
// The quadruped: picked in the task selector it loads its shipped policy, shows its own words
// and no biped gait measures, refuses a biped policy, and trains in the workers to the bits of
// the native record (`walker quadruped --seed 1 --csv`), with 2 and with 3 workers; its physics
// alone matches the native trajectory (`cargo test` writes it).
{
  try {
    const native = (await readFile(new URL("../target/quadruped-fingerprint-native.txt", import.meta.url), "utf8")).split(" ");
    const web = (await page.evaluate(async () => (await import("./pkg/gae_walker.js")).quadruped_fingerprint(7, 60))).split(" ");
    const first = native.findIndex((v, i) => v !== web[i]);
    if (first < 0 && native.length === web.length) console.log(`quadruped physics: native and browser trajectories identical over ${native.length} steps`);
    else problems.push(`quadruped physics: native and browser trajectories first differ at control step ${first + 1}`);
  } catch (e) {
    problems.push("quadruped physics comparison could not run: " + e.message);
  }
  const p = await freshPage();
  p.on("console", (m) => { if (m.type() === "error") problems.push("quadruped page console: " + m.text()); });
  await p.selectOption("#task", "quadruped");
  await p.waitForFunction(() => /Shipped policy: native `walker quadruped`/.test(document.getElementById("how").textContent), null, { timeout: 30000 })
    .catch(() => problems.push("the quadruped's shipped policy did not load"));
  console.log("quadruped policy:", (await p.textContent("#how")).slice(0, 160));
  const about = await p.textContent("#task-about");
  if (!/second locomotion task/.test(about)) problems.push("the quadruped's words are not shown: " + about);
  await p.waitForTimeout(1500);
  const gait = await p.textContent("#gait");
  if (!/gait measures n\/a/.test(gait) || /touch-downs/.test(gait)) problems.push("the quadruped shows biped gait measures: " + gait);
  const replay = await p.evaluate(() => window.walkerProbe.replay());
  if (!(replay.time > 0.5)) problems.push("the quadruped's replay does not run: " + JSON.stringify(replay));
  console.log("quadruped replay:", gait.slice(0, 120));
  await p.screenshot({ path: "/tmp/walker-quadruped.png" });
  const refusedBiped = await offered(p, "walker-policy.json");
  if (!/refused/.test(refusedBiped) || !/biped's torque task/.test(refusedBiped)) problems.push("the quadruped did not refuse a biped policy: " + refusedBiped);
  console.log("quadruped, biped file:", refusedBiped.slice(0, 160));
  await matchesNative(p, "quadruped", await nativeReturns(new URL("../www/assets/walker-train-quadruped-seed1.csv", import.meta.url)));
  const saved = await p.evaluate(() => localStorage.getItem("gae-walker-policy-quadruped"));
  const body = saved ? JSON.parse(saved).body : "nothing";
  if (body !== "quadruped") problems.push(`the quadruped's training saved a ${body} policy under its key`);
  await p.close();
}
// Getting up: picked in the task selector it loads its shipped policy, names the humanoid,
// reports the head against the standing line (not distance or gait), refuses a quadruped
// policy, and trains in the workers to the bits of the native record
// (`walker get-up --seed 1 --iters 8 --csv`, kept in tests/fixtures), with 2 and with 3 workers.
{
  const p = await freshPage();
  p.on("console", (m) => { if (m.type() === "error") problems.push("get-up page console: " + m.text()); });
  await p.selectOption("#task", "get-up");
  await p.waitForFunction(() => /Shipped policy: native `walker get-up`/.test(document.getElementById("how").textContent), null, { timeout: 30000 })
    .catch(() => problems.push("the get-up task's shipped policy did not load"));
  console.log("get-up policy:", (await p.textContent("#how")).slice(0, 200));
  const heading = await p.textContent("h1");
  if (heading !== "A humanoid learns to get up") problems.push("the get-up page's heading reads: " + heading);
  const about = await p.textContent("#task-about");
  if (!/fourth task/.test(about) || !/1,525 iterations/.test(about)) problems.push("the get-up task's words are not shown: " + about);
  // Replayed long enough for the shipped policy to be up (it stands within the 6 s episode).
  await p.waitForFunction(() => /above the line for [1-9]/.test(document.getElementById("gait").textContent), null, { timeout: 20000 })
    .catch(() => problems.push("the get-up replay never shows the head above the standing line"));
  const line = await p.textContent("#gait");
  if (!/head at \d\.\d\d m \(standing line 1\.57 m\)/.test(line) || /touch-downs|gait measures/.test(line)) problems.push("the get-up replay's line reads: " + line);
  console.log("get-up replay:", line.slice(0, 160));
  await p.screenshot({ path: "/tmp/walker-getup.png" });
  const refused = await offered(p, "walker-policy-quadruped.json");
  if (!/refused/.test(refused) || !/quadruped/.test(refused)) problems.push("the get-up task did not refuse a quadruped policy: " + refused);
  console.log("get-up, quadruped file:", refused.slice(0, 160));
  await matchesNative(p, "get-up", await nativeReturns(new URL("./fixtures/getup-train-seed1.csv", import.meta.url)));
  // Nothing went wrong on the way: drawing the curves or the replay would say so here.
  const trouble = await p.evaluate(() => { const n = document.getElementById("note"); return n.hidden ? "" : n.textContent; });
  if (trouble && !/refused/.test(trouble)) problems.push("the get-up page's note reads: " + trouble);
  const update = await p.textContent("#update");
  if (!/head's lowest over its last 2 s \d/.test(update)) problems.push("the get-up update does not report the head: " + update);
  const saved = await p.evaluate(() => localStorage.getItem("gae-walker-policy-get-up"));
  const body = saved ? JSON.parse(saved).body : "nothing";
  if (body !== "humanoid") problems.push(`the get-up training saved a ${body} policy under its key`);
  await p.close();
}
await browser.close();
server.close();
if (problems.length) { console.error(problems.join("\n")); process.exit(1); }
console.log("walker page OK");
