// Walker page check in headless Chromium: the shipped policy loads and walks, Train produces
// iterations from the worker, a corrupt policy file is refused, and frame times are measured.
// Usage: node tests/walker_page.mjs SITE_DIR [SECONDS_OF_TRAINING]
import { serve, launch } from "./smoke.mjs";

const dir = process.argv[2] || "site";
const trainSeconds = Number(process.argv[3] || 60);
const server = await serve(dir);
const url = `http://127.0.0.1:${server.address().port}/walker.html`;
const browser = await launch();
const page = await browser.newPage();
const problems = [];
page.on("console", (m) => { if (m.type() === "error") problems.push("console: " + m.text()); });
page.on("pageerror", (e) => problems.push("exception: " + e.message));
page.on("response", (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
await page.goto(url, { waitUntil: "load" });
await page.waitForFunction(() => /Shipped policy|Last policy/.test(document.getElementById("how").textContent), null, { timeout: 30000 });
console.log("policy:", await page.textContent("#how"));

// Refuse a corrupt file and keep the current policy.
await page.setInputFiles("#load", { name: "bad.json", mimeType: "application/json", buffer: Buffer.from('{"kind": "gae-explained/walker-policy", "format": 1, "agent": ') });
const refused = await page.textContent("#note");
if (!/refused/.test(refused)) problems.push("corrupt file not refused: " + refused);
console.log("corrupt file:", refused);

await page.waitForTimeout(3000);
const idle = await page.textContent("#measured");
console.log("idle:", idle);

await page.click("#train");
const t0 = Date.now();
const its = [];
page.on("console", (m) => { if (m.type() === "log" && m.text().startsWith("iteration")) its.push(m.text()); });
await page.waitForTimeout(trainSeconds * 1000);
const how = await page.textContent("#how");
const update = await page.textContent("#update");
const measured = await page.textContent("#measured");
console.log(`after ${(Date.now() - t0) / 1000} s of training: ${how}`);
console.log(update);
console.log(measured);
await page.screenshot({ path: "/tmp/walker-page.png", fullPage: true });
if (!/iteration \d+/.test(how)) problems.push("no training iteration arrived: " + how);
await browser.close();
server.close();
if (problems.length) { console.error(problems.join("\n")); process.exit(1); }
console.log("walker page OK");
