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
// the learner fits V itself). The same collector also runs the evaluation of each new policy
// (one episode, and the walk test if it passes) from the policy file, after its share of the
// next batch and while the learner joins that batch and steps: so an iteration is reported
// one iteration late, with the numbers it would have here, and the last one when training
// stops (evaluated here).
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
let deferred = null; // the last iteration's report, its evaluation still to run
let finished = []; // reports complete and not yet posted (kept here so a failure cannot lose them)
let spoil = false; // fault injection for the page test: the next evaluation order is malformed
let recovered = 0; // evaluations a collector failed, run here instead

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

// A collector worker, ready to take orders; rejects if it cannot start. It answers its
// requests one at a time, in order, so each reply settles the oldest request waiting.
function spawnCollector() {
  const w = new Worker(new URL("./walker-worker.js", import.meta.url), { type: "module" });
  const h = { worker: w, waiting: [] };
  h.ready = new Promise((ok, no) => {
    w.onmessage = (e) => {
      const r = e.data;
      if (r.type === "ready") ok();
      else if (h.waiting.length) {
        const q = h.waiting.shift();
        if (r.type === q.want) q.ok(r.data);
        else q.no(new Error(r.message || "a collector answered " + r.type + " to a " + q.want + " request"));
      } else if (r.type === "error") no(new Error(r.message));
    };
    // A crashed collector is dropped (staffed() starts another), so that no late reply of
    // its can settle a later request.
    const crashed = (what) => {
      const err = new Error("a collecting worker " + what);
      w.terminate();
      const i = helpers.indexOf(h);
      if (i >= 0) helpers.splice(i, 1);
      for (const q of h.waiting.splice(0)) q.no(err);
      no(err);
    };
    w.onerror = (e) => { e.preventDefault(); crashed("crashed (" + (e.message || "no details") + ")"); };
    w.onmessageerror = () => crashed("sent a message that could not be read");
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

// One request to one collector (collect, fit or evaluate): resolves with the data of the
// reply it wants.
function request(h, message, want, transfer) {
  return new Promise((ok, no) => {
    h.waiting.push({ want, ok, no });
    h.worker.postMessage(message, transfer || []);
  });
}

// A report whose evaluation was still to run, its evaluation's numbers (JSON) filled in.
function withEvaluation(report, outcome) {
  Object.assign(report.stats, JSON.parse(outcome));
  return report;
}

// The deferred report, evaluated here (no collector, or it failed), or nothing. One already
// sent to a collector is left to the iteration that sent it, unless `anyway` (that iteration
// failed).
function evaluatedHere(anyway) {
  const d = deferred;
  if (!d || (d.out && !anyway)) return [];
  deferred = null;
  return [withEvaluation(d, glue.walker_evaluate_iteration(d.policy))];
}

// Where the last iteration's time went, ms: planning and posting the orders, collecting the
// learner's own share, waiting for the collectors' segments, the update here (joining, the
// policy step, and the evaluation when no collector runs it), and waiting for a collector's
// value fit and evaluation after the policy step.
let phases = null;

// One iteration with the batch shared among the collectors. The reports it completes go to
// `finished`, in order: the previous iteration's (evaluated during this one) and, with no
// collector, its own.
async function iterateShared() {
  await staffed();
  const t0 = performance.now();
  if (!trainer.segmented()) { // one stream: nothing to share
    phases = null;
    finished.push(...evaluatedHere());
    const stats = JSON.parse(trainer.iterate());
    finished.push({ stats, policy: trainer.policy_json(), ms: performance.now() - t0, phases, collecting: 1 });
    return;
  }
  const orders = trainer.plan(helpers.length + 1); // the collectors'; the learner keeps its own
  const pending = orders.map((text, i) => request(helpers[i], { type: "collect", order: text }, "segments"));
  // Marked in the same turn as the plan, so a loop that stops meanwhile does not evaluate it too.
  const before = helpers.length && deferred && !deferred.out ? deferred : null;
  if (before) before.out = true;
  // With two collectors or more, the second evaluates and the first fits, so neither waits.
  const evaluator = helpers[helpers.length > 1 ? 1 : 0];
  const evaluating = before ? request(evaluator, { type: "evaluate", policy: spoil ? "not a policy file" : before.policy }, "evaluated") : null;
  if (before) spoil = false;
  if (evaluating) evaluating.catch(() => {}); // awaited below; a failure before then is handled there
  if (!before) finished.push(...evaluatedHere()); // one left from when there were collectors
  const t1 = performance.now();
  trainer.collect_own();
  const t2 = performance.now();
  const parts = await Promise.all(pending);
  const t3 = performance.now();
  for (const data of parts) trainer.add_segments(data);
  const data = trainer.begin_finish(helpers.length > 0);
  const fitting = data === undefined ? null : request(helpers[0], { type: "fit", data }, "fitted", [data.buffer]);
  trainer.step_policy();
  const t4 = performance.now();
  const fitted = fitting ? await fitting.catch(() => undefined) : undefined; // failed: fit here
  if (before) {
    const outcome = await evaluating.catch(() => null); // failed: evaluated here
    if (outcome === null) recovered++;
    finished.push(...(outcome === null ? evaluatedHere(true) : [withEvaluation(before, outcome)]));
    deferred = null;
  }
  const t5 = performance.now();
  const later = helpers.length > 0; // a collector evaluates this iteration during the next
  const stats = JSON.parse(trainer.end_finish(fitted, !later));
  phases = { orders: t1 - t0, own: t2 - t1, wait: t3 - t2, update: t4 - t3 + performance.now() - t5, fit: t5 - t4, recovered };
  const collecting = Math.min(helpers.length + 1, wanted);
  const report = { stats, policy: trainer.policy_json(), ms: performance.now() - t0, phases, collecting };
  if (later) deferred = report;
  else finished.push(report);
}

function fresh(m) {
  if (trainer) trainer.free();
  trainer = null;
  deferred = null;
  finished = [];
  run = m.run;
  trainer = new glue.WalkerTrainer(m.task, m.seed >>> 0, m.gamma, m.lambda, m.kl, m.batch >>> 0);
  postMessage(settingsMessage());
}

function post(report, myRun, mine) {
  // The worker's wasm memory travels with each report so the page (and its benchmark) can
  // show that long training does not grow it.
  postMessage({ type: "iteration", run: myRun, generation: mine, stats: report.stats, ms: report.ms, memory: wasm.memory.buffer.byteLength, policy: report.policy, collecting: report.collecting, phases: report.phases });
}

async function loop(mine) {
  const myRun = run;
  while (running && mine === generation && trainer) {
    try {
      busy = iterateShared();
      await busy;
    } catch (e) {
      running = false;
      // What was complete is still reported, and the iteration before the failed one too,
      // evaluated here.
      try { finished.push(...evaluatedHere(true)); } catch (_) { deferred = null; }
      for (const r of finished.splice(0)) post(r, myRun, mine);
      fail(e, false);
      return;
    } finally {
      busy = null;
    }
    for (const r of finished.splice(0)) post(r, myRun, mine);
    await new Promise((r) => setTimeout(r, 0)); // let pause/settings messages in
  }
  // Stopped: the last iteration is evaluated here and reported (unless a reset dropped it, or
  // a new loop has already sent it to a collector).
  if (run === myRun && trainer) for (const r of evaluatedHere()) post(r, myRun, mine);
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
      } else if (m.type === "evaluate") {
        postMessage({ type: "evaluated", data: glue.walker_evaluate_iteration(m.policy) });
      } else {
        throw new Error("a collector was sent " + m.type);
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
    } else if (m.type === "spoil-evaluation") {
      spoil = true;
    } else if (m.type === "throw") {
      // Fault injection for the page test: an exception inside the worker's message handler.
      throw new Error("injected worker fault");
    }
  } catch (err) {
    running = false;
    fail(err, false);
  }
}
