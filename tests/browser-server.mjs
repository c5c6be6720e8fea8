// One headless Chromium for all the page tests of `make test`: prints its WebSocket endpoint on
// the first line of stdout, then keeps running until it is sent SIGTERM or SIGINT.
// scripts/test.sh starts it, hands the endpoint to each test in GAE_BROWSER_WS and stops it at
// the end, so the suite pays for one browser start instead of one per script.
import { chromium } from "playwright-core";
import { CHROMIUM } from "./smoke.mjs";

const server = await chromium.launchServer(CHROMIUM);
console.log(server.wsEndpoint());
const stop = async () => { await server.close(); process.exit(0); };
process.on("SIGTERM", stop);
process.on("SIGINT", stop);
