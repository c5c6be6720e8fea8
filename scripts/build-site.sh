#!/usr/bin/env bash
#! Builds the release wasm, the book and the pages into one static folder, site/.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "[build] wasm (release)"
wasm-pack --quiet build --release --target web --out-dir pkg --no-typescript --no-pack

# mdBook copies what it finds in book/src; these are built or vendored, so they are placed
# there for the build only (and ignored by git).
echo "[build] book"
cp www/gae-loader.js www/widgets.css book/src/
for f in www/quiz.js www/quiz.css; do [ -f "$f" ] && cp "$f" book/src/; done
mkdir -p book/src/katex
cp node_modules/katex/dist/katex.min.css book/src/katex/
rm -rf book/src/katex/fonts && cp -r node_modules/katex/dist/fonts book/src/katex/fonts
rm -rf site
mdbook build book --dest-dir "$PWD/site"

echo "[build] pages"
cp www/*.html www/*.js www/*.css site/ 2>/dev/null || true
[ -d www/assets ] && cp -r www/assets site/
mkdir -p site/pkg && cp pkg/*.js pkg/*.wasm site/pkg/
echo "[build] site/ is ready ($(du -sh site | cut -f1); wasm $(du -h pkg/gae_explained_bg.wasm | cut -f1))"
