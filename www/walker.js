// The walker page's main thread: replays the latest policy at 60 fps, draws the curves when new
// statistics arrive, and talks to the training worker.
import init, { WalkerPlayer, walker_draw_curves } from "./pkg/gae_walker.js";

const $ = (id) => document.getElementById(id);
const STORE = "gae-walker-policy";
const note = (text) => { $("note").textContent = text || ""; $("note").hidden = !text; };

function fit(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  return dpr;
}

async function main() {
  // Compiled once here and handed to the worker, so the page downloads the module only once.
  const compiled = await WebAssembly.compileStreaming(fetch(new URL("./pkg/gae_walker_bg.wasm", import.meta.url)));
  const wasm = await init({ module_or_path: compiled });
  const player = new WalkerPlayer();
  const history = [];
  // For the page test and benchmark: native and browser runs must agree, and frame times and
  // memory are read from here.
  window.walkerHistory = history;
  const probe = (window.walkerProbe = { frameP95: [], workerMemory: [], pageWasmMemory: () => wasm.memory.buffer.byteLength, policy: () => lastPolicy });
  let lastPolicy = null;
  let training = false;
  const frameTimes = [];
  let workerMemory = 0;
  const num = (v, digits) => (typeof v === "number" && isFinite(v) ? v.toFixed(digits) : "–");
  const sci = (v, digits) => (typeof v === "number" && isFinite(v) ? v.toExponential(digits) : "–");

  function show(json, source) {
    try {
      const how = player.load(json);
      lastPolicy = json;
      $("how").textContent = source + ": " + how;
      return true;
    } catch (e) {
      note("That policy file was refused (" + (e.message || e) + "); the current policy is kept.");
      return false;
    }
  }

  async function shipped() {
    try {
      const r = await fetch("assets/walker-policy.json");
      if (!r.ok) throw new Error("HTTP " + r.status);
      show(await r.text(), "Shipped policy");
    } catch (e) {
      $("how").textContent = "No shipped policy could be loaded (" + e.message + "): press Train.";
    }
  }
  const saved = localStorage.getItem(STORE);
  if (!(saved && show(saved, "Last policy (kept in this browser)"))) await shipped();

  const worker = new Worker(new URL("./walker-worker.js", import.meta.url), { type: "module" });
  worker.postMessage({ type: "module", module: compiled });
  const settings = () => ({
    seed: Number($("seed").value), gamma: Number($("gamma").value), lambda: Number($("lambda").value),
    kl: Number($("kl").value), batch: Number($("batch").value),
  });
  worker.onmessage = (e) => {
    const m = e.data;
    if (m.type === "iteration") {
      // The curves need five numbers per iteration; keeping only those, and thinning the
      // older half when the run gets long, holds the page's memory flat over hours.
      const { iteration, total_steps, mean_return, mean_length_s, eval_distance, eval_fell } = m.stats;
      history.push({ iteration, total_steps, mean_return, mean_length_s, eval_distance, eval_fell });
      if (history.length > 1500) {
        const keep = history.filter((_, i) => i >= 750 || i % 2 === 0);
        history.length = 0;
        history.push(...keep);
      }
      player.update(m.policy);
      lastPolicy = m.policy;
      try { localStorage.setItem(STORE, m.policy); } catch (_) { /* storage full or disabled */ }
      $("how").textContent = "Training in this browser: iteration " + m.stats.iteration + ", " + m.stats.total_steps.toLocaleString() + " steps";
      drawCurves();
      describe(m.stats, m.ms);
      workerMemory = m.memory;
      probe.workerMemory.push(m.memory);
    } else if (m.type === "settings") {
      const s = m.settings;
      $("gamma").value = s.gamma; $("lambda").value = s.lambda; $("kl").value = s.max_kl; $("batch").value = s.batch;
      note(m.notes || "");
    } else if (m.type === "error") {
      note("Training stopped: " + m.message);
    }
  };

  function describe(s, ms) {
    const cg = (s.cg_residuals || []).map((r) => sci(r, 1)).join(" ");
    const ev = s.vf_explained_variance || [], vc = s.vf_constraint || [];
    $("update").textContent =
      `iteration ${s.iteration}: ${s.accepted ? "step kept" : "step rejected (" + (s.rejection || "") + ")"}\n` +
      `mean KL ${num(s.kl, 4)} nats (bound ${$("kl").value}), line-search backtracks ${s.backtracks}, full-step scale β ${sci(s.beta, 2)}\n` +
      `surrogate improvement: expected ${sci(s.expected_improvement, 2)}, actual ${sci(s.actual_improvement, 2)}\n` +
      `CG residuals: ${cg}\n` +
      `value fit: explained variance ${num(ev[0], 2)} → ${num(ev[1], 2)}, eq. 30 constraint ${sci(vc[0], 2)} ≤ ε ${num(vc[1], 3)}\n` +
      `policy entropy ${num(s.entropy, 2)} nats; evaluation episode ${num(s.eval_distance, 1)} m${s.eval_fell ? " (fell)" : ""}\n` +
      `batches discarded for NaN/inf: ${s.discarded}; iteration took ${num(ms / 1000, 2)} s in the worker ` +
      `(${Math.round(s.total_steps / s.iteration / (ms / 1000)).toLocaleString()} steps/s including the update)`;
  }

  function drawCurves() {
    const c = $("curves");
    try { walker_draw_curves(c, JSON.stringify(history), fit(c)); } catch (e) { note(String(e.message || e)); }
  }

  $("train").onclick = () => {
    worker.postMessage({ type: "train", ...settings() });
    training = true; $("train").disabled = true; $("pause").disabled = false;
  };
  $("pause").onclick = () => {
    worker.postMessage({ type: "pause" });
    training = false; $("train").disabled = false; $("pause").disabled = true;
  };
  $("reset").onclick = () => {
    worker.postMessage({ type: "reset", ...settings() });
    history.length = 0; drawCurves();
    training = false; $("train").disabled = false; $("pause").disabled = true;
    $("update").textContent = "New run (seed " + $("seed").value + "): press Train.";
  };
  for (const id of ["gamma", "lambda", "kl", "batch"]) {
    $(id).onchange = () => worker.postMessage({ type: "settings", ...settings() });
  }
  $("fault").onclick = () => worker.postMessage({ type: "fault" });
  $("shipped").onclick = shipped;
  $("save").onclick = () => {
    if (!lastPolicy) { note("No policy to save yet."); return; }
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([lastPolicy], { type: "application/json" }));
    a.download = "walker-policy.json";
    a.click();
    URL.revokeObjectURL(a.href);
  };
  $("load").onchange = async (e) => {
    const file = e.target.files[0];
    if (!file) return;
    if (show(await file.text(), "Loaded " + file.name)) note("");
    e.target.value = "";
  };

  let last = performance.now(), owed = 0, prevFrame = performance.now();
  const frameGaps = [];
  function frame(now) {
    const t0 = performance.now();
    owed += Math.min(0.1, (now - last) / 1000) * Number($("speed").value);
    last = now;
    const dt = player.control_dt();
    while (owed >= dt) { player.step(); owed -= dt; }
    const c = $("stage");
    try { player.draw(c, fit(c)); } catch (e) { note(String(e.message || e)); }
    frameTimes.push(performance.now() - t0);
    frameGaps.push(now - prevFrame);
    prevFrame = now;
    if (frameTimes.length >= 600) {
      const p95 = (xs) => xs.slice().sort((a, b) => a - b)[Math.floor(0.95 * xs.length)];
      const work = p95(frameTimes), gap = p95(frameGaps.slice(1));
      probe.frameP95.push({ work, gap, training });
      $("measured").textContent = `Measured here: main-thread work per frame p95 ${work.toFixed(2)} ms, frame-to-frame p95 ${gap.toFixed(1)} ms over the last ${frameTimes.length} frames` +
        (training ? " (while training)" : "") +
        (workerMemory ? `; worker wasm memory ${(workerMemory / 1048576).toFixed(1)} MiB` : "") + ".";
      frameTimes.length = 0;
      frameGaps.length = 0;
    }
    requestAnimationFrame(frame);
  }
  requestAnimationFrame(frame);
  drawCurves();
}

main().catch((e) => {
  document.getElementById("how").textContent = "The walker could not start (" + (e.message || e) + "). Serve the site over http, not file://.";
});
