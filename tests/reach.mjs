// Reach test: byte budgets, the embed kit from another origin, and an accessibility audit, with one
// site build and one browser. `node tests/reach.mjs site [bytes|embed|axe ...]` (default: all).
//
// - bytes: every page is loaded in a fresh browser context; each response body is gzipped here
//   (zlib level 9, as `gzip -9`) and summed per page; fails over budget and prints the numbers.
// - embed: a host page served from a second port embeds two widgets by iframe (the resize message
//   must arrive and the frame fit its content) and two by <gae-widget> (they draw, an attribute
//   change redraws, a bad attribute gives a note); then the gallery's snippets, copied out of the
//   page, are pasted into a second host page and must reproduce the preview's state.
// - axe: axe-core on every page of the site, the gallery and the embed page, in mdBook's light
//   and navy themes; fails on any serious or critical violation.
import { createServer } from "node:http";
import { readFile } from "node:fs/promises";
import { extname, join, normalize } from "node:path";
import { gzipSync } from "node:zlib";
import { launch, pages as sitePages } from "./smoke.mjs";

const root = process.argv[2] || "site";
const only = process.argv.slice(3);
const want = (part) => only.length === 0 || only.includes(part);
const KB = 1000;
// The walker page's budget is issue 11's 700 KB, page and worker together; it measured 783 KB
// before its module's box-only contact dispatcher, its wasm-walker profile and the on-demand
// race workers, 632 KB after (book/src/measured.md, "Bytes per page").
const BUDGET = { chapter: 450 * KB, chapterWasm: 250 * KB, embed: 300 * KB, walker: 700 * KB };
const TYPES = { ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".css": "text/css",
  ".wasm": "application/wasm", ".json": "application/json", ".png": "image/png", ".svg": "image/svg+xml",
  ".woff2": "font/woff2", ".woff": "font/woff", ".ttf": "font/ttf", ".ico": "image/x-icon" };

/// A static server like `make serve`'s: wasm MIME type, and CORS open to every origin.
/// `pages` maps extra paths to in-memory HTML (the host pages).
function serve(dir, pages = {}) {
  const server = createServer(async (req, res) => {
    const path = normalize(decodeURIComponent(new URL(req.url, "http://x").pathname)).replace(/^(\.\.[/\\])+/, "");
    const headers = { "access-control-allow-origin": "*" };
    if (pages[path] !== undefined) {
      res.writeHead(200, { ...headers, "content-type": "text/html" });
      res.end(typeof pages[path] === "function" ? pages[path]() : pages[path]);
      return;
    }
    if (!dir) { res.writeHead(404, headers); res.end("not found"); return; }
    let file = join(dir, path);
    if (file.endsWith("/")) file = join(file, "index.html");
    try {
      const body = await readFile(file);
      res.writeHead(200, { ...headers, "content-type": TYPES[extname(file)] || "application/octet-stream" });
      res.end(body);
    } catch {
      res.writeHead(404, headers);
      res.end("not found");
    }
  });
  return new Promise((resolve) => server.listen(0, "127.0.0.1", () => resolve(server)));
}

const failures = [];
const fail = (what) => { failures.push(what); console.log("  FAIL " + what); };
const kb = (n) => (n / KB).toFixed(0) + " KB";

/// Loads `url` in a fresh context and returns the gzipped bytes of everything it fetched,
/// in total and for wasm, plus how many times each wasm file was fetched.
async function pageBytes(browser, url, settle) {
  const ctx = await browser.newContext({ viewport: { width: 1100, height: 900 } });
  const seen = [];
  // Context-level events include the requests of the page's workers.
  ctx.on("response", (r) => seen.push(r.body().then((b) => ({ url: r.url(), gz: gzipSync(b, { level: 9 }).length, raw: b.length }), () => null)));
  const page = await ctx.newPage();
  await page.goto(url, { waitUntil: "load" });
  await page.evaluate(() => (window.gaeWidgets ? window.gaeWidgets.ready : null));
  if (settle) await settle(page);
  await page.waitForLoadState("networkidle");
  const rows = (await Promise.all(seen)).filter(Boolean);
  await ctx.close();
  const total = rows.reduce((s, r) => s + r.gz, 0);
  const wasm = rows.filter((r) => r.url.endsWith(".wasm"));
  const fetches = {};
  for (const r of wasm) fetches[r.url.split("/").pop()] = (fetches[r.url.split("/").pop()] || 0) + 1;
  return { total, wasm: wasm.reduce((s, r) => s + r.gz, 0), fetches, rows };
}

async function bytes(browser, base) {
  console.log("\n== bytes per page (gzip -9 of every response, fresh cache)");
  const pages = await sitePages(root);
  const chapters = [];
  for (const p of pages) {
    const html = await readFile(join(root, p), "utf8");
    if (/class="gae-widget"/.test(html) && !["embed.html", "gallery.html", "print.html"].includes(p)) chapters.push(p);
  }
  const line = (name, r, budget, wasmBudget) => {
    const over = r.total > budget || (wasmBudget && r.wasm > wasmBudget);
    const fetched = Object.entries(r.fetches).map(([f, n]) => `${f}${n > 1 ? ` ×${n}` : ""}`).join(", ");
    console.log(`  ${over ? "OVER" : "ok  "} ${name.padEnd(38)} ${kb(r.total).padStart(7)} (wasm ${kb(r.wasm)}${fetched ? ": " + fetched : ""}) budget ${kb(budget)}${wasmBudget ? `, wasm ${kb(wasmBudget)}` : ""}`);
    if (over) fail(`${name}: ${kb(r.total)} (wasm ${kb(r.wasm)}) is over budget`);
  };
  for (const p of chapters) line(p, await pageBytes(browser, base + p), BUDGET.chapter, BUDGET.chapterWasm);
  const names = JSON.parse(await (async () => {
    const ctx = await browser.newContext();
    const page = await ctx.newPage();
    await page.goto(base + "embed.html?widget=lambda-bars");
    const c = await page.evaluate(async () => (await window.gaeWidgets.load()).catalog());
    await ctx.close();
    return c;
  })()).map((w) => w.name);
  for (const n of names) line(`embed.html?widget=${n}`, await pageBytes(browser, `${base}embed.html?widget=${n}`), BUDGET.embed);
  // The walker page counts once its worker has loaded the module and reported the settings.
  const walker = await pageBytes(browser, base + "walker.html", async (page) => {
    await page.waitForFunction(() => /[0-9]/.test(document.getElementById("how").textContent), null, { timeout: 60000 }).catch(() => {});
    await page.click("#reset").catch(() => {});
    await page.waitForTimeout(1500);
  });
  line("walker.html (page + worker)", walker, BUDGET.walker);
  const gallery = await pageBytes(browser, base + "gallery.html");
  console.log(`  info ${"gallery.html (no budget)".padEnd(38)} ${kb(gallery.total).padStart(7)} (wasm ${kb(gallery.wasm)})`);
}

const inked = (page, selector) => page.evaluate((sel) => Array.from(document.querySelectorAll(sel)).map((c) => {
  if (!c.width || !c.height) return 0;
  const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] < 240 || d[i + 1] < 240 || d[i + 2] < 240)) n++;
  return n;
}), selector);

/// Each iframe's fit: its height against the embedded page's content height (cross-origin, so
/// read inside the frame through Playwright).
async function frameFits(page) {
  const out = [];
  for (const f of await page.$$("iframe")) {
    const frame = await f.contentFrame();
    await frame.waitForFunction(() => window.gaeWidgets && document.querySelector(".gae-widget[data-mounted='1']"), null, { timeout: 30000 });
    const inner = await frame.evaluate(() => ({ content: Math.ceil(document.body.getBoundingClientRect().height), scroll: document.documentElement.scrollHeight, view: document.documentElement.clientHeight }));
    const outer = await f.evaluate((el) => ({ id: el.id, height: el.getBoundingClientRect().height, got: el.dataset.gaeHeight }));
    out.push({ ...outer, ...inner, frame });
  }
  return out;
}

async function embed(browser, base) {
  console.log("\n== embed kit from another origin");
  const hostPages = {};
  const host = await serve(null, hostPages);
  const hostBase = `http://127.0.0.1:${host.address().port}/`;
  const recorder = `<script>window.resizes = []; addEventListener("message", (e) => { if (e.data && e.data.type === "gae-explained:resize") resizes.push(e.data.height); });</script>`;
  hostPages["/host.html"] = `<!doctype html><html lang="en"><head><meta charset="utf-8"><link rel="icon" href="data:,"><title>A course page</title>${recorder}
    <script src="${base}embed-helper.js" async></script></head><body style="font-family: sans-serif; max-width: 760px">
    <h1>Course notes</h1>
    <iframe id="f1" title="λ bars" src="${base}embed.html?widget=lambda-bars&amp;lambda=0.5" style="width: 100%; height: 150px; border: 0"></iframe>
    <iframe id="f2" title="k-step" src="${base}embed.html?widget=k-step&amp;k=5&amp;hide=readouts" style="width: 100%; height: 2000px; border: 0"></iframe>
    <script src="${base}gae-widget.js"></script>
    <gae-widget id="c1" name="lambda-bars" lambda="0.7" gamma="0.9" hide="readouts"></gae-widget>
    <gae-widget id="c2" name="weighted-average" lambda="banana" steps="400"></gae-widget>
    </body></html>`;
  const ctx = await browser.newContext({ viewport: { width: 900, height: 900 } });
  const wasmFetches = [];
  ctx.on("request", (r) => { if (r.url().endsWith(".wasm")) wasmFetches.push(r.url()); });
  const errors = [];
  const page = await ctx.newPage();
  page.on("pageerror", (e) => errors.push(e.message));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  await page.goto(hostBase + "host.html", { waitUntil: "load" });
  await page.waitForFunction(() => ["c1", "c2"].every((id) => document.getElementById(id).gaeHandle), null, { timeout: 30000 });
  await page.waitForFunction(() => window.resizes.length >= 2, null, { timeout: 15000 }).catch(() => {});
  await page.waitForTimeout(300); // let the last resize of each frame land
  const fits = await frameFits(page);
  const resizes = await page.evaluate(() => window.resizes.length);
  for (const f of fits) {
    const ok = f.got && Math.abs(f.height - f.content) <= 2 && f.scroll <= f.view + 1;
    console.log(`  ${ok ? "ok  " : "FAIL"} iframe ${f.id}: frame ${f.height.toFixed(0)} px, content ${f.content} px, scrolls ${f.scroll > f.view + 1}`);
    if (!ok) fail(`iframe ${f.id} does not fit: frame ${f.height} px, content ${f.content} px (resize messages: ${resizes})`);
  }
  if (resizes < 2) fail(`only ${resizes} resize messages arrived`);
  const lam = await fits[0].frame.evaluate(() => document.querySelector(".gae-widget").gaeHandle.get("lambda"));
  if (lam !== 0.5) fail(`iframe f1 shows λ = ${lam}, not 0.5`);

  const ink = await inked(page, "gae-widget canvas");
  console.log(`  custom elements drew: ${ink.join(", ")} inked pixels`);
  if (ink.length !== 2 || ink.some((n) => n < 500)) fail("a <gae-widget> did not draw: " + ink.join(", "));
  const c1 = await page.evaluate(() => { const h = document.getElementById("c1").gaeHandle; return { lambda: h.get("lambda"), gamma: h.get("gamma"), draws: h.draws() }; });
  if (c1.lambda !== 0.7 || c1.gamma !== 0.9) fail(`c1 attributes not applied: ${JSON.stringify(c1)}`);
  await page.evaluate(() => document.getElementById("c1").setAttribute("lambda", "0.3"));
  await page.waitForFunction((d) => document.getElementById("c1").gaeHandle.draws() > d, c1.draws, { timeout: 5000 }).catch(() => {});
  const after = await page.evaluate(() => { const h = document.getElementById("c1").gaeHandle; return { lambda: h.get("lambda"), draws: h.draws() }; });
  console.log(`  attribute change: λ ${c1.lambda} → ${after.lambda}, draws ${c1.draws} → ${after.draws}`);
  if (after.lambda !== 0.3 || after.draws <= c1.draws) fail(`changing c1's lambda attribute did not redraw: ${JSON.stringify(after)}`);
  const note = await page.evaluate(() => { const n = document.querySelector("#c2 .gae-note"); return n && !n.hidden ? n.textContent : ""; });
  console.log(`  bad attribute note: ${note.slice(0, 120)}`);
  if (!/banana|not a number/.test(note) || !/400|outside/.test(note)) fail("a bad <gae-widget> attribute gave no visible note: " + note);
  const widgetWasm = wasmFetches.filter((u) => u.startsWith(base) && u.includes("gae_widgets"));
  // Two iframes are two documents (one fetch each, cache permitting); the two elements share one.
  console.log(`  wasm fetches: ${wasmFetches.length} (${[...new Set(wasmFetches.map((u) => u.split("/").pop()))].join(", ")})`);
  if (widgetWasm.length > 3) fail(`the custom elements did not share one module: ${widgetWasm.length} fetches`);
  if (errors.length) fail("host page errors: " + errors.join(" | "));
  await page.close();

  // Gallery → snippet → host page.
  await ctx.grantPermissions(["clipboard-read", "clipboard-write"], { origin: base.slice(0, -1) });
  const gallery = await ctx.newPage();
  await gallery.goto(base + "gallery.html");
  await gallery.waitForFunction(() => document.body.dataset.galleryReady === "1", null, { timeout: 30000 });
  const snippets = await gallery.evaluate(async () => {
    const section = document.getElementById("lambda-bars");
    const set = (key, v) => { const i = section.querySelector(`input[data-key="${key}"]`); i.value = v; i.dispatchEvent(new Event("input", { bubbles: true })); };
    set("lambda", "0.42");
    set("gamma", "0.9");
    const copy = async (id) => {
      section.querySelector(`#${id}`).parentElement.querySelector("button").click();
      await new Promise((r) => setTimeout(r, 100));
      return navigator.clipboard.readText();
    };
    return { iframe: await copy("lambda-bars-iframe"), element: await copy("lambda-bars-element") };
  });
  await gallery.close();
  console.log("  copied from the gallery:\n    " + snippets.iframe.replace(/\n/g, "\n    ") + "\n    " + snippets.element.replace(/\n/g, "\n    "));
  hostPages["/pasted.html"] = `<!doctype html><html lang="en"><head><meta charset="utf-8"><link rel="icon" href="data:,"><title>Pasted</title>${recorder}</head><body>
    ${snippets.iframe}\n${snippets.element}</body></html>`;
  const pasted = await ctx.newPage();
  await pasted.goto(hostBase + "pasted.html");
  await pasted.waitForFunction(() => document.querySelector("gae-widget") && document.querySelector("gae-widget").gaeHandle, null, { timeout: 30000 });
  const el = await pasted.evaluate(() => { const h = document.querySelector("gae-widget").gaeHandle; return [h.get("lambda"), h.get("gamma")]; });
  await pasted.waitForFunction(() => window.resizes.length >= 1, null, { timeout: 15000 }).catch(() => {});
  await pasted.waitForTimeout(300);
  const [fit] = await frameFits(pasted);
  const inFrame = await fit.frame.evaluate(() => { const h = document.querySelector(".gae-widget").gaeHandle; return [h.get("lambda"), h.get("gamma")]; });
  const okState = el[0] === 0.42 && el[1] === 0.9 && inFrame[0] === 0.42 && inFrame[1] === 0.9;
  const okFit = Math.abs(fit.height - fit.content) <= 2;
  console.log(`  ${okState && okFit ? "ok  " : "FAIL"} pasted snippets: element λ, γ = ${el}; iframe λ, γ = ${inFrame}, frame ${fit.height.toFixed(0)} px for ${fit.content} px`);
  if (!okState) fail(`pasted gallery snippets did not reproduce λ 0.42, γ 0.9: element ${el}, iframe ${inFrame}`);
  if (!okFit) fail(`pasted iframe does not fit: ${fit.height} vs ${fit.content}`);
  await ctx.close();
  host.close();
}

async function axe(browser, base) {
  console.log("\n== axe-core: serious and critical violations (light and navy themes)");
  const source = await readFile("node_modules/axe-core/axe.min.js", "utf8");
  const urls = (await sitePages(root)).map((p) => p);
  urls.push("embed.html?widget=lambda-bars", "embed.html?widget=lambda-learning");
  let audited = 0;
  for (const theme of ["light", "navy"]) {
    const ctx = await browser.newContext({ viewport: { width: 1100, height: 900 } });
    // mdBook keeps the reader's theme choice in localStorage under this key.
    await ctx.addInitScript((t) => { try { localStorage.setItem("mdbook-theme", t); } catch {} }, theme);
    for (const u of urls) {
      const page = await ctx.newPage();
      await page.goto(base + u, { waitUntil: "load" });
      await page.evaluate(() => (window.gaeWidgets ? window.gaeWidgets.ready : null));
      if (u === "gallery.html") await page.waitForFunction(() => document.body.dataset.galleryReady === "1", null, { timeout: 30000 }).catch(() => {});
      if (u === "walker.html") await page.waitForTimeout(500);
      await page.addScriptTag({ content: source });
      const found = await page.evaluate(async () => {
        const r = await window.axe.run(document, { resultTypes: ["violations"] });
        return r.violations.filter((v) => v.impact === "serious" || v.impact === "critical")
          .map((v) => `${v.impact} ${v.id}: ${v.help} (${v.nodes.length}×, e.g. ${v.nodes[0].target.join(" ")})`);
      });
      audited++;
      if (found.length) fail(`axe ${theme} ${u}:\n    ` + found.join("\n    "));
      await page.close();
    }
    await ctx.close();
  }
  console.log(`  audited ${audited} page views`);
}

async function main() {
  const server = await serve(root);
  const base = `http://127.0.0.1:${server.address().port}/`;
  const browser = await launch();
  try {
    if (want("bytes")) await bytes(browser, base);
    if (want("embed")) await embed(browser, base);
    if (want("axe")) await axe(browser, base);
  } finally {
    await browser.close();
    server.close();
  }
  if (failures.length) {
    console.error(`\nreach: ${failures.length} failure(s):\n` + failures.join("\n"));
    process.exit(1);
  }
  console.log("\nreach: all checks passed");
}

main().catch((e) => { console.error(e); process.exit(1); });
