// The walker's trainer in a module Web Worker: one iteration at a time, posting the statistics
// and a policy snapshot after each, so the page stays responsive and can pause between them.
import init, { WalkerTrainer } from "./pkg/gae_walker.js";

// The page sends its compiled module first (see walker.js), so it is fetched and compiled once.
let gotModule;
const ready = new Promise((resolve) => { gotModule = resolve; }).then((module) => init({ module_or_path: module }));
let wasm = null;
ready.then((w) => { wasm = w; });
let trainer = null;
let running = false;

async function loop() {
  while (running && trainer) {
    const t0 = performance.now();
    let stats;
    try {
      stats = JSON.parse(trainer.iterate());
    } catch (e) {
      running = false;
      postMessage({ type: "error", message: String(e && e.message || e) });
      return;
    }
    const ms = performance.now() - t0;
    // The worker's wasm memory travels with each report so the page (and its benchmark) can
    // show that long training does not grow it.
    postMessage({ type: "iteration", stats, ms, memory: wasm ? wasm.memory.buffer.byteLength : 0, policy: trainer.policy_json() });
    await new Promise((r) => setTimeout(r, 0)); // let pause/settings messages in
  }
}

onmessage = async (e) => {
  if (e.data.type === "module") { gotModule(e.data.module); return; }
  await ready;
  const m = e.data;
  if (m.type === "reset") {
    running = false;
    trainer = new WalkerTrainer(m.seed >>> 0, m.gamma, m.lambda, m.kl, m.batch >>> 0);
    // The constructor clamps silently; setting the same values again returns the notes to show.
    const notes = trainer.set_settings(m.gamma, m.lambda, m.kl, m.batch >>> 0);
    postMessage({ type: "settings", settings: JSON.parse(trainer.settings()), notes });
  } else if (m.type === "train") {
    if (!trainer) trainer = new WalkerTrainer(m.seed >>> 0, m.gamma, m.lambda, m.kl, m.batch >>> 0);
    if (!running) { running = true; loop(); }
  } else if (m.type === "pause") {
    running = false;
  } else if (m.type === "settings" && trainer) {
    const notes = trainer.set_settings(m.gamma, m.lambda, m.kl, m.batch >>> 0);
    postMessage({ type: "settings", settings: JSON.parse(trainer.settings()), notes });
  } else if (m.type === "fault" && trainer) {
    trainer.inject_fault();
  }
};
