// Page smoke test: serves site/ on 127.0.0.1, opens every page in headless Chromium, and fails on
// any console error, console warning from our own scripts, uncaught exception, widget that did
// not mount, or blank widget canvas.
// Also saves screenshots at devicePixelRatio 1 and 2 into out/screenshots/.
import { chromium } from "playwright-core";
import { readdir, mkdir } from "node:fs/promises";
import { join } from "node:path";
import { serve } from "./serve.mjs";

const root = process.argv[2] || "site";
// `node tests/smoke.mjs site [pages|url|hostile|remount|typo|drag|unknown-widget ...]` (default: all).
const only = process.argv.slice(3);
const want = (part) => only.length === 0 || only.includes(part);
const shots = "out/screenshots";
// The other scripts take the server from here too.
export { serve };
/// How every test and benchmark starts Chromium.
export const CHROMIUM = {
  executablePath: "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage", "--enable-precise-memory-info"],
};

/// The browser to test in. Under `make test`, scripts/test.sh starts one Chromium for all the
/// page tests (tests/browser-server.mjs) and names it in GAE_BROWSER_WS: each script connects
/// to it, and its `close()` ends only that script's contexts. Run alone, a script launches its own.
export async function launch() {
  const ws = process.env.GAE_BROWSER_WS;
  return ws ? chromium.connect(ws) : chromium.launch(CHROMIUM);
}

/// A download's contents as text. Playwright keeps the file on the browser's side, so this
/// reads it through a stream rather than a path, which a connected browser does not give.
export async function downloadText(download) {
  const chunks = [];
  for await (const c of await download.createReadStream()) chunks.push(c);
  return Buffer.concat(chunks).toString("utf8");
}

export async function pages(dir) {
  const out = [];
  for (const entry of await readdir(dir, { withFileTypes: true, recursive: true })) {
    if (entry.isFile() && entry.name.endsWith(".html")) {
      const rel = join(entry.parentPath ?? entry.path, entry.name).slice(dir.length + 1);
      if (!rel.startsWith("pkg/") && !rel.startsWith("katex/")) out.push(rel);
    }
  }
  return out.sort();
}

/// Our scripts: the wasm glue in pkg/ and every script www/ contributes (mdBook's and KaTeX's
/// own scripts may warn about things that are not ours to fix).
const OURS = await (async () => {
  const names = new Set();
  try {
    for (const f of await readdir("www")) if (/\.m?js$/.test(f)) names.add(f);
  } catch { /* no www/ beside the site: only pkg/ counts */ }
  return (url) => {
    let path;
    try { path = new URL(url).pathname; } catch { return false; }
    return path.startsWith("/pkg/") || names.has(path.split("/").pop());
  };
})();

/// Loads a page and returns what went wrong on it.
async function check(context, url, { blankOk = false } = {}) {
  const page = await context.newPage();
  const problems = [];
  page.on("console", (m) => {
    const where = m.location().url || "";
    if (m.type() === "error") problems.push("console: " + m.text() + " " + where);
    else if (m.type() === "warning" && OURS(where)) problems.push("console.warn: " + m.text() + " " + where);
  });
  page.on("requestfailed", (r) => problems.push("request failed: " + r.url()));
  page.on("response", (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  page.on("pageerror", (e) => problems.push("exception: " + e.message));
  page.on("dialog", (d) => { problems.push("dialog opened: " + d.message()); d.dismiss(); });
  await page.goto(url, { waitUntil: "load" });
  await page.evaluate(() => (window.gaeWidgets ? window.gaeWidgets.ready : null));
  // `ready` covers the page's own widgets; a <gae-widget> element (the slide deck's) mounts on its
  // own once the module is in: give it the time, and report any still pending after that.
  await page.waitForFunction(() => !document.querySelector('.gae-widget[data-mounted="pending"]'), null, { timeout: 30000 })
    .catch(() => {});
  await page.waitForTimeout(50);
  const report = await page.evaluate(() => {
    const widgets = Array.from(document.querySelectorAll(".gae-widget"));
    return widgets.map((w) => {
      const c = w.querySelector("canvas");
      let ink = 0;
      if (c && c.width && c.height) {
        const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
        for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250)) ink++;
      }
      // The note may quote the bad input ("NaN"); everything else must be a real number.
      const shown = Array.from(w.querySelectorAll(":scope > :not(.gae-note)")).map((e) => e.textContent).join(" ");
      return { name: w.dataset.widget || w.dataset.name, mounted: w.dataset.mounted, ink, text: w.textContent, shown };
    });
  });
  for (const w of report) {
    if (w.mounted !== "1") problems.push(`widget ${w.name} did not mount (${w.mounted}): ${w.text.slice(0, 200)}`);
    else if (!blankOk && w.ink < 500) problems.push(`widget ${w.name} canvas is blank (${w.ink} inked pixels)`);
    if (/\bNaN\b|\binf\b/.test(w.shown)) problems.push(`widget ${w.name} shows NaN`);
  }
  return { page, problems, widgets: report.length };
}

async function main() {
  const server = await serve(root);
  const base = `http://127.0.0.1:${server.address().port}/`;
  const browser = await launch();
  const failures = [];
  let checked = 0;
  let widgetCount = 0;
  try {
    await mkdir(shots, { recursive: true });
    const ctx1 = await browser.newContext({ viewport: { width: 1100, height: 900 }, deviceScaleFactor: 1 });
    if (want("pages")) {
      for (const p of await pages(root)) {
        const { page, problems, widgets } = await check(ctx1, base + p);
        widgetCount += widgets;
        checked++;
        if (problems.length) failures.push(`${p}:\n  ` + problems.join("\n  "));
        await page.close();
      }
      // Every widget alone on the embed page, at 1x and 2x, plus a phone-width view.
      const names = await (async () => {
        const page = await ctx1.newPage();
        await page.goto(base + "embed.html?widget=lambda-bars");
        const m = await page.evaluate(() => window.gaeWidgets.load());
        const list = await page.evaluate(async () => JSON.parse((await window.gaeWidgets.load()).catalog()).map((e) => e.name));
        await page.close();
        return list;
      })();
      for (const [scale, width] of [[1, 820], [2, 820], [2, 360]]) {
        const ctx = await browser.newContext({ viewport: { width, height: 900 }, deviceScaleFactor: scale });
        for (const name of names) {
          const { page, problems } = await check(ctx, `${base}embed.html?widget=${name}`);
          if (problems.length) failures.push(`embed ${name} @${scale}x/${width}px:\n  ` + problems.join("\n  "));
          await page.screenshot({ path: `${shots}/${name}@${scale}x-${width}.png`, fullPage: true });
          await page.close();
          checked++;
        }
        await ctx.close();
      }
    }
    // Opening a page leaves its URL alone; only a value the URL names and the widget had to
    // clamp is rewritten, to the value in use.
    if (want("url")) {
      const { page, problems } = await check(ctx1, `${base}ch03.html`);
      await page.evaluate(() => window.gaeWidgets.ready);
      await page.waitForTimeout(800); // past the URL write's throttle (200 ms)
      const plain = await page.evaluate(() => location.search);
      if (plain !== "") problems.push("opening ch03.html wrote its URL: " + plain);
      await page.goto(`${base}embed.html?widget=lambda-bars&lambda=5&gamma=0.9`);
      await page.evaluate(() => window.gaeWidgets.ready);
      await page.waitForFunction(() => /lambda=1(\.0*)?(&|$)/.test(location.search), null, { timeout: 3000 }).catch(() => {});
      const fixed = await page.evaluate(() => location.search);
      if (!/lambda=1(\.0*)?(&|$)/.test(fixed) || !/gamma=0\.9/.test(fixed)) problems.push("a clamped URL value was not rewritten to the value in use: " + fixed);
      console.log(`URL on load: ch03.html keeps "${plain}"; lambda=5 becomes "${fixed}"`);
      if (problems.length) failures.push("URL on load:\n  " + problems.join("\n  "));
      await page.close();
      checked++;
    }
    // State in the URL: moving a control rewrites the query (throttled), and reloading that
    // URL brings the same state back.
    if (want("url")) {
      const { page, problems } = await check(ctx1, `${base}embed.html?widget=lambda-bars`);
      await page.evaluate(() => { const h = document.querySelector(".gae-widget").gaeHandle; h.set("lambda", "0.5"); h.set("gamma", "0.9"); });
      await page.waitForFunction(() => /lambda=0\.5/.test(location.search), null, { timeout: 3000 }).catch(() => {});
      const search = await page.evaluate(() => location.search);
      if (!/lambda=0\.5/.test(search) || !/gamma=0\.9/.test(search)) problems.push("the URL did not follow the controls: " + search);
      await page.reload();
      await page.evaluate(() => window.gaeWidgets.ready);
      const back = await page.evaluate(() => document.querySelector(".gae-widget").gaeHandle.get("lambda"));
      if (back !== 0.5) problems.push(`reloading ${search} gave λ = ${back}`);
      if (problems.length) failures.push("URL state:\n  " + problems.join("\n  "));
      await page.close();
      checked++;
    }
    // The same on a book page, where every key carries the widget's prefix: a link with
    // ?k-step.k=5 opens k-step at k = 5, a control move writes k-step.k back, and a reload keeps it.
    if (want("url")) {
      const { page, problems } = await check(ctx1, `${base}ch04.html?k-step.k=5&k-step.seed=7`);
      const kstep = (call) => page.evaluate((c) => {
        const h = document.querySelector('.gae-widget[data-widget="k-step"]').gaeHandle;
        return c[0] === "set" ? h.set(c[1], c[2]) : h.get(c[1]);
      }, call);
      const first = [await kstep(["get", "k"]), await kstep(["get", "seed"])];
      if (first[0] !== 5 || first[1] !== 7) problems.push(`?k-step.k=5&k-step.seed=7 opened k-step at k = ${first[0]}, seed = ${first[1]}`);
      await kstep(["set", "k", "8"]);
      await page.waitForFunction(() => /k-step\.k=8/.test(location.search), null, { timeout: 3000 }).catch(() => {});
      const search = await page.evaluate(() => location.search);
      if (!/k-step\.k=8/.test(search) || !/k-step\.seed=7/.test(search)) problems.push("the book page's URL did not follow the control: " + search);
      if (/(^|[?&])k=/.test(search)) problems.push("a key was written without its prefix: " + search);
      // Let the book page's late requests (its favicon) finish, so the reload aborts nothing.
      await page.waitForLoadState("networkidle");
      await page.reload();
      await page.evaluate(() => window.gaeWidgets.ready);
      const back = await kstep(["get", "k"]);
      if (back !== 8) problems.push(`reloading ${search} gave k = ${back}`);
      if (problems.length) failures.push("URL state on a book page:\n  " + problems.join("\n  "));
      await page.close();
      checked++;
    }
    // Hostile parameters: clamped, noted, never injected.
    const hostile = `${base}embed.html?widget=lambda-bars&lambda=%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E&gamma=1e308&bars=NaN`;
    if (want("hostile")) {
      const { page, problems } = await check(ctx1, hostile);
      const note = await page.evaluate(() => {
        const n = document.querySelector(".gae-note");
        return { shown: n && !n.hidden, text: n ? n.textContent : "", imgs: document.querySelectorAll(".gae-widget img").length };
      });
      if (!note.shown || !/not a number/.test(note.text) || !/outside/.test(note.text)) problems.push("no visible note for bad input: " + note.text);
      if (note.imgs) problems.push("markup from the URL was injected");
      if (problems.length) failures.push("hostile embed:\n  " + problems.join("\n  "));
      await page.close();
      checked++;
    }
    // Remounting: <gae-widget>s rebuilt by an attribute 25 times, then 25 more added and
    // removed, leave no handle and no window listener behind, and a theme change redraws only
    // live widgets (a freed handle's listeners go with it).
    if (want("remount")) {
      const page = await ctx1.newPage();
      const problems = [];
      page.on("pageerror", (e) => problems.push("exception: " + e.message));
      page.on("console", (m) => { if (m.type() === "error") problems.push("console: " + m.text()); });
      await page.addInitScript(() => {
        let live = 0;
        const add = EventTarget.prototype.addEventListener;
        const remove = EventTarget.prototype.removeEventListener;
        EventTarget.prototype.addEventListener = function (type, f, o) {
          if (this === window && type === "resize") live++;
          return add.call(this, type, f, o);
        };
        EventTarget.prototype.removeEventListener = function (type, f, o) {
          if (this === window && type === "resize") live--;
          return remove.call(this, type, f, o);
        };
        window.resizeListeners = () => live;
      });
      await page.goto(`${base}embed.html?widget=lambda-bars`);
      await page.evaluate(() => window.gaeWidgets.ready);
      const r = await page.evaluate(async () => {
        const count = () => [window.gaeWidgets.handles.length, window.resizeListeners()];
        const settle = () => new Promise((resolve) => setTimeout(resolve, 0));
        const before = count();
        const el = document.createElement("gae-widget");
        el.setAttribute("name", "lambda-bars");
        document.body.append(el);
        await el.gaeMounting;
        for (let i = 0; i < 25; i++) {
          el.setAttribute("hide", i % 2 ? "share" : "caption");
          await settle();
          await el.gaeMounting;
        }
        const oneLive = count();
        el.setAttribute("lambda", "0.4");
        await settle();
        const works = el.gaeHandle ? el.gaeHandle.get("lambda") : NaN;
        el.remove();
        for (let i = 0; i < 25; i++) {
          const e = document.createElement("gae-widget");
          e.setAttribute("name", "k-triangle");
          document.body.append(e);
          await e.gaeMounting;
          e.remove();
        }
        document.documentElement.classList.toggle("navy");
        document.documentElement.classList.toggle("navy");
        await settle();
        return { before, oneLive, after: count(), works };
      });
      const [h0, l0] = r.before;
      if (r.oneLive[0] !== h0 + 1 || r.oneLive[1] !== l0 + 1) problems.push(`one <gae-widget> rebuilt 25 times holds ${r.oneLive[0] - h0} handles and ${r.oneLive[1] - l0} resize listeners (want 1 and 1)`);
      if (r.after[0] !== h0 || r.after[1] !== l0) problems.push(`after 50 remounts and removals: ${r.after[0] - h0} handles and ${r.after[1] - l0} resize listeners left over (want 0)`);
      if (r.works !== 0.4) problems.push(`the rebuilt widget did not follow an attribute: λ = ${r.works}`);
      console.log(`remounting 50 <gae-widget>s: handles ${h0} → ${r.oneLive[0]} (one live) → ${r.after[0]}; window resize listeners ${l0} → ${r.oneLive[1]} → ${r.after[1]}`);
      if (problems.length) failures.push("remounting <gae-widget>:\n  " + problems.join("\n  "));
      await page.close();
      checked++;
    }
    // A typo in a parameter's name: handle.set throws, the widget's note names the parameter
    // meant; a guided step with the typo says so under the step and is not marked done.
    if (want("typo")) {
      const { page, problems } = await check(ctx1, `${base}ch05.html`);
      const scope = '.gae-widget[data-widget="lambda-bars"]';
      const r = await page.evaluate(async (scope) => {
        const w = document.querySelector(scope);
        const h = w.gaeHandle;
        let thrown = "";
        try { h.set("lamda", "0.2"); } catch (e) { thrown = e.message || String(e); }
        const note = w.querySelector(".gae-note");
        const shown = { thrown, note: note && !note.hidden ? note.textContent : "" };
        const list = document.createElement("ol");
        list.className = "steps";
        list.id = "typo-steps";
        const item = document.createElement("li");
        const button = document.createElement("button");
        button.type = "button";
        button.className = "step-go";
        button.setAttribute("data-set", "gamma=0.9,lamda=0.3");
        button.textContent = "Set λ = 0.3";
        item.append(button);
        list.append(item);
        w.after(list);
        let stepThrew = "";
        try { window.gaeSteps.apply(button); } catch (e) { stepThrew = e.message || String(e); }
        const error = item.querySelector(".step-error");
        // The same typo as a <gae-widget> attribute.
        const typo = document.createElement("gae-widget");
        typo.setAttribute("name", "lambda-bars");
        typo.setAttribute("lamda", "0.3");
        document.body.append(typo);
        await typo.gaeMounting;
        const typoNote = typo.querySelector(".gae-note");
        return { ...shown, stepThrew, stepNote: error && error.checkVisibility() ? error.textContent : "",
          done: item.classList.contains("step-done"), gamma: h.get("gamma"),
          element: typoNote && !typoNote.hidden ? typoNote.textContent : "" };
      }, scope);
      if (!/no parameter "lamda"/.test(r.thrown)) problems.push(`handle.set("lamda") did not throw a clear error: "${r.thrown}"`);
      if (!/no parameter "lamda".*did you mean "lambda"/.test(r.note)) problems.push(`no visible note for the unknown key: "${r.note}"`);
      if (!/lamda/.test(r.stepThrew)) problems.push(`a step with the typo did not throw: "${r.stepThrew}"`);
      if (!/could not be set up.*no parameter "lamda"/.test(r.stepNote)) problems.push(`no visible note under the step: "${r.stepNote}"`);
      if (r.done) problems.push("the step with the typo was marked done");
      if (r.gamma !== 0.9) problems.push(`the step's good key was not applied: γ = ${r.gamma}`);
      if (!/no parameter "lamda"/.test(r.element)) problems.push(`<gae-widget lamda="0.3"> shows no note: "${r.element}"`);
      console.log(`unknown key: set throws "${r.thrown}"; the step shows "${r.stepNote}"`);
      await page.locator(scope).screenshot({ path: `${shots}/unknown-key-note.png` });
      await page.locator("#typo-steps").screenshot({ path: `${shots}/unknown-key-step.png` });
      if (problems.length) failures.push("unknown key:\n  " + problems.join("\n  "));
      await page.close();
      checked++;
    }
    // Dragging on chapter 7's trust-region ball: a press in the critic's plane moves the start
    // φ there, dragging right and up raises φ₁ and φ₂ (the view holds still meanwhile), the
    // sliders and the URL follow; the same in the policy plane moves θ.
    if (want("drag")) {
      const { page, problems } = await check(ctx1, `${base}ch07.html`);
      const scope = '.gae-widget[data-widget="trust-ball"]';
      const get = (k) => page.evaluate(([s, k]) => document.querySelector(s).gaeHandle.get(k), [scope, k]);
      const canvas = page.locator(`${scope} canvas`);
      const hint = await page.locator(`${scope} .gae-hint`).textContent().catch(() => "");
      if (!/Drag in either plane/.test(hint)) problems.push("no hint says the ball's planes can be dragged: " + hint);
      // A press reads the point back through the canvas's layout, also after an export drew the
      // chart at another size: the same press before and after a 2x PNG gives the same φ.
      const keys = ["phi1", "phi2", "mu", "logstd"];
      // Press at a fraction of the canvas, read the parameters, drag by (dx, dy) px, let go.
      const drag = async (fx, fy, dx = 0, dy = 0) => {
        await canvas.scrollIntoViewIfNeeded();
        const box = await canvas.boundingBox();
        const [x, y] = [box.x + fx * box.width, box.y + fy * box.height];
        await page.mouse.move(x, y);
        await page.mouse.down();
        const pressed = await Promise.all(keys.map(get));
        for (let k = 1; k <= 8; k++) await page.mouse.move(x + (dx * k) / 8, y + (dy * k) / 8);
        await page.mouse.up();
        return { pressed, dragged: await Promise.all(keys.map(get)) };
      };
      const pressAt = async (fx, fy) => (await drag(fx, fy)).pressed.slice(0, 2);
      const home = () => page.evaluate((s) => { const h = document.querySelector(s).gaeHandle; h.set("phi1", "0"); h.set("phi2", "0"); }, scope);
      const first = await pressAt(0.3, 0.45);
      await home();
      await Promise.all([page.waitForEvent("download"), page.locator(`${scope} .gae-share-button`, { hasText: "Download PNG" }).click()]);
      const again = await pressAt(0.3, 0.45);
      if (String(first) !== String(again)) problems.push(`the same press gave φ = ${first} before a PNG export and ${again} after it`);
      await home();
      const start = await Promise.all(keys.map(get));
      const v = await drag(0.25, 0.4, 90, -50);
      if (!(v.dragged[0] > v.pressed[0] && v.dragged[1] > v.pressed[1])) problems.push(`dragging right and up in the critic plane: φ ${v.pressed.slice(0, 2)} → ${v.dragged.slice(0, 2)}`);
      if (v.dragged[2] !== start[2] || v.dragged[3] !== start[3]) problems.push("a drag in the critic plane moved θ");
      const slider = Number(await page.inputValue(`${scope} [data-key="phi1"]`));
      if (slider !== v.dragged[0]) problems.push(`the φ₁ slider shows ${slider} after the drag set ${v.dragged[0]}`);
      // The URL is written once the reader pauses, so an earlier point of the drag may show first.
      await page.waitForFunction((v) => Number(new URLSearchParams(location.search).get("trust-ball.phi1")) === v, v.dragged[0], { timeout: 3000 }).catch(() => {});
      const inUrl = await page.evaluate(() => Number(new URLSearchParams(location.search).get("trust-ball.phi1")));
      if (inUrl !== v.dragged[0]) problems.push(`the URL has φ₁ = ${inUrl} after the drag set ${v.dragged[0]}`);
      const p = await drag(0.75, 0.4, -60, 40);
      if (!(p.dragged[2] < p.pressed[2] && p.dragged[3] < p.pressed[3])) problems.push(`dragging left and down in the policy plane: θ ${p.pressed.slice(2)} → ${p.dragged.slice(2)}`);
      console.log(`trust-ball press before/after a PNG export: φ ${first} / ${again}`);
      console.log(`trust-ball drag: φ ${start.slice(0, 2)} → pressed ${v.pressed.slice(0, 2)} → ${v.dragged.slice(0, 2)}; θ ${p.pressed.slice(2)} → ${p.dragged.slice(2)}; slider φ₁ ${slider}`);
      await page.locator(scope).screenshot({ path: `${shots}/trust-ball-dragged.png` });
      if (problems.length) failures.push("trust-ball drag:\n  " + problems.join("\n  "));
      await page.close();
      checked++;
    }
    if (want("unknown-widget")) {
      const page = await ctx1.newPage();
      await page.goto(`${base}embed.html?widget=%3Cb%3Enope`);
      await page.evaluate(() => window.gaeWidgets.ready);
      const t = await page.evaluate(() => document.querySelector(".gae-widget").textContent);
      if (!/There is no widget called/.test(t)) failures.push("unknown widget gave no message: " + t);
      await page.close();
      checked++;
    }
  } finally {
    await browser.close();
    server.close();
  }
  if (failures.length) {
    console.error(failures.join("\n"));
    console.log(`smoke: ${checked - failures.length} passed, ${failures.length} failed`);
    process.exit(1);
  }
  console.log(`smoke: ${checked} passed, 0 failed (${widgetCount} widgets on the site's pages; screenshots in ${shots}/)`);
}

if (import.meta.url === `file://${process.argv[1]}`) main().catch((e) => { console.error(e); process.exit(1); });
