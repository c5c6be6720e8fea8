// Finds every <div class="gae-widget" data-widget="NAME"> on the page and mounts the Rust
// widget of that name. The same file serves the book's chapters and the embed page.
(function () {
  "use strict";
  const here = (document.currentScript && document.currentScript.src) || location.href;
  const pkg = new URL("pkg/gae_explained.js", here);
  const wasm = new URL("pkg/gae_explained_bg.wasm", here);
  const handles = [];
  let module = null;
  let exports = null; // the wasm instance's exports (its memory, for the benchmark page)

  function load() {
    if (!module) {
      module = import(pkg.href).then(async (m) => {
        exports = await m.default({ module_or_path: wasm });
        return m;
      });
    }
    return module;
  }

  function fail(el, message) {
    el.classList.add("gae-failed");
    const p = document.createElement("p");
    p.className = "gae-note";
    p.setAttribute("role", "alert");
    p.textContent = message; // text, never HTML: names come from URLs
    el.replaceChildren(p);
  }

  async function mountAll(root) {
    const nodes = Array.from((root || document).querySelectorAll(".gae-widget:not([data-mounted])"));
    if (nodes.length === 0) return handles;
    nodes.forEach((el) => el.setAttribute("data-mounted", "pending"));
    let m;
    try {
      m = await load();
    } catch (e) {
      nodes.forEach((el) => fail(el, "The simulations could not load (" + e.message + "). Serve the site over http, not file://."));
      return handles;
    }
    const embed = document.body.dataset.embed === "1";
    for (const el of nodes) {
      const name = el.dataset.widget || "";
      const prefix = embed ? "" : (el.dataset.id || name) + ".";
      try {
        const handle = m.mount(el, name, prefix, el.dataset.syncUrl !== "0", el.dataset.hide || "");
        handles.push(handle);
        el.setAttribute("data-mounted", "1");
        el.gaeHandle = handle;
      } catch (e) {
        fail(el, e.message || String(e));
        el.setAttribute("data-mounted", "error");
      }
    }
    return handles;
  }

  const ready = new Promise((resolve) => {
    const go = () => mountAll().then(resolve);
    if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", go);
    else go();
  });
  const wasmBytes = () => (exports && exports.memory ? exports.memory.buffer.byteLength : 0);
  window.gaeWidgets = { mountAll, handles, ready, load, wasmBytes };
})();
