// The book's math preprocessor (scripts/mdbook-katex.mjs): its scanning rules, case by case, and
// KaTeX's output for a known formula. Plain node, no browser: `node tests/mdbook-katex.mjs`.
import assert from "node:assert/strict";
import { scan, render } from "../scripts/mdbook-katex.mjs";

const kinds = (text) => scan(text).map(({ kind, body }) => `${kind}:${body}`);

const cases = [
  ["no math at all", "plain text", ["text:plain text"]],
  ["inline", "a $x$ b", ["text:a ", "inline:x", "text: b"]],
  ["display before inline", "$$\\sum_t r_t$$", ["display:\\sum_t r_t"]],
  ["an escaped dollar opens nothing", "costs \\$5 and $y$", ["text:costs \\$5 and ", "inline:y"]],
  ["an escaped closing dollar does not close", "$a\\$b$ c", ["inline:a\\$b", "text: c"]],
  ["two backslashes do close", "$a\\\\$ c", ["inline:a\\\\", "text: c"]],
  ["code spans are skipped", "`$x$` and $y$", ["text:`$x$` and ", "inline:y"]],
  ["a longer backtick run does not close a shorter one", "`a``b` $z$", ["text:`a``b` ", "inline:z"]],
  ["fenced code is skipped", "```\n$x$\n```\n$y$", ["text:```\n$x$\n```\n", "inline:y"]],
  ["an unclosed dollar leaves the rest as text", "a $x b", ["text:a $x b"]],
  ["inline math closes at the next dollar, even the first of a pair", "$x $$", ["inline:x ", "text:$"]],
  ["an unclosed $$ does not fall back to $", "a $$x$ b", ["text:a $$x$ b"]],
  ["an unclosed code span leaves the rest as text", "`a $x$", ["text:`a $x$"]],
];
for (const [what, text, want] of cases) {
  assert.deepEqual(kinds(text), want, what);
}

// Rendering: inline and display math become KaTeX HTML on one line, text is untouched.
const html = render("γ is $\\gamma$ and\n\n$$\\hat A_t = \\delta_t$$\n");
assert.ok(html.startsWith("γ is <span class=\"katex\">"), "inline math becomes a katex span");
assert.ok(html.includes("<span class=\"katex-display\">"), "display math becomes katex-display");
assert.ok(!html.includes("$"), "no delimiter is left");
assert.equal(html.split("\n").length, 4, "each formula stays on one line: " + JSON.stringify(html));
// Math KaTeX refuses is kept as written, with a warning that names the chapter, as
// mdbook-katex did.
const warnings = [];
const bad = render("x $\\frac{1$ y", "ch99.md", (w) => warnings.push(w));
assert.equal(bad, "x $\\frac{1$ y");
assert.equal(warnings.length, 1, "one warning for the refused formula");
assert.match(warnings[0], /^\[katex\] ch99\.md: kept as written: KaTeX parse error/);

console.log(`mdbook-katex: ${cases.length + 7} checks passed`);
