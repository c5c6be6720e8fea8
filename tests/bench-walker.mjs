// Walker benchmark in headless Chromium: throughput in a Web Worker, then for each seed how long
// the page's own Train button takes to produce a policy that walks (5 evaluation episodes of 20 s,
// mean distance >= 10 m, no fall), with main-thread frame times and memory along the way.
// Usage: node tests/bench-walker.mjs SITE_DIR [--seeds 1,2,3,4,5] [--budget 300] [--minutes 0]
// --minutes M instead trains seed 1 for M minutes and reports memory over time;
// --throughput-only stops after the worker throughput.
import { serve, launch } from "./smoke.mjs";

const args = process.argv.slice(2);
const dir = args[0] && !args[0].startsWith("--") ? args[0] : "site";
const opt = (name, dflt) => {
  const i = args.indexOf("--" + name);
  return i >= 0 ? args[i + 1] : dflt;
};
const seeds = opt("seeds", "1,2,3,4,5").split(",").map(Number);
const budget = Number(opt("budget", 300)); // seconds of training allowed per seed
const minutes = Number(opt("minutes", 0));
const throughputOnly = args.includes("--throughput-only");

const server = await serve(dir);
const base = `http://127.0.0.1:${server.address().port}/`;
const browser = await launch();
const problems = [];
const p95 = (xs) => xs.slice().sort((a, b) => a - b)[Math.floor(0.95 * (xs.length - 1))];

async function open() {
  const page = await browser.newPage();
  page.on("console", (m) => { if (m.type() === "error") problems.push("console: " + m.text()); });
  page.on("pageerror", (e) => problems.push("exception: " + e.message));
  await page.goto(base + "walker.html", { waitUntil: "load" });
  await page.evaluate(() => localStorage.clear());
  await page.waitForFunction(() => window.walkerProbe, null, { timeout: 30000 });
  return page;
}

// 1. Throughput of environment + policy inside a module worker, as training runs it.
{
  const page = await open();
  const t = await page.evaluate(async (pkg) => {
    const src = `import init, { walker_throughput } from "${pkg}gae_walker.js";
      await init({ module_or_path: "${pkg}gae_walker_bg.wasm" });
      // V8 tiers hot wasm functions up lazily: run one full round first, then report the
      // median of three.
      walker_throughput(30000);
      const runs = [0, 1, 2].map(() => JSON.parse(walker_throughput(30000)));
      const mid = (k) => runs.map((r) => r[k]).sort((a, b) => a - b)[1];
      postMessage({ env_steps_per_s: mid("env_steps_per_s"), physics_steps_per_s: mid("physics_steps_per_s"), policy_steps_per_s: mid("policy_steps_per_s") });`;
    const w = new Worker(URL.createObjectURL(new Blob([src], { type: "text/javascript" })), { type: "module" });
    return await new Promise((ok, fail) => { w.onmessage = (e) => ok(e.data); w.onerror = (e) => fail(e.message); });
  }, base + "pkg/");
  console.log(`worker throughput (median of 3 × 30,000 control steps after a warm-up round): env alone ` +
    `${Math.round(t.env_steps_per_s)} control steps/s (${Math.round(t.physics_steps_per_s)} physics steps/s); ` +
    `env + policy + value ${Math.round(t.policy_steps_per_s)} control steps/s (${Math.round(2 * t.policy_steps_per_s)} physics steps/s at 2 per action)`);
  await page.close();
}

async function train(page, seed) {
  await page.fill("#seed", String(seed));
  await page.click("#reset");
  await page.waitForFunction(() => /New run/.test(document.getElementById("update").textContent));
  await page.click("#train");
  return Date.now();
}

async function memory(page, cdp) {
  const { metrics } = await cdp.send("Performance.getMetrics");
  const heap = metrics.find((m) => m.name === "JSHeapUsedSize").value;
  const probe = await page.evaluate(() => ({
    pageWasm: window.walkerProbe.pageWasmMemory(),
    workerWasm: window.walkerProbe.workerMemory.at(-1) || 0,
  }));
  return { heap, ...probe, total: heap + probe.pageWasm + probe.workerWasm };
}

if (throughputOnly) {
  // nothing more
} else if (minutes > 0) {
  // 2b. Memory over a long run.
  const page = await open();
  const cdp = await page.context().newCDPSession(page);
  await cdp.send("Performance.enable");
  const t0 = await train(page, seeds[0]);
  const rows = [];
  for (let m = 1; m <= minutes; m++) {
    await page.waitForTimeout(60000);
    const mem = await memory(page, cdp);
    // The page thins its history on long runs, so read the iteration, not the length.
    const its = await page.evaluate(() => (window.walkerHistory.at(-1) || { iteration: 0 }).iteration);
    rows.push(mem);
    console.log(`minute ${m}: iteration ${its}, JS heap ${(mem.heap / 1048576).toFixed(1)} MiB, page wasm ${(mem.pageWasm / 1048576).toFixed(1)} MiB, worker wasm ${(mem.workerWasm / 1048576).toFixed(1)} MiB, total ${(mem.total / 1048576).toFixed(1)} MiB`);
  }
  const warm = rows[Math.min(2, rows.length - 1)].total, end = rows.at(-1).total;
  console.log(`memory after warm-up (minute ${Math.min(3, rows.length)}) ${(warm / 1048576).toFixed(1)} MiB, at minute ${minutes} ${(end / 1048576).toFixed(1)} MiB: ${(100 * (end / warm - 1)).toFixed(1)} % growth over ${((Date.now() - t0) / 60000).toFixed(1)} min`);
} else {
  // 2a. Time to walk, seed by seed, from the page's own Train button.
  let walked = 0;
  for (const seed of seeds) {
    const page = await open();
    const t0 = await train(page, seed);
    let seen = 0, result = null;
    while (!result && Date.now() - t0 < budget * 1000) {
      await page.waitForTimeout(500);
      const h = await page.evaluate(() => window.walkerHistory.map((s) => [s.iteration, s.eval_distance, s.eval_fell]));
      for (; seen < h.length; seen++) {
        const [it, dist, fell] = h[seen];
        // One evaluation episode per iteration comes for free; the 5-episode check runs only
        // when that one looks like walking, on the policy snapshot of that moment.
        if (fell || dist < 10) continue;
        const ev = await page.evaluate(async () => {
          const { walker_evaluate } = await import("./pkg/gae_walker.js");
          return JSON.parse(walker_evaluate(window.walkerProbe.policy(), 5));
        });
        if (ev.falls === 0 && ev.mean_distance >= 10) {
          result = { it, secs: (Date.now() - t0) / 1000, dist: ev.mean_distance };
          break;
        }
      }
    }
    const frames = await page.evaluate(() => window.walkerProbe.frameP95.filter((f) => f.training));
    const h = await page.evaluate(() => window.walkerHistory.length);
    const f = frames.length ? `main-thread frame work p95 ${p95(frames.map((x) => x.work)).toFixed(2)} ms, frame-to-frame p95 ${p95(frames.map((x) => x.gap)).toFixed(1)} ms (${frames.length} windows of 600 frames)` : "no frame windows";
    if (result) {
      walked++;
      console.log(`seed ${seed}: walks after iteration ${result.it}, ${result.secs.toFixed(0)} s of in-browser training (5 × 20 s: mean ${result.dist.toFixed(1)} m, no falls); ${f}`);
    } else {
      console.log(`seed ${seed}: not walking within ${budget} s (${h} iterations); ${f}`);
    }
    await page.close();
  }
  console.log(`walked within ${budget} s: ${walked} of ${seeds.length} seeds`);
}
await browser.close();
server.close();
if (problems.length) { console.error(problems.join("\n")); process.exit(1); }
