// Walker page check in headless Chromium: the shipped policy loads and walks, Train produces
// iterations from the worker, a corrupt policy file is refused, and frame times are measured.
// Usage: node tests/walker_page.mjs SITE_DIR [SECONDS_OF_TRAINING]
import { serve, launch } from "./smoke.mjs";
import { readFile } from "node:fs/promises";

const dir = process.argv[2] || "site";
const trainSeconds = Number(process.argv[3] || 60);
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
  const saved = await readFile(await download.path(), "utf8");
  const kind = JSON.parse(saved).kind;
  await page.setInputFiles("#load", { name: "round-trip.json", mimeType: "application/json", buffer: Buffer.from(saved) });
  await page.waitForFunction(() => /Loaded round-trip\.json/.test(document.getElementById("how").textContent), null, { timeout: 10000 })
    .catch(() => problems.push("a saved policy did not load back: " + kind));
  console.log("save/load:", kind, "→", (await page.textContent("#how")).slice(0, 80));
}

await page.waitForTimeout(3000);
const idle = await page.textContent("#measured");
console.log("idle:", idle);

await page.click("#train");
const t0 = Date.now();
const its = [];
page.on("console", (m) => { if (m.type() === "log" && m.text().startsWith("iteration")) its.push(m.text()); });
await page.waitForTimeout(trainSeconds * 1000);
const how = await page.textContent("#how");
const update = await page.textContent("#update");
const measured = await page.textContent("#measured");
console.log(`after ${(Date.now() - t0) / 1000} s of training: ${how}`);
console.log(update);
console.log(measured);
// Seed 1 in the browser must retrace the native seed-1 run bit for bit (same code, same seeds):
// compare the mean return of every iteration with the native CSV.
const browser_returns = await page.evaluate(() => window.walkerHistory.map((s) => s.mean_return));
const csv = (await readFile(new URL("../www/assets/walker-train-seed1.csv", import.meta.url), "utf8")).trim().split("\n");
const cols = csv[0].split(",");
const native = csv.slice(1).map((l) => Number(l.split(",")[cols.indexOf("mean_return")]));
const n = Math.min(native.length, browser_returns.length);
let same = 0;
for (let i = 0; i < n; i++) if (native[i] === browser_returns[i]) same++; else { problems.push(`iteration ${i + 1}: native mean return ${native[i]} vs browser ${browser_returns[i]}`); break; }
console.log(`native vs browser: ${same}/${n} iterations with identical mean return`);
if (n < 3) problems.push(`only ${n} training iterations to compare with the native run`);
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
await page.screenshot({ path: "/tmp/walker-page.png", fullPage: true });
if (!/iteration \d+/.test(how)) problems.push("no training iteration arrived: " + how);
await browser.close();
server.close();
if (problems.length) { console.error(problems.join("\n")); process.exit(1); }
console.log("walker page OK");
