// The walker page's main thread: replays the latest policy at 60 fps (with a ghost of an older
// one; paused at first under prefers-reduced-motion), draws the curves when new statistics
// arrive, talks to the training worker, runs the λ race in two more workers, and turns clicks on
// the walker into pushes.

const $ = (id) => document.getElementById(id);
const num = (v, digits) => (typeof v === "number" && isFinite(v) ? v.toFixed(digits) : "–");
const sci = (v, digits) => (typeof v === "number" && isFinite(v) ? v.toExponential(digits) : "–");
const GHOST_LAG = 10; // iterations between the ghost's policy and the live one

// The wasm module: fetched and compiled once here, then shared with every worker
// (a WebAssembly.Module can be posted). The one place that names the package's files.
async function loadWasm() {
  const pkg = new URL("./pkg/gae_walker.js", import.meta.url).href;
  const wasmUrl = new URL("./pkg/gae_walker_bg.wasm", import.meta.url);
  const glue = await import(pkg);
  let module;
  try {
    module = await WebAssembly.compileStreaming(fetch(wasmUrl));
  } catch (_) {
    // A server that does not send application/wasm: compile from the bytes instead.
    const r = await fetch(wasmUrl);
    if (!r.ok) throw new Error("HTTP " + r.status + " for " + wasmUrl.pathname);
    module = await WebAssembly.compile(await r.arrayBuffer());
  }
  const wasm = await glue.default({ module_or_path: module });
  return { glue, wasm, module, pkg };
}

function fit(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  return dpr;
}

// Writes `text` only when it changed: the gait line is rebuilt every frame, and an unchanged
// write still costs the page a layout.
function setText(el, text) { if (el.textContent !== text) el.textContent = text; }

function say(el, text) { el.textContent = text || ""; el.hidden = !text; }

// Storage can be blocked (privacy settings, sandboxed frames): then every read and write throws,
// and the page works on without remembering policies.
const storage = {
  get(key) { try { return localStorage.getItem(key); } catch (_) { return null; } },
  set(key, value) { try { localStorage.setItem(key, value); } catch (_) { /* full or blocked */ } },
};

// Some browsers cancel a download whose blob URL is revoked while it starts: the URL is
// revoked well after the click (FileSaver.js waits 40 s for the same reason).
const REVOKE_AFTER_MS = 40000;

/// One trainer in its own worker, with a player replaying its policy and its history.
///
/// Every run (the lane's start and each reset) has a number, `lane.run`, sent with every message
/// to the worker and stamped by the worker on every message back: a message from an older run,
/// posted before the worker saw the reset, is dropped, so it can neither add a point to the new
/// run's curves nor put the old policy in the player or in storage.
function makeLane(ctx, opts) {
  const lane = {
    worker: null, player: null, history: [], snapshots: new Map(), lastPolicy: null, generations: [],
    training: false, ready: false, started: 0, walkedAt: null, onIteration: opts.onIteration, onSettings: opts.onSettings,
    run: 0, task: opts.task, dropped: 0,
  };
  // Settles once: resolved by the worker's "ready", rejected if it fails before that, so a
  // caller waiting on it (the race's Start button) learns of the failure instead of hanging.
  lane.whenReady = new Promise((ok, fail) => { lane.nowReady = ok; lane.nowFailed = fail; });
  lane.whenReady.catch(() => {}); // the rejection is reported through onError, not unhandled
  lane.newPlayer = (task) => {
    if (lane.player) lane.player.free();
    lane.player = new ctx.glue.WalkerPlayer(task);
    lane.snapshots.clear();
  };
  lane.newPlayer(opts.task);
  const w = new Worker(new URL("./walker-worker.js", import.meta.url), { type: "module" });
  lane.worker = w;
  const broken = (msg) => {
    lane.ready = false; lane.training = false; lane.nowFailed(new Error(msg)); opts.onError(msg, true);
  };
  w.onerror = (e) => { e.preventDefault(); broken("the training worker failed to load or crashed (" + (e.message || "no details") + ")"); };
  w.onmessageerror = () => broken("a message from the training worker could not be read");
  w.onmessage = (e) => {
    const m = e.data;
    if (m.type === "ready") { lane.ready = true; opts.onReady(); lane.nowReady(); return; }
    if (m.type === "error" && m.fatal) { broken("the training worker could not start: " + m.message); return; }
    if (m.run !== lane.run) { lane.dropped++; return; } // from a run that has since been reset
    if (m.type === "error") { lane.training = false; opts.onError("training stopped: " + m.message, false); }
    else if (m.type === "settings") { if (lane.onSettings) lane.onSettings(m); }
    else if (m.type === "iteration") lane.receive(m);
  };
  w.postMessage({ type: "init", module: ctx.module, pkg: ctx.pkg });

  lane.receive = (m) => {
    // The curves need a few numbers per iteration; keeping only those, and thinning the older
    // half when the run gets long, holds the page's memory flat over hours.
    const { iteration, total_steps, mean_return, mean_length_s, eval_distance, eval_fell, walked } = m.stats;
    lane.generations.push(m.generation);
    if (lane.generations.length > 20) lane.generations.shift();
    lane.history.push({ iteration, total_steps, mean_return, mean_length_s, eval_distance, eval_fell, walked });
    lane.phases = m.phases;
    if (lane.history.length > 1500) {
      const keep = lane.history.filter((_, i) => i >= 750 || i % 2 === 0);
      lane.history.length = 0;
      lane.history.push(...keep);
    }
    if (walked && lane.walkedAt === null) lane.walkedAt = { iteration, secs: (performance.now() - lane.started) / 1000 };
    lane.lastPolicy = m.policy;
    // A throw while updating the player must not stop the saving and redrawing below.
    try {
      lane.player.update(m.policy);
      lane.snapshots.set(iteration, m.policy);
      lane.snapshots.delete(iteration - GHOST_LAG - 1);
      const old = lane.snapshots.get(iteration - GHOST_LAG);
      if (old && opts.ghost) lane.player.set_ghost(old);
    } catch (err) {
      opts.onError("the latest policy could not be shown (" + (err.message || err) + "); training goes on", false);
    }
    try { lane.onIteration(m); } finally { lane.drawCurves(); }
  };
  lane.drawCurves = () => {
    try { ctx.glue.walker_draw_curves(opts.curves, JSON.stringify(lane.history), fit(opts.curves), !!opts.race, lane.task); }
    // Also on the console, where the page tests look: a chart that cannot draw is a bug.
    catch (err) { console.error("the curves could not be drawn:", err); opts.onError(String(err.message || err), false); }
  };
  lane.post = (type, settings) => w.postMessage({ type, ...settings, run: lane.run });
  lane.train = (settings) => {
    if (!lane.ready) return;
    if (!lane.history.length) lane.started = performance.now();
    lane.post("train", settings); lane.training = true;
  };
  lane.pause = () => { lane.post("pause"); lane.training = false; };
  lane.reset = (settings) => {
    lane.run++; lane.task = settings.task;
    lane.post("reset", settings); lane.training = false;
    lane.history.length = 0; lane.snapshots.clear(); lane.walkedAt = null; lane.started = performance.now();
    lane.newPlayer(settings.task);
    lane.drawCurves();
  };
  lane.advance = (seconds) => {
    lane.owed = Math.min(0.25, (lane.owed || 0) + seconds);
    const dt = lane.player.control_dt();
    while (lane.owed >= dt) { lane.player.step(); lane.owed -= dt; }
  };
  lane.draw = (canvas) => lane.player.draw(canvas, fit(canvas));
  return lane;
}

async function main() {
  // A reader who asks for reduced motion gets a still walker until they press Play.
  let playing = !matchMedia("(prefers-reduced-motion: reduce)").matches;
  const showPlaying = () => { $("play").textContent = playing ? "Pause replay" : "Play replay"; };
  showPlaying();
  $("motion-note").hidden = playing;
  $("play").onclick = () => { playing = !playing; showPlaying(); $("motion-note").hidden = true; };
  const ctx = await loadWasm();
  // The form's ranges and defaults, the tasks' descriptions, the walk test and the race's λ pair
  // all come from the walker module: this page holds none of their numbers.
  const schema = JSON.parse(ctx.glue.walker_settings_schema());
  const note = (t) => say($("note"), t);
  let task = schema.default_task;
  const store = (t) => "gae-walker-policy-" + t;
  // How the task's body, test and measure are named (the walker module's words).
  const passed = (t) => schema.words[t].passed;

  const applyDefaults = () => {
    const d = schema.tasks[task];
    for (const r of schema.ranges) Object.assign($(r.key), { min: r.min, max: r.max, step: r.step, value: d[r.key] });
    const l = schema.ranges.find((r) => r.key === "lambda");
    for (const id of ["race-lambda-a", "race-lambda-b"]) Object.assign($(id), { min: l.min, max: l.max, step: l.step });
    [$("race-lambda-a").value, $("race-lambda-b").value] = schema.race_lambdas;
    $("task-about").textContent = schema.about[task];
    // The heading and the first sentence name the body being trained.
    const w = schema.words[task];
    [$("body-name").textContent, $("body-words").textContent, $("body-goal").textContent] = [w.body, w.body_words, w.goal];
  };
  $("task").value = task;
  applyDefaults();
  // The prose's numbers (body, tasks, training set-up, walk test, race pair), from the walker
  // module: a copy kept in the page would go stale when the module changes.
  const facts = JSON.parse(ctx.glue.walker_facts());
  const at = (obj, path) => path.split(".").reduce((o, k) => (o == null ? undefined : o[k]), obj);
  const fmt = (v) => (typeof v === "number" ? v.toLocaleString("en", { maximumFractionDigits: 3 }) : v === undefined ? "–" : String(v));
  const fill = (sel, value) => { for (const el of document.querySelectorAll(sel)) el.textContent = value(el); };
  const d0 = schema.default_task;
  fill("[data-fact]", (el) => fmt(at(facts, el.dataset.fact)));
  fill("[data-about]", (el) => fmt(schema.about[el.dataset.about]));
  fill("[data-walk-test]", () => fmt(schema.walk_test[d0]));
  fill("[data-race-lambda]", (el) => fmt(schema.race_lambdas[Number(el.dataset.raceLambda)]));
  fill("[data-setting]", (el) => fmt(schema.tasks[d0][el.dataset.setting]));
  fill("[data-hidden]", (el) => (facts.hidden[el.dataset.hidden] || []).join("-") || "–");
  // Workers collecting each batch: by default one per core, at most one per segment (the
  // page's own drawing is light). The race's two lanes share the cores.
  const cores = Math.max(1, Math.floor(Number(navigator.hardwareConcurrency) || 1));
  const most = facts.segments;
  const askedWorkers = () => {
    const n = Math.floor(Number($("collectors").value));
    const ok = Number.isFinite(n) ? Math.min(Math.max(n, 1), most) : Math.min(cores, most);
    if (String(ok) !== $("collectors").value) $("collectors").value = ok;
    return ok;
  };
  Object.assign($("collectors"), { max: most, value: Math.min(cores, most) });
  const settings = () => ({
    task, seed: Number($("seed").value), gamma: Number($("gamma").value), lambda: Number($("lambda").value),
    kl: Number($("max_kl").value), batch: Number($("batch").value), collectors: askedWorkers(),
  });
  const showWorkers = (n) => {
    setText($("workers"), `${n} worker${n === 1 ? "" : "s"} collecting each batch of ${most} segments ` +
      `(this browser reports ${cores} core${cores === 1 ? "" : "s"})${n > 1 ? ", one of them also fitting V while the learner takes the policy step" : ""}; ` +
      "the run is the same bits for any count.");
  };
  showWorkers(askedWorkers());

  const buttons = (on) => {
    $("train").disabled = !on || main_.training; $("pause").disabled = !on || !main_.training; $("reset").disabled = !on;
  };
  const main_ = makeLane(ctx, {
    task, curves: $("curves"), ghost: true,
    onReady: () => { buttons(true); $("race-start").disabled = false; },
    onError: (msg, fatal) => { note(fatal ? "The walker cannot train: " + msg + "." : msg); buttons(!fatal); },
    onSettings: (m) => {
      const s = m.settings;
      $("gamma").value = s.gamma; $("lambda").value = s.lambda; $("max_kl").value = s.max_kl; $("batch").value = s.batch;
      note(m.notes || "");
    },
    onIteration: (m) => {
      // Under the task of the run that made it (which, messages of older runs being dropped,
      // is the task on screen).
      storage.set(store(main_.task), m.policy);
      $("how").textContent = "Training in this browser: iteration " + m.stats.iteration + ", " + m.stats.total_steps.toLocaleString() + " steps" +
        (main_.walkedAt ? `; ${passed(main_.task)} at iteration ${main_.walkedAt.iteration}, after ${main_.walkedAt.secs.toFixed(0)} s` : "");
      describe(m.stats, m.ms);
      if (m.collecting) showWorkers(m.collecting);
      probe.workerMemory.push(m.memory);
      workerMemory = m.memory;
    },
  });
  // For the page test and benchmark: native and browser runs must agree, and frame times and
  // memory are read from here.
  window.walkerHistory = main_.history;
  const probe = (window.walkerProbe = {
    frameP95: [], workerMemory: [], pageWasmMemory: () => ctx.wasm.memory.buffer.byteLength,
    policy: () => main_.lastPolicy,
    race: () => ["a", "b"].map((_, i) => (race[i] ? { history: race[i].history, walkedAt: race[i].walkedAt } : { history: [], walkedAt: null })),
    throwInWorker: () => main_.worker.postMessage({ type: "throw" }),
    spoilEvaluation: () => main_.worker.postMessage({ type: "spoil-evaluation" }),
    generations: () => main_.generations.slice(),
    phases: () => main_.phases || null,
    dropped: () => [main_, ...race].map((l) => l.dropped),
    replay: () => ({ playing, time: main_.player.time(), episodes: main_.player.episodes() }),
  });
  let workerMemory = 0;

  function show(json, source) {
    try {
      const how = main_.player.load(json);
      main_.lastPolicy = json;
      $("how").textContent = source + ": " + how;
      return true;
    } catch (e) {
      note("That policy file was refused (" + (e.message || e) + "); the current policy is kept.");
      return false;
    }
  }
  async function shipped() {
    const files = { torque: "walker-policy.json", "pd-target": "walker-policy-pd.json", quadruped: "walker-policy-quadruped.json", "get-up": "walker-policy-get-up.json" };
    const file = "assets/" + (files[task] || files.torque);
    try {
      const r = await fetch(file);
      if (!r.ok) throw new Error("HTTP " + r.status);
      show(await r.text(), "Shipped policy");
    } catch (e) {
      $("how").textContent = "No shipped policy could be loaded (" + e.message + "): press Train.";
    }
  }
  async function startTask() {
    const saved = storage.get(store(task));
    if (!(saved && show(saved, "Last policy (kept in this browser)"))) await shipped();
  }
  await startTask();

  function describe(s, ms) {
    const words = schema.words[task];
    const cg = (s.cg_residuals || []).map((r) => sci(r, 1)).join(" ");
    const ev = s.vf_explained_variance || [], vc = s.vf_constraint || [];
    $("update").textContent =
      `iteration ${s.iteration}: ${s.accepted ? "step kept" : "step rejected (" + (s.rejection || "") + ")"}\n` +
      `mean KL ${num(s.kl, 4)} nats (bound ${$("max_kl").value}), line-search backtracks ${s.backtracks}, full-step scale β ${sci(s.beta, 2)}\n` +
      `surrogate improvement: expected ${sci(s.expected_improvement, 2)}, actual ${sci(s.actual_improvement, 2)}\n` +
      `CG residuals: ${cg}\n` +
      `value fit: explained variance ${num(ev[0], 2)} → ${num(ev[1], 2)}, eq. 30 constraint ${sci(vc[0], 2)} ≤ ε ${num(vc[1], 3)}\n` +
      `policy entropy ${num(s.entropy, 2)} nats; evaluation episode ${words.episode_measure}${num(s.eval_distance, words.digits)} m${s.eval_fell ? " (fell)" : ""}${s.walked ? "; " + words.passes + " (" + schema.walk_test[task] + ")" : ""}\n` +
      `batches discarded for NaN/inf: ${s.discarded}; iteration took ${num(ms / 1000, 2)} s in the worker ` +
      `(${Math.round(s.total_steps / s.iteration / (ms / 1000)).toLocaleString()} steps/s including the update)`;
  }

  const syncButtons = () => buttons(main_.ready);
  $("train").onclick = () => { main_.train(settings()); syncButtons(); };
  $("pause").onclick = () => { main_.pause(); syncButtons(); };
  $("reset").onclick = () => {
    main_.reset(settings()); syncButtons();
    $("update").textContent = "New run (" + task + " task, seed " + $("seed").value + "): press Train.";
  };
  for (const id of ["gamma", "lambda", "max_kl", "batch"]) $(id).onchange = () => main_.post("settings", settings());
  // A new worker count applies from the next iteration (the run's numbers do not change).
  $("collectors").onchange = () => { const s = settings(); showWorkers(s.collectors); main_.post("workers", s); };
  $("task").onchange = async () => {
    task = $("task").value;
    applyDefaults();
    main_.reset(settings()); syncButtons();
    $("update").textContent = "New run (" + task + " task): press Train.";
    standing();
    await startTask();
  };
  $("fault").onclick = () => main_.post("fault");
  $("shipped").onclick = shipped;
  $("save").onclick = () => {
    if (!main_.lastPolicy) { note("No policy to save yet."); return; }
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([main_.lastPolicy], { type: "application/json" }));
    a.download = "walker-policy-" + task + ".json";
    a.click();
    const href = a.href;
    setTimeout(() => URL.revokeObjectURL(href), REVOKE_AFTER_MS);
  };
  $("load").onchange = async (e) => {
    const file = e.target.files[0];
    if (!file) return;
    if (show(await file.text(), "Loaded " + file.name)) note("");
    e.target.value = "";
  };

  // Push: a drag's direction and length set the impulse (a click pushes away from where it
  // landed, as a poke would); positions in metres from the camera, y up.
  let press = null;
  const stage = $("stage");
  const world = (ev) => {
    const r = stage.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const [cx, gy, scale] = main_.player.view(stage.width, stage.height);
    return { x: ((ev.clientX - r.left) * dpr - cx) / scale, y: (gy - (ev.clientY - r.top) * dpr) / scale, t: performance.now() };
  };
  stage.onpointerdown = (ev) => { press = world(ev); stage.setPointerCapture(ev.pointerId); };
  stage.onpointerup = (ev) => {
    if (!press) return;
    const end = world(ev);
    // The walker module turns the drag into an impulse (its gains and caps live there).
    const [ix, iy] = main_.player.push_drag(press.x, press.y, end.x, end.y);
    pushed = { ix, iy, until: performance.now() + 600 };
    press = null;
  };
  let pushed = null;

  // The λ race: two more lanes, each in its own worker. They are made when the first race
  // starts, so a reader who never races downloads and instantiates one worker, not three.
  const race = [];
  const raceLanes = () => {
    if (!race.length) {
      race.push(...["a", "b"].map((k) => makeLane(ctx, {
        task, curves: $("race-curves-" + k), race: true, ghost: false,
        onReady: () => {}, onError: (msg, fatal) => (fatal ? raceBroken(msg) : say($("race-note"), msg)),
        onSettings: (m) => {
          if (m.notes) say($("race-note"), (k === "a" ? "Left" : "Right") + " racer: " + m.notes);
          race[k === "a" ? 0 : 1].lambda = m.settings.lambda;
          raceStatus();
        },
        onIteration: () => raceStatus(),
      })));
    }
    return Promise.all(race.map((l) => l.whenReady));
  };
  // A race worker that fails to load or crashes: both lanes are dropped (their workers ended)
  // and Start race is live again, so the next press starts two fresh workers.
  const raceBroken = (msg) => {
    for (const l of race.splice(0)) { l.worker.terminate(); l.player.free(); }
    say($("race-note"), "The race stopped: " + msg + ". Press Start race to try again with new workers.");
    $("race-start").disabled = false; $("race-stop").disabled = true;
  };
  const raceStatus = () => {
    for (const [i, k] of ["a", "b"].entries()) {
      const l = race[i], h = l.history.at(-1);
      const lam = l.lambda === undefined ? "" : ` (λ = ${l.lambda})`;
      $("race-status-" + k).textContent = (i === 0 ? "left" : "right") + lam + ": " +
        (h ? `iteration ${h.iteration}, ${(h.total_steps).toLocaleString()} steps; ` : "starting; ") +
        (l.walkedAt ? `${passed(l.task)} at iteration ${l.walkedAt.iteration}, after ${l.walkedAt.secs.toFixed(0)} s` : schema.words[l.task].not_yet);
    }
  };
  // Until a lane has a policy to replay, it shows its walker standing at the start, drawn once
  // by an untrained player of the page's task (the frame loop draws only lanes with a history).
  const standing = () => {
    let still = null;
    try {
      for (const [i, k] of ["a", "b"].entries()) {
        if (race[i] && race[i].history.length) continue;
        still = still || new ctx.glue.WalkerPlayer(task);
        const c = $("race-stage-" + k);
        still.draw(c, fit(c));
      }
    } catch (err) {
      say($("race-note"), String(err.message || err));
    } finally {
      if (still) still.free();
    }
  };
  $("race-start").onclick = async () => {
    $("race-start").disabled = true;
    if (!race.length || race.some((l) => !l.ready)) say($("race-note"), "Starting the two race workers…");
    try { await raceLanes(); } catch (_) { return; } // raceBroken has said why and re-enabled Start
    main_.pause(); syncButtons();
    say($("race-note"), "");
    for (const [i, k] of ["a", "b"].entries()) {
      const s = { ...settings(), seed: Number($("race-seed").value), lambda: Number($("race-lambda-" + k).value),
        collectors: Math.max(1, Math.min(most, Math.floor(cores / 2))) };
      race[i].lambda = s.lambda;
      race[i].reset(s);
      race[i].train(s);
    }
    $("race-start").disabled = true; $("race-stop").disabled = false;
    raceStatus();
  };
  $("race-stop").onclick = () => {
    for (const l of race) l.pause();
    $("race-start").disabled = false; $("race-stop").disabled = true;
  };

  // The animation loop: every lane's player advances by the frame's time; each draw is
  // guarded so one failure cannot stop the others.
  let last = performance.now(), prevFrame = performance.now(), gaitAt = -Infinity, gaitPush = null, stillAt = -Infinity;
  const frameTimes = [], frameGaps = [];
  function frame(now) {
    const t0 = performance.now();
    const dt = Math.min(0.1, (now - last) / 1000);
    last = now;
    if (playing) main_.advance(dt * Number($("speed").value));
    // A paused replay changes only when a policy, a push or a resize arrives: redrawn four
    // times a second then, not every frame, so the workers get the CPU a frame would cost.
    const still = !playing && now - stillAt < 250 && now >= stillAt;
    if (!still) stillAt = now;
    if (!still) try { main_.draw(stage); } catch (e) { note(String(e.message || e)); }
    // The episode's readout, five times a second: a number rewritten every frame cannot be read,
    // and its layout and paint each frame cost the workers CPU (book/src/measured.md).
    if (now - gaitAt >= 200 || now < gaitAt || pushed !== gaitPush) {
      gaitAt = now; gaitPush = pushed; // a push is shown at once
      // The gait measures are the biped's two-footed ones: null for another body.
      const g = JSON.parse(main_.player.gait());
      const p = main_.player, t = p.time(), up = p.head_up();
      setText($("gait"), up.length ? `this episode: ${num(t, 1)} s, head at ${num(up[0], 2)} m (standing line ${num(up[1], 2)} m), above the line for ${num(up[2], 1)} s (the test needs the last ${num(up[3], 0)} s); episodes ${p.episodes()}` : (g ? `this episode: speed ${num(g.speed, 2)} m/s, mean torso tilt ${num(g.mean_tilt_deg, 1)}°, ` +
        `${g.touchdowns} foot touch-downs, ${g.touchdowns > 1 ? `landing foot ahead ${Math.round(100 * g.ahead_fraction)} %, leading foot changes ${Math.round(100 * g.lead_change_fraction)} %, left foot in front ${Math.round(100 * g.front_share[0])} % of the time` : "no steps yet"}; `
        : `this episode: ${num(p.distance(), 1)} m in ${num(t, 1)} s (speed ${num(t > 0 ? p.distance() / t : NaN, 2)} m/s); gait measures n/a (the biped's, for two feet); `) +
        `episodes ${main_.player.episodes()}, falls ${main_.player.falls()}` + (pushed && now < pushed.until ? `; pushed with (${pushed.ix.toFixed(0)}, ${pushed.iy.toFixed(0)}) N·s` : ""));
    }
    for (const [i, k] of ["a", "b"].entries()) {
      if (!race[i] || !race[i].history.length) continue;
      if (playing) race[i].advance(dt);
      if (!still) try { race[i].draw($("race-stage-" + k)); } catch (e) { say($("race-note"), String(e.message || e)); }
    }
    frameTimes.push(performance.now() - t0);
    frameGaps.push(now - prevFrame);
    prevFrame = now;
    if (frameTimes.length >= 600) {
      const p95 = (xs) => xs.slice().sort((a, b) => a - b)[Math.floor(0.95 * xs.length)];
      const work = p95(frameTimes), gap = p95(frameGaps.slice(1));
      const racing = race.some((l) => l.training);
      probe.frameP95.push({ work, gap, training: main_.training, racing });
      $("measured").textContent = `Measured here: main-thread work per frame p95 ${work.toFixed(2)} ms, frame-to-frame p95 ${gap.toFixed(1)} ms over the last ${frameTimes.length} frames` +
        (main_.training ? " (while training)" : racing ? " (during a race)" : "") +
        (workerMemory ? `; worker wasm memory ${(workerMemory / 1048576).toFixed(1)} MiB` : "") + ".";
      frameTimes.length = 0;
      frameGaps.length = 0;
    }
    requestAnimationFrame(frame);
  }
  requestAnimationFrame(frame);
  main_.drawCurves();
  // The race's empty axes, until its lanes exist and draw their own.
  for (const k of ["a", "b"]) {
    try { ctx.glue.walker_draw_curves($("race-curves-" + k), "[]", fit($("race-curves-" + k)), true, task); }
    catch (err) { say($("race-note"), String(err.message || err)); }
  }
  standing();
  addEventListener("resize", standing);
}

main().catch((e) => {
  document.getElementById("how").textContent = "The walker could not start (" + (e.message || e) + "). Serve the site over http, not file://.";
});
