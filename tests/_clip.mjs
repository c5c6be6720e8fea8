import { serve, launch } from "./smoke.mjs";
const [url, width, scale, selector, index, height, out, click] = process.argv.slice(2);
const server = await serve("site");
const base = `http://127.0.0.1:${server.address().port}/`;
const browser = await launch();
const ctx = await browser.newContext({ viewport: { width: Number(width), height: 900 }, deviceScaleFactor: Number(scale) });
const page = await ctx.newPage();
await page.goto(base + url);
await page.evaluate(() => window.gaeWidgets && window.gaeWidgets.ready);
if (click) { await page.click(click); await page.waitForTimeout(300); }
await page.waitForTimeout(200);
const box = await page.evaluate(([sel, i]) => { const r = document.querySelectorAll(sel)[i].getBoundingClientRect(); return { x: 0, y: r.top + scrollY - 10 }; }, [selector, Number(index)]);
await page.screenshot({ path: out, fullPage: true, clip: { x: 0, y: box.y, width: Number(width), height: Number(height) } });
await browser.close(); server.close();
