// SCORM packages (scripts/course-pack.py), checked as an LMS would use them:
// 1. Every zip's imsmanifest.xml lists exactly the files the zip holds, its SCOs are pages of the
//    zip, and its mastery score is the build's.
// 2. A headless tour of each unpacked whole-book package (every SCO page, and the embed page the
//    quizzes link to) makes no request outside the package, and each chapter zip holds every file
//    its chapter's page asked for.
// 3. With scorm-again playing the LMS, for SCORM 1.2 and 2004, chapter 5's package inside the LMS
//    frame: a wrong and a right answer are recorded as interactions with the score, completion and
//    passed/failed against the mastery score; a reload resumes with the answers shown and the
//    reading position kept; an API that throws, answers "false" or is slow loses no answer and is
//    announced once; with no LMS at all the page works and says so.
// Usage: node tests/scorm.mjs PACKS_DIR   (MASTERY as given to the build, default 80)
import { execFileSync } from "node:child_process";
import { mkdtemp, readFile, readdir, rm } from "node:fs/promises";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { launch } from "./smoke.mjs";
import { serve } from "./serve.mjs";

const packs = process.argv[2];
if (!packs) { console.error("usage: node tests/scorm.mjs PACKS_DIR"); process.exit(2); }
const MASTERY = Number(process.env.MASTERY || 80) / 100;

const failures = [];
let checks = 0;
const check = (ok, message) => { checks++; if (!ok) failures.push(message); return ok; };

const t0 = Date.now();
const zips = (await readdir(packs)).filter((n) => n.endsWith(".zip")).sort();
const unpacked = await mkdtemp(join(tmpdir(), "gae-scorm-"));
// One python3 run unpacks every zip and lists its entries (python's zipfile: no unzip needed).
const entries = JSON.parse(execFileSync("python3", ["-c", `
import json, os, sys, zipfile
out = {}
for name in sys.argv[2:]:
    with zipfile.ZipFile(os.path.join(sys.argv[1], name)) as z:
        z.extractall(os.path.join(${JSON.stringify(unpacked)}, name[:-4]))
        out[name] = [i.filename for i in z.infolist() if not i.is_dir()]
print(json.dumps(out))`, packs, ...zips]).toString());
console.log(`unpacked ${zips.length} packages in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
check(zips.length === 22, `expected 22 packages (whole book and 10 chapters, two SCORM versions), found ${zips.length}`);

// --- 1. manifests ---------------------------------------------------------------------------
for (const zip of zips) {
  const xml = await readFile(join(unpacked, zip.replace(/\.zip$/, ""), "imsmanifest.xml"), "utf8");
  const listed = [...xml.matchAll(/<file href="([^"]+)"/g)].map((m) => m[1]);
  const held = entries[zip].filter((f) => f !== "imsmanifest.xml");
  const missing = held.filter((f) => !listed.includes(f));
  const absent = listed.filter((f) => !held.includes(f));
  check(!missing.length && !absent.length && listed.length === new Set(listed).size,
    `${zip}: manifest does not list ${missing.join(", ") || "-"}; lists absent ${absent.join(", ") || "-"}`);
  const scos = [...xml.matchAll(/scorm[tT]ype="sco" href="([^"]+)"/g)].map((m) => m[1]);
  const chapters = zip.startsWith("gae-explained") ? 10 : 1;
  check(scos.length === chapters && scos.every((s) => held.includes(s)), `${zip}: SCOs ${scos} (want ${chapters}, each in the zip)`);
  const v12 = zip.endsWith("scorm12.zip");
  check(v12 ? /<schemaversion>1\.2<\/schemaversion>/.test(xml) : /<schemaversion>2004 4th Edition<\/schemaversion>/.test(xml), `${zip}: wrong schemaversion`);
  const mastery = v12 ? [...xml.matchAll(/<adlcp:masteryscore>([^<]+)</g)].map((m) => Number(m[1]) / 100)
    : [...xml.matchAll(/<imsss:minNormalizedMeasure>([^<]+)</g)].map((m) => Number(m[1]));
  check(mastery.length === chapters && mastery.every((m) => Math.abs(m - MASTERY) < 1e-9), `${zip}: mastery ${mastery} (build's ${MASTERY})`);
}

// --- a server of the unpacked packages, which records every request -------------------------
const lmsPages = {};
const requests = [];
const server = await serve(unpacked, {
  pages: lmsPages,
  onRequest: (path) => requests.push(path),
  fileFor: (path) => (path === "/lms/scorm-again.min.js" ? "node_modules/scorm-again/dist/scorm-again.min.js" : null),
});
const origin = `http://127.0.0.1:${server.address().port}`;
const browser = await launch();

try {
  // --- 2. the tour ----------------------------------------------------------------------------
  const tourStart = Date.now();
  const asked = {}; // chapter page → package-relative files it asked for
  // The two versions' packages differ only in each page's settings line: one is toured, the
  // other must hold the same files.
  check(String(entries["gae-explained-scorm12.zip"]) === String(entries["gae-explained-scorm2004.zip"]),
    "the SCORM 1.2 and 2004 packages of the book hold different files");
  for (const zip of ["gae-explained-scorm2004.zip"]) {
    const name = zip.replace(/\.zip$/, "");
    const context = await browser.newContext({ viewport: { width: 1000, height: 800 } });
    const outside = [];
    // Nothing may leave the package's folder: anything else is refused and reported.
    await context.route("**/*", (route) => {
      const url = route.request().url();
      if (url.startsWith("data:") || url.startsWith(`${origin}/${name}/`)) return route.continue();
      outside.push(url);
      return route.abort();
    });
    const pages = entries[zip].filter((f) => /^ch\d\d\.html$/.test(f));
    for (const p of [...pages, "embed.html?widget=td-vs-mc&kind=offset&error=1.5"]) {
      const page = await context.newPage();
      const mine = [];
      const bad = [];
      page.on("request", (r) => { if (r.url().startsWith(`${origin}/${name}/`)) mine.push(new URL(r.url()).pathname.slice(name.length + 2)); });
      page.on("response", (r) => { if (r.status() >= 400) bad.push(`${r.status()} ${r.url()}`); });
      page.on("pageerror", (e) => bad.push("exception: " + e.message));
      page.on("console", (m) => { if (m.type() === "error") bad.push("console: " + m.text()); });
      await page.goto(`${origin}/${name}/${p}`, { waitUntil: "load" });
      await page.evaluate(() => (window.gaeWidgets ? window.gaeWidgets.ready : null));
      const widgets = await page.evaluate(() => Array.from(document.querySelectorAll(".gae-widget")).map((w) => w.dataset.mounted));
      // Outside an LMS (no API): the notice says so; only the SCO pages carry one.
      check(widgets.every((m) => m === "1"), `${name}/${p}: widgets not mounted: ${widgets}`);
      check(!bad.length, `${name}/${p}: ${bad.join("; ")}`);
      asked[p] = [...new Set(mine.map((f) => f.split("?")[0]))];
      await page.close();
    }
    check(!outside.length, `${name}: requests outside the package: ${[...new Set(outside)].join(", ")}`);
    await context.close();
  }
  // Each chapter zip holds what its page asked for in the whole-book tour.
  for (const zip of zips.filter((z) => /^ch\d\d-/.test(z))) {
    const page = zip.slice(0, 4) + ".html";
    const lacking = (asked[page] || ["(page not toured)"]).filter((f) => !entries[zip].includes(f));
    check(!lacking.length, `${zip} lacks ${lacking.join(", ")}, which ${page} requests`);
  }
  console.log(`tour: ${Object.keys(asked).length} pages of the whole-book package, no request outside the package (${((Date.now() - tourStart) / 1000).toFixed(1)} s)`);

  // --- 3. scorm-again as the LMS --------------------------------------------------------------
  lmsPages["/lms/host.html"] = `<!doctype html><html lang="en"><head><meta charset="utf-8"><link rel="icon" href="data:,">
<title>A test LMS</title><script src="/lms/scorm-again.min.js"></script></head><body>
<iframe id="sco" title="course" style="width: 1000px; height: 700px; border: 0"></iframe>
<script>
window.lms = { fail: null, slow: 0, finished: null, calls: 0 };
// Every call the SCO makes can be made to throw, answer "false", or take lms.slow ms.
function wrap(api, names) {
  for (const n of names) {
    const real = api[n].bind(api);
    api[n] = (...args) => {
      lms.calls++;
      if (lms.fail === "throw") throw new Error("the LMS is down");
      if (lms.fail === "false") return "false";
      if (lms.slow && /Commit/.test(n)) { const t = Date.now(); while (Date.now() - t < lms.slow) {} }
      return real(...args);
    };
  }
}
window.startSession = (version, saved, mastery, src) => {
  const settings = { autocommit: false, logLevel: 5 };
  const api = version === "1.2" ? new Scorm12API(settings) : new Scorm2004API(settings);
  if (version === "1.2") { window.API = api; api.cmi.student_data.mastery_score = String(Math.round(mastery * 100)); }
  else { window.API_1484_11 = api; api.cmi.scaled_passing_score = String(mastery); }
  if (saved) api.loadFromJSON(saved);
  wrap(api, version === "1.2" ? ["LMSInitialize", "LMSSetValue", "LMSCommit", "LMSFinish"] : ["Initialize", "SetValue", "Commit", "Terminate"]);
  api.on(version === "1.2" ? "LMSFinish" : "Terminate", () => { lms.finished = api.renderCMIToJSONObject().cmi; });
  lms.api = api;
  lms.finished = null;
  document.getElementById("sco").src = src;
};
window.record = () => JSON.parse(JSON.stringify(lms.api.renderCMIToJSONObject().cmi));
</script></body></html>`;

  const lmsStart = Date.now();
  for (const version of ["1.2", "2004"]) {
    const v12 = version === "1.2";
    const name = v12 ? "ch05-scorm12" : "ch05-scorm2004";
    const tag = `SCORM ${version}`;
    const context = await browser.newContext({ viewport: { width: 1100, height: 800 } });
    const host = await context.newPage();
    const errors = [];
    host.on("pageerror", (e) => errors.push(e.message));
    await host.goto(`${origin}/lms/host.html`);
    const frame = async () => {
      const f = host.frame({ url: /ch05\.html/ });
      await f.waitForFunction(() => window.gaeWidgets && document.querySelector(".quiz[data-quiz-ready='1']"));
      await f.evaluate(() => window.gaeWidgets.ready);
      return f;
    };
    const launchSco = async (saved) => {
      await host.evaluate(([v, s, m, src]) => window.startSession(v, s, m, src), [version, saved, MASTERY, `/${name}/ch05.html`]);
      await host.waitForFunction(() => document.getElementById("sco").contentWindow.location.pathname.endsWith("ch05.html"));
      return frame();
    };
    const commits = () => host.evaluate(() => window.record());
    const interactions = (cmi) => {
      const list = (cmi.interactions && (cmi.interactions.childArray || cmi.interactions)) || {};
      return Object.values(list).filter((i) => i && i.id);
    };
    const settle = (f) => f.waitForTimeout(100);
    // Until the LMS holds `n` interactions (saves run just after a click, off its path).
    const holds = (n) => host.waitForFunction((k) => {
      const list = window.record().interactions || {};
      return Object.values(list.childArray || list).filter((i) => i && i.id).length >= k;
    }, n, { timeout: 5000 }).catch(() => {});

    // A wrong answer to the first quiz, a right one to the second.
    let f = await launchSco(null);
    const quizzes = await f.evaluate(() => Array.from(document.querySelectorAll(".quiz")).map((q) => ({ id: q.dataset.id, answer: Number(q.dataset.answer) })));
    check(quizzes.length === 2, `${tag}: chapter 5 has ${quizzes.length} quizzes (the test expects 2)`);
    const wrong = (quizzes[0].answer + 1) % 4;
    await f.locator(".quiz").nth(0).locator(".quiz-opt").nth(wrong).click();
    await holds(1);
    let cmi = await commits();
    let got = interactions(cmi);
    check(got.length === 1, `${tag}: after one answer the LMS holds ${got.length} interactions`);
    const status = (c) => v12 ? c.core.lesson_status : `${c.completion_status}/${c.success_status}`;
    check(status(cmi) === (v12 ? "incomplete" : "incomplete/unknown"), `${tag}: half answered, status is ${status(cmi)}`);
    await f.locator(".quiz").nth(1).locator(".quiz-opt").nth(quizzes[1].answer).click();
    // Scroll to a heading below the top: the reading position the LMS should keep.
    const heading = await f.evaluate(() => { const hs = document.querySelectorAll("main h2[id]"); const h = hs[Math.min(2, hs.length - 1)]; h.scrollIntoView(); window.dispatchEvent(new Event("scroll")); return h.id; });
    await holds(2);
    cmi = await commits();
    got = interactions(cmi);
    const letters = "abcdefgh";
    const rf = v12 ? "student_response" : "learner_response";
    const want = [
      { id: quizzes[0].id, response: letters[wrong], pattern: letters[quizzes[0].answer], result: v12 ? "wrong" : "incorrect" },
      { id: quizzes[1].id, response: letters[quizzes[1].answer], pattern: letters[quizzes[1].answer], result: "correct" },
    ];
    const seen = got.map((i) => ({ id: i.id, type: i.type, response: i[rf], pattern: Object.values(i.correct_responses.childArray || i.correct_responses)[0]?.pattern, result: i.result }));
    check(seen.length === 2 && want.every((w, k) => seen[k].id === w.id && seen[k].type === "choice" && seen[k].response === w.response && seen[k].pattern === w.pattern && seen[k].result === w.result),
      `${tag}: interactions ${JSON.stringify(seen)}, want ${JSON.stringify(want)}`);
    const score = v12 ? Number(cmi.core.score.raw) : Number(cmi.score.scaled);
    check(score === (v12 ? 50 : 0.5), `${tag}: score ${score} after one of two right`);
    // One of two right is 50 %, under the 80 % mastery score: complete, and failed.
    const expected = MASTERY <= 0.5 ? "passed" : "failed";
    check(status(cmi) === (v12 ? expected : `completed/${expected}`), `${tag}: both answered at 50 % against mastery ${MASTERY}: status ${status(cmi)}`);
    console.log(`${tag}: LMS recorded ${seen.map((s) => `${s.id} ${s.response}→${s.result}`).join(", ")}; score ${score}; status ${status(cmi)}`);

    // Reload: the LMS's record of the session comes back; answers shown, position kept.
    await host.evaluate(() => { document.getElementById("sco").src = "about:blank"; });
    await host.waitForFunction(() => window.lms.finished);
    const saved = await host.evaluate(() => window.lms.finished);
    check(JSON.stringify(saved).includes(quizzes[1].id), `${tag}: the finished session's suspend_data lacks the answers`);
    f = await launchSco(saved);
    await f.waitForTimeout(300);
    const shown = await f.evaluate(() => Array.from(document.querySelectorAll(".quiz")).map((q) => ({
      answered: q.classList.contains("quiz-answered"),
      chosen: Array.from(q.querySelectorAll(".quiz-opt")).findIndex((b) => b.getAttribute("aria-pressed") === "true"),
    })));
    check(shown[0].answered && shown[0].chosen === wrong && shown[1].answered && shown[1].chosen === quizzes[1].answer,
      `${tag}: resumed page shows ${JSON.stringify(shown)}`);
    const top = await f.evaluate((id) => Math.round(document.getElementById(id).getBoundingClientRect().top), heading);
    check(Math.abs(top) < 40, `${tag}: resumed at #${heading}? it is ${top} px from the top`);
    await settle(f);
    check(interactions(await commits()).length === 2, `${tag}: the resumed session wrote the interactions again`);

    // A failing LMS, with a new learner: throws, then answers "false", then recovers.
    await host.evaluate(() => { document.getElementById("sco").src = "about:blank"; });
    await host.waitForFunction(() => window.lms.finished);
    f = await launchSco(null);
    await host.evaluate(() => { window.lms.fail = "throw"; });
    await f.locator(".quiz").nth(0).locator(".quiz-opt").nth(quizzes[0].answer).click();
    await settle(f);
    await host.evaluate(() => { window.lms.fail = "false"; });
    await f.evaluate(() => window.gaeCourse.save());
    const notices = await f.evaluate(() => Array.from(document.querySelectorAll(".course-notice")).map((n) => n.textContent));
    check(notices.length === 1 && /not being recorded/.test(notices[0]), `${tag}: failing LMS notices: ${JSON.stringify(notices)}`);
    check(await f.evaluate(() => document.querySelector(".quiz").classList.contains("quiz-answered")), `${tag}: the quiz did not answer while the LMS failed`);
    check(interactions(await commits()).length === 0, `${tag}: a failing LMS recorded something`);
    // Recovered, and slow: the next answer's feedback does not wait for the LMS's 800 ms commit.
    await host.evaluate(() => { window.lms.fail = null; window.lms.slow = 800; });
    const immediate = await f.evaluate(() => {
      document.querySelectorAll(".quiz")[1].querySelectorAll(".quiz-opt")[0].click();
      return document.querySelectorAll(".quiz")[1].classList.contains("quiz-answered");
    });
    check(immediate, `${tag}: with a slow LMS, the quiz's feedback waited`);
    await holds(2);
    await host.evaluate(() => { window.lms.slow = 0; });
    got = interactions(await commits());
    check(got.length === 2 && got[0].id === quizzes[0].id && got[1].id === quizzes[1].id,
      `${tag}: after the LMS recovered it holds ${JSON.stringify(got.map((i) => i.id))}, want both answers`);
    const after = await f.evaluate(() => Array.from(document.querySelectorAll(".course-notice")).map((n) => n.textContent));
    check(after.length === 1 && /being recorded by the course again/.test(after[0]), `${tag}: after recovery the notice reads ${JSON.stringify(after)}`);
    check(!errors.length, `${tag}: LMS page errors: ${errors.join("; ")}`);
    await context.close();
  }

  console.log(`LMS sessions: ${((Date.now() - lmsStart) / 1000).toFixed(1)} s`);
  // No LMS at all: the SCO page opened on its own works, and says once that nothing is recorded.
  {
    const context = await browser.newContext();
    const page = await context.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(`${origin}/ch05-scorm2004/ch05.html`, { waitUntil: "load" });
    await page.locator(".quiz").nth(0).locator(".quiz-opt").nth(0).click();
    await page.locator(".quiz").nth(1).locator(".quiz-opt").nth(0).click();
    const r = await page.evaluate(() => ({
      answered: Array.from(document.querySelectorAll(".quiz")).filter((q) => q.classList.contains("quiz-answered")).length,
      notices: Array.from(document.querySelectorAll(".course-notice")).map((n) => n.textContent),
      stored: (() => { try { return localStorage.length; } catch { return -1; } })(),
    }));
    check(r.answered === 2 && r.notices.length === 1 && /not running inside a course/.test(r.notices[0]) && !errors.length,
      `no LMS: ${JSON.stringify(r)} ${errors.join("; ")}`);
    check(r.stored === 0, `no LMS: the package wrote ${r.stored} localStorage keys (answers belong to the LMS)`);
    await context.close();
  }
} finally {
  await browser.close();
  server.close();
  await rm(unpacked, { recursive: true, force: true });
}

if (failures.length) {
  console.error(failures.join("\n"));
  console.log(`scorm: ${checks - failures.length} passed, ${failures.length} failed`);
  process.exit(1);
}
console.log(`scorm: ${checks} passed, 0 failed (${zips.length} packages)`);
