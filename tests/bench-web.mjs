// Browser benchmark: every widget on the embed page in headless Chromium. Prints, per widget,
// the median and 95th-percentile time of a slider change (model + redraw) and of each button,
// and the page's memory before and after 1,000 resamples. Measures; asserts nothing.
import { loadavg } from "node:os";
import { serve, launch } from "./smoke.mjs";

const root = process.argv[2] || "site";
// `node tests/bench-web.mjs site [NAME ...]`: only those widgets (default: every one).
const only = process.argv.slice(3);
const server = await serve(root);
const base = `http://127.0.0.1:${server.address().port}/`;
const browser = await launch();
const ctx = await browser.newContext({ viewport: { width: 820, height: 900 }, deviceScaleFactor: 2 });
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
    const r = await p.evaluate(async () => {
      const el = document.querySelector(".gae-widget");
      const h = el.gaeHandle;
      const stats = (xs) => { const s = [...xs].sort((a, b) => a - b); return { median: s[Math.floor(s.length / 2)], p95: s[Math.floor(s.length * 0.95)], n: s.length }; };
      const time = (f) => { const t = performance.now(); f(); return performance.now() - t; };
      const out = { sliders: {}, actions: {} };
      for (const input of el.querySelectorAll("input[type=range]")) {
        const key = input.dataset.key, lo = +input.min, hi = +input.max, orig = input.value;
        const xs = [];
        const at = (i) => String(lo + ((i * 37) % 41) / 40 * (hi - lo));
        // Warm-up first: the engine compiles hot wasm functions with its optimising tier.
        for (let i = 0; i < 20; i++) h.set(key, at(i));
        for (let i = 0; i < 41; i++) xs.push(time(() => h.set(key, at(i))));
        h.set(key, orig);
        out.sliders[key] = stats(xs.slice(1));
      }
      const buttons = Array.from(el.querySelectorAll(".gae-actions .gae-button")); // not the share row
      for (const b of buttons) {
        const xs = [];
        for (let i = 0; i < 5; i++) b.click();
        for (let i = 0; i < 21; i++) xs.push(time(() => b.click()));
        out.actions[b.textContent] = stats(xs.slice(1));
      }
      if (buttons.length) {
        const b = buttons[0];
        for (let i = 0; i < 100; i++) b.click(); // warm-up
        const before = { wasm: window.gaeWidgets.wasmBytes(), js: performance.memory ? performance.memory.usedJSHeapSize : 0 };
        for (let i = 0; i < 1000; i++) b.click();
        const after = { wasm: window.gaeWidgets.wasmBytes(), js: performance.memory ? performance.memory.usedJSHeapSize : 0 };
        out.memory = { action: b.textContent, before, after };
      }
      return out;
    });
    results.push({ name, ...r });
    await p.close();
  }
} finally {
  await browser.close();
  server.close();
}
console.log(`load average (1, 5, 15 min): ${loadBefore} before, ${load()} after`);
const ms = (x) => `${x.median.toFixed(2)} ms (p95 ${x.p95.toFixed(2)})`;
for (const r of results) {
  console.log(`\n${r.name}`);
  for (const [k, v] of Object.entries(r.sliders)) console.log(`  slider ${k}: median ${ms(v)}`);
  for (const [k, v] of Object.entries(r.actions)) console.log(`  button "${k}": median ${ms(v)}`);
  if (r.memory) {
    const m = r.memory;
    console.log(`  memory over 1000 × "${m.action}": wasm ${(m.before.wasm / 1048576).toFixed(1)} → ${(m.after.wasm / 1048576).toFixed(1)} MiB, JS heap ${(m.before.js / 1048576).toFixed(1)} → ${(m.after.js / 1048576).toFixed(1)} MiB`);
  }
}
