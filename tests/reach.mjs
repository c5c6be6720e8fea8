// Reach test: byte budgets, the embed kit from another origin, and an accessibility audit, with one
// site build and one browser. `node tests/reach.mjs site [bytes|embed|axe|svg|touch ...]` (default: all).
//
// - bytes: every page is loaded in a fresh browser context; each response body is gzipped here
//   (zlib level 9, as `gzip -9`) and summed per page; fails over budget and prints the numbers.
// - embed: a host page served from a second port embeds two widgets by iframe (the resize message
//   must arrive and the frame fit its content) and two by <gae-widget> (they draw, an attribute
//   change redraws, a bad attribute gives a note); then the gallery's snippets, copied out of the
//   page, are pasted into a second host page and must reproduce the preview's state.
// - axe: axe-core on every page of the site, the gallery and the embed page, in mdBook's light
//   and navy themes; fails on any serious or critical violation.
// - svg: "Download SVG" saves the widget's current state (a moved slider, the trust-ball's
//   steps) as a well-formed SVG described by its caption and readouts; a failure shows a note.
// - touch: a 360 px phone with touch (DPR 2) on chapter 1: a tap opens "More controls", a finger
//   drags a slider, a tap presses a guided step; the readouts follow and nothing scrolls sideways.
import { readFile } from "node:fs/promises";
import { join } from "node:path";
import { gzipSync } from "node:zlib";
import { launch, downloadText, pages as sitePages } from "./smoke.mjs";
import { serve } from "./serve.mjs";

const root = process.argv[2] || "site";
const only = process.argv.slice(3);
const want = (part) => only.length === 0 || only.includes(part);
const PARTS = ["bytes", "embed", "axe", "svg", "touch"];
// A misspelt part would otherwise run nothing and pass.
for (const p of only) if (!PARTS.includes(p)) { console.error(`reach: unknown part "${p}" (parts: ${PARTS.join(", ")})`); process.exit(2); }
const KB = 1000;
// The walker page's budget is issue 11's 700 KB, page and worker together; it measured 783 KB
// before its module's box-only contact dispatcher, its wasm-walker profile and the on-demand
// race workers, 632 KB after (book/src/measured.md, "Bytes per page").
// The chapters' wasm budget went from 250 to 260 KB on 2026-12-18, said, not silently: the lesson's
// exact gradient-bias and GAE-moment readouts, the page edge's native logic (src/page, the
// handle's listener bookkeeping) and the one-declaration parameters grew the widgets module from
// 245 to 255 KB gzipped (measured.md, "Bytes"); the page budget of 450 KB still holds.
// On 2026-12-24 both went up by 2 KB, said here: λ learning's training in frame-sized slices
// (Trainer::advance with a resumable CG and eq. 30 fit) added 1.7 KB gzipped to the module, and
// chapter 8, the heaviest page, stood at 449 of its 450 KB (measured.md, "Bytes").
// On 2026-12-25 the walker's went from 700 to 705 KB, said here: the page's learner hands each
// iteration's value fit to a collector and takes its policy step meanwhile (issue 21), which
// made two workers' training 76 % of one worker's time instead of 88 % and added 7 KB gzipped to
// the module; leaving out code its page never runs (the plain value fit, mirrored samples) took
// 2 KB back, and the page stood at 702 KB (measured.md, "Bytes").
// Later on 2026-12-25 the site build began serving the pages' JavaScript minified (terser; www/
// keeps the source): the walker page fell from 705 to 691 KB and chapter 8 from 451 to 444 KB,
// so the page budgets went back to 700 and 450 KB.
// Chapter 8 alone has 470 KB from the same day on, said here: issue 17 asks for each task's λ
// study as a figure beside its table, and getting up's figure (23 KB gzipped: 500 iterations of
// five curves and their bands) had been only a link because the page stood at 444 of its 450 KB.
// Its figures are images below the fold; they stay eager so that a printed chapter has them.
const BUDGET = { chapter: 450 * KB, chapterWasm: 262 * KB, embed: 300 * KB, walker: 700 * KB };
/// Chapters whose budget is not `BUDGET.chapter`, each with its reason above.
const CHAPTER_BUDGET = { "ch08.html": 470 * KB };
/// A static server like `make serve`'s, with CORS open to every origin (the host pages load
/// the widgets from another origin).
const CORS = { "access-control-allow-origin": "*" };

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

/// Chapter 5 includes the estimator's Rust source: its highlighter (hljs-full.js, 46 KB gzipped)
/// must wait until the code block comes near the screen, then colour it.
async function lazyHighlighter(browser, base) {
  const ctx = await browser.newContext({ viewport: { width: 1100, height: 900 } });
  const page = await ctx.newPage();
  const fetched = [];
  page.on("request", (r) => { if (r.url().endsWith("hljs-full.js")) fetched.push(Date.now()); });
  await page.goto(base + "ch05.html", { waitUntil: "load" });
  await page.waitForLoadState("networkidle");
  const atLoad = fetched.length;
  await page.locator("pre code").first().scrollIntoViewIfNeeded();
  const coloured = await page.waitForFunction(() => document.querySelector("pre code .hljs-keyword"), null, { timeout: 15000 }).then(() => true, () => false);
  await ctx.close();
  console.log(`  ${atLoad === 0 && coloured ? "ok  " : "FAIL"} ch05.html code highlighter: fetched at load ${atLoad}×, coloured after scrolling to the code: ${coloured}`);
  if (atLoad !== 0) fail("ch05.html fetched the code highlighter before its code block was near the screen");
  if (!coloured) fail("ch05.html: the code block was not highlighted after scrolling to it");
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
  for (const p of chapters) line(p, await pageBytes(browser, base + p), CHAPTER_BUDGET[p] ?? BUDGET.chapter, BUDGET.chapterWasm);
  await lazyHighlighter(browser, base);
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
  const host = await serve(null, { pages: hostPages, headers: CORS });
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

/// Saves the SVG of the widget in `scope` through its "Download SVG" button and returns
/// { name, text } of the file, or { error } with the widget's visible note.
async function downloadSvg(page, scope) {
  const button = page.locator(`${scope} .gae-share-button`, { hasText: "Download SVG" });
  const got = page.waitForEvent("download", { timeout: 10000 }).catch((e) => ({ failed: e.message }));
  await button.click();
  const d = await got;
  if (d.failed) return { error: await page.locator(`${scope} .gae-note`).textContent() };
  return { name: d.suggestedFilename(), text: await downloadText(d) };
}

/// What a downloaded SVG holds, parsed by the browser: well-formed, its size, title, description
/// and drawn text.
const parseSvg = (page, text) => page.evaluate((t) => {
  const doc = new DOMParser().parseFromString(t, "image/svg+xml");
  const root = doc.documentElement;
  const ok = root.nodeName === "svg" && !doc.querySelector("parsererror");
  const texts = Array.from(doc.querySelectorAll("text")).map((e) => e.textContent);
  return { ok, width: +root.getAttribute("width"), height: +root.getAttribute("height"),
    title: doc.querySelector("title")?.textContent || "", desc: doc.querySelector("desc")?.textContent || "",
    texts, sizes: Array.from(doc.querySelectorAll("text")).map((e) => +e.getAttribute("font-size")) };
}, text);

async function svg(browser, base) {
  console.log("\n== SVG download: the widget's current state, well-formed, described");
  const ctx = await browser.newContext({ viewport: { width: 900, height: 900 }, acceptDownloads: true });
  const errors = [];
  const page = await ctx.newPage();
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(base + "embed.html?widget=weighted-average", { waitUntil: "load" });
  await page.evaluate(() => window.gaeWidgets.ready);
  const scope = ".gae-widget";
  const before = await downloadSvg(page, scope);
  // A parameter moved as a reader moves it: the λ slider's input event.
  await page.evaluate(() => {
    const i = document.querySelector('input[data-key="lambda"]');
    i.value = "0.3";
    i.dispatchEvent(new Event("input", { bubbles: true }));
  });
  const after = await downloadSvg(page, scope);
  if (before.error || after.error) {
    fail(`no SVG was downloaded: ${before.error || after.error}`);
  } else {
    const [a, b] = [await parseSvg(page, before.text), await parseSvg(page, after.text)];
    const readouts = JSON.parse(await page.evaluate(() => document.querySelector(".gae-widget").gaeHandle.readouts()));
    const caption = await page.locator(".gae-caption").textContent();
    const status = await page.locator(".gae-status").textContent();
    console.log(`  ${after.name}: ${after.text.length} bytes, ${b.width}×${b.height}, ${b.texts.length} texts (smallest ${Math.min(...b.sizes)} px); status "${status}"`);
    if (after.name !== "weighted-average.svg") fail(`the SVG is saved as ${after.name}`);
    if (!a.ok || !b.ok) fail("a downloaded SVG is not well-formed");
    if (before.text === after.text) fail("the SVG did not change with λ");
    if (!/λ = 0\.30/.test(b.desc) || !b.desc.startsWith(caption.trim())) fail(`the SVG's description is not the caption: ${b.desc.slice(0, 160)}`);
    const missing = readouts.filter(([label, value]) => !b.desc.includes(`${label}: ${value}`));
    if (missing.length) fail(`the SVG's description lacks readouts: ${JSON.stringify(missing)}`);
    if (!b.title.startsWith("Two views of GAE")) fail(`the SVG's title is ${b.title}`);
    const sum = readouts.find((r) => r[0].startsWith("Â_t = Σ_l"))[1];
    // The bottom panel's heading prints the residual sum to 6 decimals.
    if (!b.texts.some((t) => t.includes(Number(sum).toFixed(6)))) fail(`the SVG's chart lacks the residual sum ${sum}: ${b.texts.slice(0, 6)}`);
    if (Math.min(...b.sizes) < 10) fail(`SVG text as small as ${Math.min(...b.sizes)} px`);
    if (!/SVG saved/.test(status)) fail(`the status line says "${status}"`);
  }
  // State that no parameter holds: the trust-ball's steps, in a fresh widget against a stepped one.
  await page.goto(base + "embed.html?widget=trust-ball", { waitUntil: "load" });
  await page.evaluate(() => window.gaeWidgets.ready);
  const fresh = await downloadSvg(page, scope);
  await page.locator(".gae-actions .gae-button").first().click();
  await page.locator(".gae-actions .gae-button").first().click();
  const stepped = await downloadSvg(page, scope);
  const same = fresh.text === stepped.text;
  console.log(`  ${!same && !fresh.error ? "ok  " : "FAIL"} trust-ball: the SVG after two steps ${same ? "equals" : "differs from"} the fresh one`);
  if (fresh.error || stepped.error || same) fail("the trust-ball's SVG does not follow its steps");
  // A failure shows a visible message and throws nothing: the link element cannot be made.
  await page.evaluate(() => {
    const make = Document.prototype.createElement;
    Document.prototype.createElement = function (tag, ...rest) {
      if (String(tag).toLowerCase() === "a") throw new Error("refused by the test");
      return make.call(this, tag, ...rest);
    };
  });
  const refused = await downloadSvg(page, scope);
  const noteShown = await page.locator(".gae-note").isVisible();
  console.log(`  ${refused.error && noteShown ? "ok  " : "FAIL"} refused download: note "${refused.error}"`);
  if (!refused.error || !noteShown || !/SVG could not/.test(refused.error)) fail(`a failed SVG download gave no visible note: ${JSON.stringify(refused).slice(0, 200)}`);
  if (errors.length) fail("SVG page errors: " + errors.join(" | "));
  await ctx.close();
}

/// Whether anything on the page is wider than the viewport (a sideways scroll on a phone).
const overflow = (page) => page.evaluate(() => {
  const wide = Array.from(document.querySelectorAll("body *")).filter((e) => e.getBoundingClientRect().right > innerWidth + 1)
    .slice(0, 3).map((e) => `${e.tagName.toLowerCase()}.${e.className}`);
  return { scroll: document.scrollingElement.scrollWidth, view: innerWidth, wide };
});

async function touch(browser, base) {
  console.log("\n== touch at 360 px (DPR 2): fold-out controls, a slider, a guided step");
  const ctx = await browser.newContext({ viewport: { width: 360, height: 740 }, deviceScaleFactor: 2, hasTouch: true, isMobile: true });
  const page = await ctx.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(base + "ch01.html", { waitUntil: "load" });
  await page.evaluate(() => window.gaeWidgets.ready);
  const w = '.gae-widget[data-widget="weighted-average"]';
  const read = () => page.evaluate((sel) => JSON.parse(document.querySelector(sel).gaeHandle.readouts()), w);
  const gamma = () => page.evaluate((sel) => document.querySelector(sel).gaeHandle.get("gamma"), w);
  const start = { readouts: await read(), gamma: await gamma() };
  const summary = page.locator(`${w} .gae-more summary`);
  await summary.scrollIntoViewIfNeeded();
  await summary.tap();
  const open = await page.locator(`${w} .gae-more`).evaluate((d) => d.open);
  // The γ slider's thumb dragged by a finger from its place (γ = 0.99, the right end) to a fifth
  // of the way along: touch events through the browser's input pipeline (Playwright's
  // touchscreen only taps).
  const slider = page.locator(`${w} input[data-key="gamma"]`);
  await slider.scrollIntoViewIfNeeded();
  const box = await slider.boundingBox();
  const y = box.y + box.height / 2;
  const [from, to] = [box.x + box.width * 0.985, box.x + box.width * 0.2];
  const cdp = await ctx.newCDPSession(page);
  const finger = (type, x) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: x === undefined ? [] : [{ x, y }] });
  await finger("touchStart", from);
  for (let i = 1; i <= 12; i++) await finger("touchMove", from + (to - from) * i / 12);
  await finger("touchEnd");
  await page.waitForTimeout(100);
  const dragged = { readouts: await read(), gamma: await gamma() };
  console.log(`  ${open ? "ok  " : "FAIL"} "More controls" opened by tap`);
  console.log(`  ${Math.abs(dragged.gamma - 0.2) <= 0.1 ? "ok  " : "FAIL"} slider dragged by touch: γ ${start.gamma} → ${dragged.gamma}`);
  if (!open) fail("a tap did not open More controls");
  if (Math.abs(dragged.gamma - 0.2) > 0.1) fail(`a touch drag on the γ slider gave γ = ${dragged.gamma}`);
  if (JSON.stringify(dragged.readouts) === JSON.stringify(start.readouts)) fail("the readouts did not follow the dragged slider");
  const scrolled = await page.evaluate(() => scrollX);
  if (scrolled !== 0) fail(`the drag scrolled the page sideways by ${scrolled} px`);
  // A guided step's preset, pressed by tap.
  const step = page.locator("ol.steps .step-go", { hasText: "Set λ = 0" }).first();
  await step.scrollIntoViewIfNeeded();
  await step.tap();
  await page.waitForTimeout(100);
  const tail = (rows) => rows.find((r) => r[0].startsWith("tail weight"))[1];
  const stepped = await read();
  console.log(`  ${tail(stepped) === "0.0000" ? "ok  " : "FAIL"} guided step by tap: tail weight ${tail(dragged.readouts)} → ${tail(stepped)}`);
  if (tail(stepped) !== "0.0000") fail(`the tapped "Set λ = 0" step left the tail weight at ${tail(stepped)}`);
  const o = await overflow(page);
  console.log(`  ${o.scroll <= o.view ? "ok  " : "FAIL"} page width ${o.scroll} px in a ${o.view} px viewport${o.wide.length ? " (wide: " + o.wide.join(", ") + ")" : ""}`);
  if (o.scroll > o.view) fail(`ch01 at 360 px scrolls sideways: ${o.scroll} px (${o.wide.join(", ")})`);
  // Every other page of the site, on the same phone.
  // Tables of three columns or fewer must fit the text column (wider data tables may scroll
  // inside their own box): book/theme/phone.css tightens mdBook's 20 px cell padding for this.
  const wide = [], boxed = [];
  let narrowTables = 0;
  for (const p of await sitePages(root)) {
    await page.goto(base + p, { waitUntil: "load" });
    await page.evaluate(() => (window.gaeWidgets ? window.gaeWidgets.ready : null));
    const q = await overflow(page);
    if (q.scroll > q.view) wide.push(`${p}: ${q.scroll} px (${q.wide.join(", ")})`);
    const tables = await page.evaluate(() => [...document.querySelectorAll("main table")]
      .filter((t) => t.rows.length && t.rows[0].cells.length <= 3)
      .map((t) => ({ w: t.scrollWidth, box: (t.closest(".table-wrapper") || t.parentElement).clientWidth, head: t.rows[0].textContent.trim().slice(0, 40) })));
    narrowTables += tables.length;
    for (const t of tables) if (t.w > t.box) boxed.push(`${p} "${t.head}": ${t.w} px in ${t.box}`);
  }
  console.log(`  ${wide.length ? "FAIL" : "ok  "} no page of the site scrolls sideways at 360 px${wide.length ? ": " + wide.join("; ") : ""}`);
  if (wide.length) fail("pages scroll sideways at 360 px: " + wide.join("; "));
  console.log(`  ${boxed.length || !narrowTables ? "FAIL" : "ok  "} ${narrowTables} tables of ≤ 3 columns fit a 360 px screen${boxed.length ? ": " + boxed.join("; ") : ""}`);
  if (boxed.length) fail("tables of ≤ 3 columns scroll inside their box at 360 px: " + boxed.join("; "));
  if (!narrowTables) fail("no table of ≤ 3 columns found on the site: the 360 px table check checked nothing");
  // The walker page on the same phone, once its worker has loaded and the shipped policy plays
  // (the loop above reads it at "load"): nothing wider than the screen, and its six-column seed
  // table scrolls inside its own box instead of widening the page (issue 20 item 6).
  {
    await page.goto(base + "walker.html", { waitUntil: "load" });
    await page.waitForFunction(() => /Shipped policy/.test(document.getElementById("how").textContent), null, { timeout: 60000 }).catch(() => {});
    const o = await overflow(page);
    const t = await page.evaluate(() => {
      const table = document.querySelector("#native-table").closest("table");
      const box = table.parentElement;
      return { w: table.scrollWidth, box: box.clientWidth, scrolls: getComputedStyle(box).overflowX };
    });
    const ok = o.scroll <= o.view && (t.w <= t.box || t.scrolls === "auto");
    console.log(`  ${ok ? "ok  " : "FAIL"} walker.html at 360 px: page width ${o.scroll} px; seed table ${t.w} px in a ${t.box} px box (overflow-x ${t.scrolls})${o.wide.length ? " (wide: " + o.wide.join(", ") + ")" : ""}`);
    if (o.scroll > o.view) fail(`walker.html at 360 px scrolls sideways: ${o.scroll} px (${o.wide.join(", ")})`);
    if (t.w > t.box && t.scrolls !== "auto") fail(`walker.html's seed table (${t.w} px) overflows its ${t.box} px box without a scroll box`);
  }
  // A finger drag on chapter 7's trust-region ball moves the critic's start point, and the page
  // does not scroll under it (the chart takes the drag: touch-action none).
  {
    await page.goto(base + "ch07.html", { waitUntil: "load" });
    await page.evaluate(() => window.gaeWidgets.ready);
    const ball = '.gae-widget[data-widget="trust-ball"]';
    const canvas = page.locator(`${ball} canvas`);
    await canvas.scrollIntoViewIfNeeded();
    const b = await canvas.boundingBox();
    const phi = () => page.evaluate((s) => ["phi1", "phi2"].map((k) => document.querySelector(s).gaeHandle.get(k)), ball);
    const [before, y0] = [await phi(), await page.evaluate(() => scrollY)];
    const cdp = await ctx.newCDPSession(page);
    const x = b.x + b.width * 0.25, from = b.y + b.height * 0.42;
    const touchAt = (type, y) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: y === undefined ? [] : [{ x, y }] });
    await touchAt("touchStart", from);
    for (let i = 1; i <= 10; i++) await touchAt("touchMove", from + 6 * i);
    await touchAt("touchEnd");
    await page.waitForTimeout(100);
    const [after, y1] = [await phi(), await page.evaluate(() => scrollY)];
    const moved = after[1] < before[1] || after[0] !== before[0];
    console.log(`  ${moved && y1 === y0 ? "ok  " : "FAIL"} finger drag on the trust-region ball: φ ${before} → ${after}, page scroll ${y0} → ${y1} px`);
    if (!moved) fail(`a finger drag on the trust-region ball left φ at ${after}`);
    if (y1 !== y0) fail(`a finger drag on the trust-region ball scrolled the page by ${y1 - y0} px`);
  }
  if (errors.length) fail("touch page errors: " + errors.join(" | "));
  await ctx.close();
}

async function main() {
  const server = await serve(root, { headers: CORS });
  const base = `http://127.0.0.1:${server.address().port}/`;
  const browser = await launch();
  try {
    // Each part's time is printed so that scripts/test.sh can balance its two lanes on it.
    const run = { bytes, embed, axe, svg, touch };
    for (const name of PARTS) {
      if (!want(name)) continue;
      const part = run[name];
      const t0 = Date.now();
      await part(browser, base);
      console.log(`  (${name}: ${((Date.now() - t0) / 1000).toFixed(1)} s)`);
    }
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
