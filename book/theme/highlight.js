// Stand-in for highlight.js (about 46 KB gzipped), which only pages with a fenced code block need.
// mdBook's book.js calls hljs.configure and hljs.highlightBlock on every <code> at load; this
// collects the blocks inside <pre> and, when the first of them comes near the screen (or the page
// is printed), loads the real highlighter (copied to hljs-full.js by scripts/build-site.sh) and
// replays the calls, so a reader who never scrolls to the code never downloads it. Inline code
// needs no highlighter: book.js gives it the hljs class either way.
(function () {
  "use strict";
  const src = new URL("hljs-full.js", document.currentScript.src).href;
  let options = {};
  const queue = [];
  let loading = false;
  let watcher = null;
  window.addEventListener("beforeprint", function () { if (queue.length) load(); });
  function load() {
    if (loading) return;
    loading = true;
    const s = document.createElement("script");
    s.src = src;
    s.onload = function () {
      const real = window.hljs;
      if (!real || real === stub) return;
      real.configure(options);
      queue.forEach(function (b) { real.highlightBlock(b); });
    };
    document.head.appendChild(s);
  }
  const stub = {
    configure: function (o) { options = o || {}; },
    highlightBlock: function (block) {
      if (block.parentElement && block.parentElement.tagName === "PRE") {
        queue.push(block);
        if (!("IntersectionObserver" in window)) { load(); return; }
        watcher = watcher || new IntersectionObserver(function (seen) {
          if (seen.some(function (e) { return e.isIntersecting; })) { watcher.disconnect(); load(); }
        }, { rootMargin: "800px 0px" });
        watcher.observe(block.parentElement);
      }
    },
  };
  stub.highlightElement = stub.highlightBlock;
  window.hljs = stub;
})();
