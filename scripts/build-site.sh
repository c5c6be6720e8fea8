#!/usr/bin/env bash
#! Builds the release wasm, the book and the pages into one static folder, site/.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "[build] wasm (release)"
wasm-pack --quiet build --release --target web --out-dir pkg --no-typescript --no-pack

# book.toml names these files relative to book/ (additional-css/js); they are built or vendored,
# so they are placed there for the build only (and ignored by git). KaTeX's fonts go beside
# the stylesheet in book/src/katex/ so that mdBook copies them next to it in the output.
echo "[build] book"
cp www/gae-loader.js www/widgets.css www/quiz.js www/quiz.css www/steps.js book/
mkdir -p book/katex book/src/katex
cp node_modules/katex/dist/katex.min.css book/katex/
rm -rf book/src/katex/fonts && cp -r node_modules/katex/dist/fonts book/src/katex/fonts
rm -rf site
mdbook build book --dest-dir "$PWD/site"

echo "[build] pages"
cp www/*.html www/*.js www/*.css site/ 2>/dev/null || true
[ -d www/assets ] && cp -r www/assets site/
mkdir -p site/pkg && cp pkg/*.js pkg/*.wasm site/pkg/
# Pages without an icon link (mdBook's toc.html) make browsers ask for /favicon.ico.
cp site/favicon.png site/favicon.ico
echo "[build] site/ is ready ($(du -sh site | cut -f1); wasm $(du -h pkg/gae_explained_bg.wasm | cut -f1))"
