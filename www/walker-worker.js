// The walker's trainer in a module Web Worker: one iteration at a time, posting the statistics
// and a policy snapshot after each, so the page stays responsive and can pause between them.
//
// The page compiles the wasm once and sends the compiled module ({type: "init", module, pkg});
// every start-up failure is reported as {type: "error", fatal: true}. A generation counter
// makes sure that pressing Pause then Train (or Reset then Train) quickly never leaves two
// training loops running: each loop carries the generation it was started in and stops as
// soon as that is no longer the current one.
//
// The page numbers its runs: every message from it carries `run`, and every message posted
// here carries the run of the trainer it speaks of, so the page can drop what an older run
// posted before this worker saw the reset.
//
// Parallel collection: this worker (the learner) starts `collectors` − 1 more copies of itself
// in the collector role ({type: "init", role: "collector"}). Each iteration the learner plans
// the batch's segments, posts each collector its order, collects its own share, adds the
// collectors' segments as they arrive and finishes the iteration. The batch is the same bits
// for any number of collectors, so the run is too. With a collector to spare, the learner also
// hands it the value fit (eq. 30) and takes the policy step meanwhile: the fit reads only the
// batch and V, so run there it gives the bits it would give here (and if that collector fails,
// the learner fits V itself).
let glue = null;
let wasm = null;
let trainer = null;
let generation = 0;
let running = false;
let ready = null;
let run = 0;
let collector = null; // in the collector role: the WalkerCollector
let helpers = []; // in the learner role: the collector workers
let wanted = 1; // workers collecting, this one included
let init = null; // the init message, passed on to the collectors
let busy = null; // the iteration under way, while its batch is being collected

function fail(e, fatal) {
  postMessage({ type: "error", run, fatal, message: String((e && e.message) || e) });
}

// The settings in use and the notes on any value the last clamp changed, in one report.
function settingsMessage() {
  return { type: "settings", run, ...JSON.parse(trainer.report()) };
}

async function start(m) {
  glue = await import(m.pkg);
  wasm = await glue.default({ module_or_path: m.module });
  init = m;
  if (m.role === "collector") collector = new glue.WalkerCollector();
  postMessage({ type: "ready" });
}

// A collector worker, ready to take orders; rejects if it cannot start.
function spawnCollector() {
  const w = new Worker(new URL("./walker-worker.js", import.meta.url), { type: "module" });
  const h = { worker: w, reply: null };
  h.ready = new Promise((ok, no) => {
    w.onmessage = (e) => {
      const r = e.data;
      if (r.type === "ready") ok();
      else if (h.reply) { const done = h.reply; h.reply = null; done(r); }
      else if (r.type === "error") no(new Error(r.message));
    };
    w.onerror = (e) => { e.preventDefault(); const msg = "a collecting worker crashed (" + (e.message || "no details") + ")"; if (h.reply) { const done = h.reply; h.reply = null; done({ type: "error", message: msg }); } no(new Error(msg)); };
  });
  w.postMessage({ type: "init", module: init.module, pkg: init.pkg, role: "collector" });
  return h;
}

// Brings the collector count to `wanted` − 1 (terminating any above it).
async function staffed() {
  while (helpers.length > wanted - 1) helpers.pop().worker.terminate();
  while (helpers.length < wanted - 1) helpers.push(spawnCollector());
  await Promise.all(helpers.map((h) => h.ready));
}

// One order to one collector: resolves with its segments' numbers.
function order(h, text) {
  return new Promise((ok, no) => {
    h.reply = (r) => (r.type === "segments" ? ok(r.data) : no(new Error(r.message)));
    h.worker.postMessage({ type: "collect", order: text });
  });
}

// A value fit to one collector: resolves with the fitted value function's numbers.
function orderFit(h, data) {
  return new Promise((ok, no) => {
    h.reply = (r) => (r.type === "fitted" ? ok(r.data) : no(new Error(r.message)));
    h.worker.postMessage({ type: "fit", data }, [data.buffer]);
  });
}

// Where the last iteration's time went, ms: planning and posting the orders, collecting the
// learner's own share, waiting for the collectors' segments, the update here (joining, the
// policy step, the evaluation), and waiting for a collector's value fit after the policy step.
let phases = null;

// One iteration with the batch shared among the collectors; its statistics as JSON.
async function iterateShared() {
  await staffed();
  const t0 = performance.now();
  if (!trainer.segmented()) { phases = null; return trainer.iterate(); } // one stream: nothing to share
  const orders = trainer.plan(helpers.length + 1); // the collectors'; the learner keeps its own
  const pending = orders.map((text, i) => order(helpers[i], text));
  const t1 = performance.now();
  trainer.collect_own();
  const t2 = performance.now();
  const parts = await Promise.all(pending);
  const t3 = performance.now();
  for (const data of parts) trainer.add_segments(data);
  const data = trainer.begin_finish(helpers.length > 0);
  const fitting = data === undefined ? null : orderFit(helpers[0], data);
  trainer.step_policy();
  const t4 = performance.now();
  const fitted = fitting ? await fitting.catch(() => undefined) : undefined; // failed: fit here
  const t5 = performance.now();
  const stats = trainer.end_finish(fitted);
  phases = { orders: t1 - t0, own: t2 - t1, wait: t3 - t2, update: t4 - t3 + performance.now() - t5, fit: t5 - t4 };
  return stats;
}


function fresh(m) {
  if (trainer) trainer.free();
  trainer = null;
  run = m.run;
  trainer = new glue.WalkerTrainer(m.task, m.seed >>> 0, m.gamma, m.lambda, m.kl, m.batch >>> 0);
  postMessage(settingsMessage());
}

async function loop(mine) {
  const myRun = run;
  while (running && mine === generation && trainer) {
    const t0 = performance.now();
    let stats, policy;
    try {
      busy = iterateShared();
      stats = JSON.parse(await busy);
      policy = trainer.policy_json();
    } catch (e) {
      running = false;
      fail(e, false);
      return;
    } finally {
      busy = null;
    }
    const ms = performance.now() - t0;
    // The worker's wasm memory travels with each report so the page (and its benchmark) can
    // show that long training does not grow it.
    postMessage({ type: "iteration", run: myRun, generation: mine, stats, ms, memory: wasm.memory.buffer.byteLength, policy, collecting: Math.min(helpers.length + 1, wanted), phases });
    await new Promise((r) => setTimeout(r, 0)); // let pause/settings messages in
  }
}

// Messages are handled one at a time, in order, and a reset or a settings change first waits
// for the iteration under way (whose batch is out with the collectors) to finish.
let queue = Promise.resolve();
onmessage = (e) => { queue = queue.then(() => handle(e.data)); };

async function handle(m) {
  if (m.type === "init") {
    ready = start(m).catch((err) => { fail(err, true); throw err; });
    return;
  }
  if (!ready) { fail("the worker was used before it was given the wasm module", true); return; }
  try {
    await ready;
  } catch (_) {
    return; // already reported
  }
  if (collector) {
    // The collector role: orders in, segments out (transferred, not copied); or a value fit
    // in, the fitted value function out.
    try {
      if (m.type === "collect") {
        const data = collector.collect(m.order);
        postMessage({ type: "segments", data }, [data.buffer]);
      } else if (m.type === "fit") {
        const data = collector.fit(m.data);
        postMessage({ type: "fitted", data }, [data.buffer]);
      }
    } catch (err) {
      postMessage({ type: "error", message: String((err && err.message) || err) });
    }
    return;
  }
  if (m.collectors !== undefined) {
    const n = Math.floor(Number(m.collectors));
    wanted = Number.isFinite(n) && n >= 1 ? Math.min(n, 64) : 1;
  }
  try {
    if (m.type === "workers") {
      // The count is taken above; the next iteration collects with it.
    } else if (m.type === "reset") {
      generation++;
      running = false;
      if (busy) await busy.catch(() => {});
      fresh(m);
    } else if (m.type === "train") {
      if (!trainer) fresh(m);
      if (!running) {
        // A loop paused mid-iteration finishes that iteration first: two at once would plan
        // over each other's batch and take each other's replies from the collectors.
        if (busy) await busy.catch(() => {});
        running = true;
        generation++;
        loop(generation);
      }
    } else if (m.type === "pause") {
      generation++;
      running = false;
    } else if (m.type === "settings" && trainer) {
      if (busy) await busy.catch(() => {});
      trainer.set_settings(m.gamma, m.lambda, m.kl, m.batch >>> 0);
      postMessage(settingsMessage());
    } else if (m.type === "fault" && trainer) {
      trainer.inject_fault();
    } else if (m.type === "throw") {
      // Fault injection for the page test: an exception inside the worker's message handler.
      throw new Error("injected worker fault");
    }
  } catch (err) {
    running = false;
    fail(err, false);
  }
}
