// Stand-in for highlight.js (about 46 KB gzipped), which only pages with a fenced code block need.
// mdBook's book.js calls hljs.configure and hljs.highlightBlock on every <code> at load; this
// collects the blocks inside <pre> and, if there are any, loads the real highlighter (copied to
// hljs-full.js by scripts/build-site.sh) and replays the calls. Inline code needs no highlighter:
// book.js gives it the hljs class either way.
(function () {
  "use strict";
  const src = new URL("hljs-full.js", document.currentScript.src).href;
  let options = {};
  const queue = [];
  let loading = false;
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
        load();
      }
    },
  };
  stub.highlightElement = stub.highlightBlock;
  window.hljs = stub;
})();
