#!/usr/bin/env node
//! mdBook preprocessor that renders the book's math to HTML at build time with npm's KaTeX.
//
// It does what the mdbook-katex crate (0.10, pre-render mode, `$`/`$$` delimiters) did for this
// book, with the KaTeX the page already ships its stylesheet and fonts from, so a fresh machine
// no longer compiles a second Rust tool for it (README, "How long `make test` takes"). The
// scanning rules are that crate's: a backslash escapes the next character, a run of backticks
// skips code up to the same run, `$$` opens display math before `$` opens inline math, a
// closing delimiter preceded by an odd number of backslashes does not close, and an unclosed
// delimiter or code span leaves the rest of the chapter as text. Math that KaTeX refuses is
// kept as written, with a warning on stderr, as the crate did.
//
// mdBook's protocol: `mdbook-katex.mjs supports <renderer>` exits 0 for every renderer, and a
// run reads `[context, book]` as JSON on stdin and writes the book back on stdout.
import { createRequire } from "node:module";
import { readFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(join(here, "..", "package.json"));
const katex = require("katex");

const BLOCK = "$$";
const INLINE = "$";

/** KaTeX's options as the crate passed them (its defaults), inline or display. */
function options(displayMode) {
  return {
    displayMode,
    output: "html",
    leqno: false,
    fleqn: false,
    throwOnError: true,
    errorColor: "#cc0000",
    macros: {},
    minRuleThickness: -1,
    maxSize: Infinity,
    maxExpand: 1000,
    trust: false,
  };
}

/** Splits `text` into pieces: {kind: "text" | "inline" | "display", body}. */
export function scan(text) {
  const pieces = [];
  let checkpoint = 0; // start of the piece not yet emitted
  let i = 0;
  const push = (kind, end) => pieces.push({ kind, body: text.slice(checkpoint, end) });
  outer: while (i < text.length) {
    const c = text[i];
    if (text.startsWith(BLOCK, i) || c === INLINE) {
      const delim = text.startsWith(BLOCK, i) ? BLOCK : INLINE;
      let j = i + delim.length;
      for (;;) {
        const close = text.indexOf(delim, j);
        if (close < 0) break outer; // unclosed: the rest is text
        let backslashes = 0;
        for (let k = close - 1; k >= 0 && text[k] === "\\"; k--) backslashes++;
        if (backslashes % 2 === 0) {
          if (i > checkpoint) push("text", i);
          checkpoint = i + delim.length;
          push(delim === BLOCK ? "display" : "inline", close);
          i = checkpoint = close + delim.length;
          continue outer;
        }
        j = close + delim.length;
      }
    } else if (c === "\\") {
      i += 2;
    } else if (c === "`") {
      let run = 1;
      while (text[i + run] === "`") run++;
      const fence = "`".repeat(run);
      let j = i + run;
      for (;;) {
        const close = text.indexOf(fence, j);
        if (close < 0) break outer;
        j = close + run;
        if (text[j] !== "`") break;
        while (text[j] === "`") j++; // a longer run does not close: skip it whole
      }
      i = j;
    } else {
      i++;
    }
  }
  if (text.length > checkpoint) push("text", text.length);
  return pieces;
}

const warnOnStderr = (message) => process.stderr.write(message + "\n");

/** Renders one chapter's markdown: math becomes KaTeX HTML on one line, the rest is kept.
 *  `warn` receives a line for each formula KaTeX refuses (stderr by default). */
export function render(text, where = "", warn = warnOnStderr) {
  return scan(text)
    .map(({ kind, body }) => {
      if (kind === "text") return body;
      const display = kind === "display";
      try {
        return katex.renderToString(body, options(display)).replace(/\n/g, " ");
      } catch (e) {
        warn(`[katex] ${where}: kept as written: ${e.message}`);
        const d = display ? BLOCK : INLINE;
        return d + body + d;
      }
    })
    .join("");
}

function eachChapter(items, f) {
  for (const item of items) {
    const chapter = item && item.Chapter;
    if (!chapter) continue;
    f(chapter);
    eachChapter(chapter.sub_items || [], f);
  }
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  if (process.argv[2] === "supports") process.exit(0);
  const [, book] = JSON.parse(readFileSync(0, "utf8"));
  eachChapter(book.items, (chapter) => {
    chapter.content = render(chapter.content, chapter.path || chapter.name);
  });
  process.stdout.write(JSON.stringify(book));
}
