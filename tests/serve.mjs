// The static server every page test and benchmark uses, like `make serve`'s (scripts/serve.py):
// files under a folder with their MIME types (wasm's included), a folder's index.html, 404
// otherwise; optionally in-memory pages, extra headers, a request log and other files for
// chosen paths.
import { createServer } from "node:http";
import { readFile } from "node:fs/promises";
import { extname, join, normalize } from "node:path";

export const TYPES = { ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".css": "text/css",
  ".wasm": "application/wasm", ".json": "application/json", ".png": "image/png", ".svg": "image/svg+xml",
  ".woff2": "font/woff2", ".woff": "font/woff", ".ttf": "font/ttf", ".ico": "image/x-icon", ".xml": "text/xml" };

/// Serves `dir` (or nothing, when it is null) on 127.0.0.1 at a free port; resolves to the
/// listening server. `pages` maps paths to in-memory HTML (a string, or a function called per
/// request); `headers` go on every response; `onRequest(path)` sees every request's path;
/// `fileFor(path)` may name another file for a path (null for the usual one).
export function serve(dir, { pages = {}, headers = {}, onRequest = () => {}, fileFor = () => null } = {}) {
  const server = createServer(async (req, res) => {
    const path = normalize(decodeURIComponent(new URL(req.url, "http://x").pathname)).replace(/^(\.\.[/\\])+/, "");
    onRequest(path);
    const page = pages[path];
    if (page !== undefined) {
      res.writeHead(200, { ...headers, "content-type": "text/html" });
      res.end(typeof page === "function" ? page() : page);
      return;
    }
    let file = fileFor(path) ?? (dir ? join(dir, path) : null);
    if (file && file.endsWith("/")) file = join(file, "index.html");
    try {
      if (!file) throw new Error("no such file");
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
