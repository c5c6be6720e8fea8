// For pages that embed GAE Explained simulations by iframe: include this once,
//   <script src="https://…/embed-helper.js" async></script>
// and every iframe showing the site's embed.html gets the height its content needs (no scroll
// bar, no gap). The embedded page posts {type: "gae-explained:resize", height} on load and on
// every size change; this script sets the height of the iframe that sent it.
(function () {
  "use strict";
  if (window.gaeEmbedHelper) return;
  const TYPE = "gae-explained:resize";
  function frameOf(source) {
    for (const f of document.getElementsByTagName("iframe")) if (f.contentWindow === source) return f;
    return null;
  }
  addEventListener("message", (e) => {
    const d = e.data;
    if (!d || d.type !== TYPE) return;
    const h = Number(d.height);
    const frame = frameOf(e.source); // only the page's own iframes, whoever else posts
    if (!frame || !isFinite(h) || h <= 0) return;
    frame.style.height = Math.ceil(Math.min(h, 20000)) + "px";
    frame.style.overflow = "hidden";
    frame.dataset.gaeHeight = String(Math.ceil(h));
  });
  // Frames that loaded before this script ran have already posted: ask them again.
  const ask = () => { for (const f of document.getElementsByTagName("iframe")) if (f.contentWindow) f.contentWindow.postMessage({ type: "gae-explained:ask-size" }, "*"); };
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", ask);
  else ask();
  window.gaeEmbedHelper = { ask };
})();
