// Browser benchmark: every widget on the embed page in headless Chromium. Prints, per widget
// control, the median and the slowest of 20 presses (a slider move or a button click), and the
// page's memory before and after 1,000 presses of its first button. Measures; asserts nothing.
//
// A press is timed as a reader feels it: one press per displayed frame (Chrome hands a dragged
// slider's moves to the page once a frame too), from the event to the canvas's pixels. The
// chart is rasterised when the canvas is next read or painted, so each press ends by reading one
// pixel back, which makes the raster part of the press rather than of some later press. When a
// press leaves work for the widget's pump, every pump frame is timed the same way (its callback
// and its raster) until the work is done (at most 90 frames), and the press counts as its
// slowest part. No warm-up by the benchmark: the first press of a control, a second after the
// widget mounted, is part of its 20 (its time is printed too). Back-to-back presses with no frame
// between (this benchmark until 2026-12-18) let a dozen drawings pile up unrasterised, and
// charged them all to whichever press overflowed the canvas's recording.
//
// `node tests/bench-web.mjs site [--dpr N] [NAME ...]`: only those widgets (default: every one),
// at N device pixels per CSS pixel (default 2).
import { loadavg } from "node:os";
import { serve, launch } from "./smoke.mjs";

const args = process.argv.slice(2);
const root = args[0] && !args[0].startsWith("--") ? args.shift() : "site";
let dpr = 2;
const only = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === "--dpr") dpr = Number(args[++i]);
  else only.push(args[i]);
}
if (!(dpr > 0)) throw new Error("--dpr needs a positive number");
/// Presses per control; the slowest of them is the p95 the targets name (20 presses: the 19th
/// of 20 in order is floor(0.95 × 20), so in practice the slowest).
const PRESSES = 20;
/// Most pump frames watched after one press (a cart-pole training run takes many more; the
/// frames seen are a fair sample of them).
const MAX_PUMP_FRAMES = 90;
/// Milliseconds between the widget's mounting and the first press.
const SETTLE_MS = 1000;

const server = await serve(root);
const base = `http://127.0.0.1:${server.address().port}/`;
const browser = await launch();
const ctx = await browser.newContext({ viewport: { width: 820, height: 900 }, deviceScaleFactor: dpr });
// Every animation-frame callback is timed with the raster of what it drew (the pump draws in
// them), into window.__benchFrames while window.__benchWatch is set.
await ctx.addInitScript(() => {
  const raf = window.requestAnimationFrame.bind(window);
  window.__benchRaf = raf; // the benchmark's own waits, untimed
  window.__benchFrames = [];
  window.__benchFlush = () => {
    const c = document.querySelector(".gae-widget canvas");
    if (c && c.width > 0) c.getContext("2d").getImageData(0, 0, 1, 1);
  };
  window.requestAnimationFrame = (cb) => raf((ts) => {
    const t = performance.now();
    cb(ts);
    if (window.__benchWatch) {
      window.__benchFlush();
      window.__benchFrames.push(performance.now() - t);
    }
  });
});
const results = [];
// Timings on a shared machine mean little without the load they were taken under.
const load = () => loadavg().map((x) => x.toFixed(2)).join(", ");
const loadBefore = load();
try {
  const page = await ctx.newPage();
  await page.goto(base + "embed.html?widget=lambda-bars");
  const names = await page.evaluate(async () => JSON.parse((await window.gaeWidgets.load()).catalog()).map((e) => e.name));
  await page.close();
  for (const name of names.filter((n) => only.length === 0 || only.includes(n))) {
    const p = await ctx.newPage();
    await p.goto(`${base}embed.html?widget=${name}`);
    await p.evaluate(() => window.gaeWidgets.ready);
    // A reader looks at a widget for a moment before pressing anything: the page uses that
    // idle time (the warm-up in src/web/mounted.rs).
    await p.waitForTimeout(SETTLE_MS);
    const r = await p.evaluate(async ([PRESSES, MAX_PUMP_FRAMES]) => {
      const el = document.querySelector(".gae-widget");
      const h = el.gaeHandle;
      const frame = () => new Promise((resolve) => window.__benchRaf(() => setTimeout(resolve, 0)));
      // One press: its own time (event, model, redraw, raster), then its pump frames.
      const press = async (f) => {
        await frame();
        const t = performance.now();
        f();
        const handler = performance.now() - t;
        window.__benchFlush();
        const own = performance.now() - t;
        window.__benchFrames = [];
        window.__benchWatch = true;
        for (let i = 0; i < MAX_PUMP_FRAMES && h.busy(); i++) await frame();
        window.__benchWatch = false;
        const pumped = window.__benchFrames;
        return { own, handler, pumped: pumped.length, slowestFrame: Math.max(0, ...pumped), worst: Math.max(own, ...pumped) };
      };
      const stats = (rs) => {
        const s = rs.map((r) => r.worst).sort((a, b) => a - b);
        const pumped = rs.filter((r) => r.pumped > 0);
        return {
          median: s[Math.floor(s.length / 2)], p95: s[Math.floor(s.length * 0.95)], max: s[s.length - 1],
          first: rs[0].worst, n: s.length,
          ownMax: Math.max(...rs.map((r) => r.own)),
          handlerMedian: rs.map((r) => r.handler).sort((a, b) => a - b)[Math.floor(rs.length / 2)],
          pumpFrames: pumped.reduce((a, r) => a + r.pumped, 0),
          pumpMax: Math.max(0, ...pumped.map((r) => r.slowestFrame)),
        };
      };
      const out = { sliders: {}, actions: {} };
      for (const input of el.querySelectorAll("input[type=range]")) {
        const key = input.dataset.key, lo = +input.min, hi = +input.max, orig = input.value;
        const at = (i) => String(lo + ((i * 37) % 41) / 40 * (hi - lo));
        const rs = [];
        for (let i = 1; i <= PRESSES; i++) rs.push(await press(() => { input.value = at(i); input.dispatchEvent(new Event("input")); }));
        h.set(key, orig);
        h.finish();
        out.sliders[key] = stats(rs);
      }
      const buttons = Array.from(el.querySelectorAll(".gae-actions .gae-button")); // not the share row
      for (const b of buttons) {
        const rs = [];
        for (let i = 0; i < PRESSES; i++) rs.push(await press(() => b.click()));
        out.actions[b.textContent] = stats(rs);
      }
      h.finish();
      if (buttons.length) {
        const b = buttons[0];
        for (let i = 0; i < 100; i++) b.click(); // warm-up
        const before = { wasm: window.gaeWidgets.wasmBytes(), js: performance.memory ? performance.memory.usedJSHeapSize : 0 };
        for (let i = 0; i < 1000; i++) b.click();
        const after = { wasm: window.gaeWidgets.wasmBytes(), js: performance.memory ? performance.memory.usedJSHeapSize : 0 };
        out.memory = { action: b.textContent, before, after };
      }
      return out;
    }, [PRESSES, MAX_PUMP_FRAMES]);
    results.push({ name, ...r });
    await p.close();
  }
} finally {
  await browser.close();
  server.close();
}
console.log(`device pixel ratio ${dpr}; ${PRESSES} presses per control, one per frame, each with its raster and pump frames; first press ${SETTLE_MS} ms after mounting`);
console.log(`load average (1, 5, 15 min): ${loadBefore} before, ${load()} after`);
const f = (x) => x.toFixed(1);
const line = (v) => {
  const over = v.max > 16 ? "  OVER 16 ms" : "";
  const pump = v.pumpFrames ? `; ${v.pumpFrames} pump frames, slowest ${f(v.pumpMax)}` : "";
  return `median ${f(v.median)} ms, max ${f(v.max)} ms (first ${f(v.first)}; press alone max ${f(v.ownMax)}, before raster median ${f(v.handlerMedian)}${pump})${over}`;
};
for (const r of results) {
  console.log(`\n${r.name}`);
  for (const [k, v] of Object.entries(r.sliders)) console.log(`  slider ${k}: ${line(v)}`);
  for (const [k, v] of Object.entries(r.actions)) console.log(`  button "${k}": ${line(v)}`);
  if (r.memory) {
    const m = r.memory;
    console.log(`  memory over 1000 × "${m.action}": wasm ${(m.before.wasm / 1048576).toFixed(1)} → ${(m.after.wasm / 1048576).toFixed(1)} MiB, JS heap ${(m.before.js / 1048576).toFixed(1)} → ${(m.after.js / 1048576).toFixed(1)} MiB`);
  }
}
