// Walker benchmark in headless Chromium: throughput in a Web Worker, then for each seed how long
// the page's own Train button takes to produce a policy that walks (5 evaluation episodes of 20 s,
// mean distance >= 10 m, no fall), with main-thread frame times and memory along the way.
// Usage: node tests/bench-walker.mjs SITE_DIR [--task torque|pd-target] [--seeds 1,2,3,4,5] [--budget 300] [--minutes 0]
//   [--workers 1,2] [--iterations K] [--still]
// --workers N1,N2,… times each seed once per count of workers collecting its batches (the runs
// are the same bits, so only the clock differs), one count after the other in this run, and
// prints each count's median and its ratio to the first's; --iterations K times the first K
// iterations instead of the walk (a shorter, steadier measure of the same ratio).
// --minutes M instead trains seed 1 for M minutes and reports memory over time;
// --race M instead runs the page's λ race (its default λ pair, seed 1) for M minutes and reports
// main-thread frame times with two workers training, when each racer walked, and memory;
// --throughput-only stops after the worker throughput.
// --still pauses the replay before training, to show how far the page's animation (drawn in
// software by headless Chromium) takes the workers' cores.
import { serve, launch } from "./smoke.mjs";
import { readdirSync, readFileSync } from "node:fs";

const args = process.argv.slice(2);
const dir = args[0] && !args[0].startsWith("--") ? args[0] : "site";
const opt = (name, dflt) => {
  const i = args.indexOf("--" + name);
  return i >= 0 ? args[i + 1] : dflt;
};
const seeds = opt("seeds", "1,2,3,4,5").split(",").map(Number);
const budget = Number(opt("budget", 300)); // seconds of training allowed per seed
const minutes = Number(opt("minutes", 0));
const raceMinutes = Number(opt("race", 0));
const throughputOnly = args.includes("--throughput-only");
const still = args.includes("--still");
const task = opt("task", "torque");
const workerCounts = opt("workers", "").split(",").filter(Boolean).map(Number);
const fixedIterations = Number(opt("iterations", 0));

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

// CPU seconds used so far by every Web Worker thread of this script's browser (Linux: the
// threads are named "DedicatedWorker" in /proc; other browsers on the machine are left out).
// On a machine shared with other work the wall clock also counts the neighbours' time; the
// worker thread's own CPU time does not.
// Playwright starts the browser as a child of this node process.
function ours(pid) {
  for (let p = Number(pid), hops = 0; p > 1 && hops < 8; hops++) {
    if (p === process.pid) return true;
    try { p = Number(readFileSync(`/proc/${p}/stat`, "utf8").split(")").pop().trim().split(/\s+/)[1]); } catch (_) { return false; }
  }
  return false;
}
function workerCpuSeconds() {
  let ticks = 0;
  for (const pid of readdirSync("/proc").filter((d) => /^\d+$/.test(d) && ours(d))) {
    let tids = [];
    try { tids = readdirSync(`/proc/${pid}/task`); } catch (_) { continue; }
    for (const tid of tids) {
      try {
        if (!readFileSync(`/proc/${pid}/task/${tid}/comm`, "utf8").startsWith("DedicatedWorker")) continue;
        const f = readFileSync(`/proc/${pid}/task/${tid}/stat`, "utf8").split(")").pop().trim().split(/\s+/);
        ticks += Number(f[11]) + Number(f[12]);
      } catch (_) { /* thread ended */ }
    }
  }
  return ticks / 100;
}

// 1. Throughput of environment + policy inside a module worker, as training runs it.
{
  const page = await open();
  await page.evaluate(async ([pkg, task]) => {
    const src = `import init, { walker_throughput } from "${pkg}gae_walker.js";
      await init({ module_or_path: "${pkg}gae_walker_bg.wasm" });
      // V8 tiers hot wasm functions up lazily: run one full round first.
      walker_throughput("${task}", 30000);
      postMessage("warm");
      onmessage = () => {
        const t0 = performance.now();
        const runs = [0, 1, 2].map(() => JSON.parse(walker_throughput("${task}", 30000)));
        const wall = (performance.now() - t0) / 1000;
        const mid = (k) => runs.map((r) => r[k]).sort((a, b) => a - b)[1];
        postMessage({ wall, env_steps_per_s: mid("env_steps_per_s"), physics_steps_per_s: mid("physics_steps_per_s"), policy_steps_per_s: mid("policy_steps_per_s") });
      };`;
    const w = new Worker(URL.createObjectURL(new Blob([src], { type: "text/javascript" })), { type: "module" });
    window.__bench = w;
    await new Promise((ok, fail) => { w.onmessage = (e) => ok(e.data); w.onerror = (e) => fail(e.message); });
  }, [base + "pkg/", task]);
  const cpu0 = workerCpuSeconds();
  const t = await page.evaluate(() => new Promise((ok) => { window.__bench.onmessage = (e) => ok(e.data); window.__bench.postMessage("go"); }));
  const cpu = workerCpuSeconds() - cpu0;
  // The share of wall time the worker thread actually ran; the rates per CPU second divide by it.
  const share = Math.min(1, cpu / t.wall);
  console.log(`${task} task, worker throughput (median of 3 × 30,000 control steps after a warm-up round), wall clock: env alone ` +
    `${Math.round(t.env_steps_per_s)} control steps/s (${Math.round(t.physics_steps_per_s)} physics steps/s); ` +
    `env + policy + value ${Math.round(t.policy_steps_per_s)} policy decisions/s`);
  console.log(`the worker thread ran ${(100 * share).toFixed(0)} % of that time (${cpu.toFixed(2)} CPU s in ${t.wall.toFixed(2)} s); per CPU second of the worker: ` +
    `env alone ${Math.round(t.env_steps_per_s / share)}, env + policy + value ${Math.round(t.policy_steps_per_s / share)} policy decisions/s`);
  await page.close();
}

async function train(page, seed, workers) {
  if (task !== "torque") { await page.selectOption("#task", task); }
  await page.waitForFunction(() => !document.getElementById("reset").disabled);
  await page.fill("#seed", String(seed));
  if (workers) await page.fill("#collectors", String(workers));
  if (still && await page.evaluate(() => window.walkerProbe.replay().playing)) await page.click("#play");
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

// Resident memory of this benchmark's browser (every process descended from this node process:
// the browser, its renderers and workers, the GPU process), bytes; other browsers on the machine
// are not counted.
function browserRss() {
  let kb = 0;
  for (const pid of readdirSync("/proc").filter((d) => /^\d+$/.test(d) && Number(d) !== process.pid && ours(d))) {
    try {
      const m = /VmRSS:\s+(\d+)/.exec(readFileSync(`/proc/${pid}/status`, "utf8"));
      if (m) kb += Number(m[1]);
    } catch (_) { /* process ended */ }
  }
  return kb * 1024;
}

if (throughputOnly) {
  // nothing more
} else if (raceMinutes > 0) {
  // 2c. The λ race: two workers training side by side while the page animates both racers.
  const page = await open();
  const cdp = await page.context().newCDPSession(page);
  await cdp.send("Performance.enable");
  await page.waitForFunction(() => !document.getElementById("race-start").disabled, null, { timeout: 60000 });
  await page.fill("#race-seed", String(seeds[0]));
  const lambdas = await page.evaluate(() => [document.getElementById("race-lambda-a").value, document.getElementById("race-lambda-b").value]);
  // The race workers start after the main one; the button says so if they are not ready yet.
  await page.waitForTimeout(3000);
  await page.click("#race-start");
  const t0 = Date.now();
  const rows = [];
  for (let m = 1; m <= raceMinutes; m++) {
    await page.waitForTimeout(60000);
    const { metrics } = await cdp.send("Performance.getMetrics");
    const heap = metrics.find((x) => x.name === "JSHeapUsedSize").value;
    const rss = browserRss();
    const st = await page.evaluate(() => window.walkerProbe.race().map((l) => ({ it: (l.history.at(-1) || { iteration: 0 }).iteration, walkedAt: l.walkedAt })));
    rows.push({ heap, rss });
    console.log(`minute ${m}: ` + st.map((l, i) => `λ ${lambdas[i]} at iteration ${l.it}${l.walkedAt ? ` (walked at ${l.walkedAt.iteration}, ${l.walkedAt.secs.toFixed(0)} s)` : ""}`).join("; ") +
      `; page JS heap ${(heap / 1048576).toFixed(1)} MiB, browser resident ${(rss / 1048576).toFixed(0)} MiB`);
  }
  const frames = await page.evaluate(() => window.walkerProbe.frameP95.filter((f) => f.racing));
  const works = frames.map((x) => x.work), gaps = frames.map((x) => x.gap);
  console.log(frames.length
    ? `race, two workers training: main-thread frame work p95 ${p95(works).toFixed(2)} ms (worst window ${Math.max(...works).toFixed(2)} ms), frame-to-frame p95 ${p95(gaps).toFixed(1)} ms (worst window ${Math.max(...gaps).toFixed(1)} ms) over ${frames.length} windows of 600 frames`
    : "race: no frame windows were recorded");
  if (rows.length >= 2) {
    const w = rows[Math.min(2, rows.length - 1)], e = rows.at(-1);
    console.log(`memory from minute ${Math.min(3, rows.length)} to minute ${rows.length}: page JS heap ${(w.heap / 1048576).toFixed(1)} → ${(e.heap / 1048576).toFixed(1)} MiB, ` +
      `browser resident ${(w.rss / 1048576).toFixed(0)} → ${(e.rss / 1048576).toFixed(0)} MiB (${(100 * (e.rss / w.rss - 1)).toFixed(1)} %) over ${((Date.now() - t0) / 60000).toFixed(1)} min`);
  }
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
  // 2a. Time to walk (or to K iterations), seed by seed, from the page's own Train button,
  // once per worker count asked for (the page's default when none is).
  const counts = workerCounts.length ? workerCounts : [0];
  const median = (xs) => { const v = xs.slice().sort((a, b) => a - b); return v.length ? (v.length % 2 ? v[(v.length - 1) / 2] : (v[v.length / 2 - 1] + v[v.length / 2]) / 2) : NaN; };
  const times = new Map(counts.map((n) => [n, []]));
  let walked = 0;
  for (const seed of seeds) {
    for (const workers of counts) {
      const page = await open();
      const t0 = await train(page, seed, workers);
      let seen = 0, result = null;
      const phases = [];
      while (!result && Date.now() - t0 < budget * 1000) {
        await page.waitForTimeout(250);
        const h = await page.evaluate(() => window.walkerHistory.map((s) => [s.iteration, s.walked]));
        const ph = await page.evaluate(() => window.walkerProbe.phases());
        if (ph && (!phases.length || phases.at(-1) !== JSON.stringify(ph))) phases.push(JSON.stringify(ph));
        // The worker runs the walk test (5 episodes: distance, no fall, the gait's bounds) whenever
        // that iteration's one evaluation episode looks like walking, and reports it as `walked`.
        for (; seen < h.length; seen++) {
          const [it, walkedNow] = h[seen];
          if (fixedIterations ? it >= fixedIterations : walkedNow) { result = { it, secs: (Date.now() - t0) / 1000 }; break; }
        }
      }
      const frames = await page.evaluate(() => window.walkerProbe.frameP95.filter((f) => f.training));
      const h = await page.evaluate(() => window.walkerHistory.length);
      const line = await page.textContent("#workers");
      const f = frames.length ? `main-thread frame work p95 ${p95(frames.map((x) => x.work)).toFixed(2)} ms, frame-to-frame p95 ${p95(frames.map((x) => x.gap)).toFixed(1)} ms (${frames.length} windows of 600 frames)` : "no frame windows";
      const who = `seed ${seed}, ${line.split(" each")[0]}`;
      // The learner's iteration, median of the iterations sampled: orders out, its own share,
      // waiting for the collectors, the update.
      if (phases.length) {
        const ps = phases.map((p) => JSON.parse(p));
        const med = (k) => median(ps.map((p) => p[k]));
        console.log(`${who}: one iteration's time in the learner (median of ${ps.length} sampled): orders ${med("orders").toFixed(1)} ms, ` +
          `own share of the batch ${med("own").toFixed(0)} ms, waiting for the collectors ${med("wait").toFixed(0)} ms, joining + update ${med("update").toFixed(0)} ms` +
          (workers !== 1 ? ` (the evaluation runs on a collector), waiting for a collector's value fit and evaluation ${med("fit").toFixed(0)} ms` : " (the evaluation included)"));
      }
      if (result) {
        if (!fixedIterations) walked++;
        times.get(workers).push(result.secs);
        console.log(fixedIterations
          ? `${who}: ${result.it} iterations in ${result.secs.toFixed(1)} s of in-browser training; ${f}`
          : `${who}: walks after iteration ${result.it}, ${result.secs.toFixed(0)} s of in-browser training (the walk test, 5 × 20 s); ${f}`);
      } else {
        console.log(`${who}: not ${fixedIterations ? `at ${fixedIterations} iterations` : "walking"} within ${budget} s (${h} iterations); ${f}`);
      }
      await page.close();
    }
  }
  if (counts.length > 1) {
    const base = median(times.get(counts[0]));
    for (const n of counts) {
      const m = median(times.get(n));
      console.log(`${n} worker(s): median ${m.toFixed(1)} s over ${times.get(n).length} seed(s), ${(100 * m / base).toFixed(0)} % of ${counts[0]} worker(s)'`);
    }
  }
  if (!fixedIterations) console.log(`walked within ${budget} s: ${walked} of ${seeds.length * counts.length} runs`);
}
await browser.close();
server.close();
if (problems.length) { console.error(problems.join("\n")); process.exit(1); }
