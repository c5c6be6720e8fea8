import { serve, launch } from "/work/wt-lesson/tests/smoke.mjs";
const [widget, ...sets] = process.argv.slice(2);
const server = await serve("/work/wt-lesson/site");
const base = `http://127.0.0.1:${server.address().port}/`;
const browser = await launch();
const page = await browser.newPage();
await page.goto(`${base}embed.html?widget=${widget}`);
await page.evaluate(() => window.gaeWidgets.ready);
for (const s of ["", ...sets]) {
  const out = await page.evaluate((s) => {
    const h = document.querySelector(".gae-widget").gaeHandle;
    for (const kv of s.split(",").filter(Boolean)) {
      const [k, v] = kv.split("=");
      if (k === "act") h.act(v); else h.set(k, v);
    }
    h.finish();
    return JSON.parse(h.readouts()).map((r) => r.join(": ")).join("\n  ");
  }, s);
  console.log(`[${s || "default"}]\n  ${out}`);
}
await browser.close(); server.close();
