#!/usr/bin/env bash
#! Builds the two release wasm modules, the book and the pages into one static folder, site/.
set -euo pipefail
cd "$(dirname "$0")/.."

# Binaryen passes per module (empty: skip wasm-opt). Overridable for measurements, e.g.
# `WASM_OPT_WALKER= bash scripts/build-site.sh` builds the walker without it.
WASM_OPT_WIDGETS=${WASM_OPT_WIDGETS--Oz}
# The walker takes -O1: as small gzipped as -O3 and as fast in the worker, in 9 s instead of about
# 100 (npm's wasm-opt runs as wasm in node, on one core); book/src/measured.md, "Bytes".
WASM_OPT_WALKER=${WASM_OPT_WALKER--O1}
# npm's binaryen (package.json; see scripts/setup.sh for why not Debian's). It must be told the
# features rustc's wasm32 target emits by default, plus the simd128 of .cargo/config.toml.
WASM_OPT=node_modules/binaryen/bin/wasm-opt
WASM_OPT_FEATURES="--enable-simd --enable-bulk-memory --enable-nontrapping-float-to-int
  --enable-sign-ext --enable-mutable-globals --enable-reference-types --enable-multivalue"

# A target folder of its own: `make test` runs this build beside its test builds, and one folder
# would make the two cargo runs wait on each other's lock (the release profiles share nothing with
# the test builds anyway). The modules are compiled by plain rustc even when the caller lints
# through clippy's driver (scripts/test.sh), which turns MIR optimisation off.
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target/site}
unset RUSTC_WORKSPACE_WRAPPER CLIPPY_ARGS

# One crate, two modules: a page downloads only the module it runs. The chapters' widgets carry
# no physics; the walker carries no widgets.
build_module() { # NAME FEATURES PASSES PROFILE
  local name=$1 features=$2 passes=$3 profile=$4
  echo "[build] wasm module $name (features: $features; cargo profile: $profile)"
  local profile_flag=(--profile "$profile")
  # `--profile release` would read wasm-pack's "custom" settings; --release reads "release".
  [ "$profile" = release ] && profile_flag=(--release)
  wasm-pack --quiet build "${profile_flag[@]}" --target web --out-dir pkg --out-name "$name" \
    --no-typescript --no-pack -- --no-default-features --features "$features"
  local wasm="pkg/${name}_bg.wasm"
  if [ -n "$passes" ] && [ -x "$WASM_OPT" ]; then
    local before
    before=$(stat -c %s "$wasm")
    # shellcheck disable=SC2086 # word splitting of the pass and feature lists is intended
    "$WASM_OPT" $passes $WASM_OPT_FEATURES "$wasm" -o "$wasm.opt" && mv "$wasm.opt" "$wasm"
    echo "[build]   wasm-opt $passes: $before → $(stat -c %s "$wasm") bytes"
  elif [ -n "$passes" ]; then
    echo "[build]   $WASM_OPT not found (scripts/setup.sh installs it): module left unoptimised"
  fi
}
rm -rf pkg
# The widgets module is compiled for size (Cargo.toml's wasm-size profile: opt-level "z"), which
# costs its redraws nothing measurable; the walker's physics and training are compiled for speed,
# they are the bottleneck of training, and the rest of its dependencies for size (Cargo.toml's
# wasm-walker profile). book/src/measured.md has the measurements.
WIDGETS_PROFILE=${WIDGETS_PROFILE-wasm-size}
WALKER_PROFILE=${WALKER_PROFILE-wasm-walker}
build_module gae_widgets "widgets,console_error_panic_hook" "$WASM_OPT_WIDGETS" "$WIDGETS_PROFILE"
build_module gae_walker "walker,console_error_panic_hook" "$WASM_OPT_WALKER" "$WALKER_PROFILE"

# book.toml names these files relative to book/ (additional-css/js); they are built or vendored,
# so they are placed there for the build only (and ignored by git). KaTeX's fonts go beside
# the stylesheet in book/src/katex/ so that mdBook copies them next to it in the output.
echo "[build] book"
cp www/gae-widget.js www/widgets.css www/quiz.js www/quiz.css www/steps.js book/
cp www/print.js www/print.css book/ # the print stylesheet and its widget snapshots (book.toml)
mkdir -p book/katex book/src/katex
cp node_modules/katex/dist/katex.min.css book/katex/
rm -rf book/src/katex/fonts && cp -r node_modules/katex/dist/fonts book/src/katex/fonts
# book/theme/highlight.js is a stand-in that loads mdBook's own highlighter only on pages with a
# code block; that highlighter is taken from the installed mdBook, so the two always match.
hl=$(mktemp -d)
(cd "$hl" && mdbook init --theme --force . </dev/null >/dev/null 2>&1)
cp "$hl/theme/highlight.js" book/src/hljs-full.js
rm -rf "$hl"
rm -rf site
mdbook build book --dest-dir "$PWD/site"

# The landing page replaces mdBook's index.html (a copy of introduction.html, which stays).
echo "[build] pages"
cp www/*.html www/*.js www/*.css site/ 2>/dev/null || true
[ -d www/assets ] && cp -r www/assets site/
mkdir -p site/pkg && cp pkg/*.js pkg/*.wasm site/pkg/
# The pages' own JavaScript and wasm-bindgen's glue are served minified by npm's terser
# (comments and white space out, local names shortened; top-level names and every string
# stay): about 10 KB gzipped less on the walker page and 7 KB on a chapter (measured.md,
# "Bytes"). www/ keeps the commented source.
for f in site/pkg/*.js $(cd www && ls *.js | sed 's#^#site/#'); do
  node_modules/.bin/terser "$f" --compress --mangle --output "$f.min" || { echo "terser failed on $f"; exit 1; }
  mv "$f.min" "$f"
done
# mdBook's toc.html (the sidebar for browsers without JavaScript) has no <title>.
grep -q "<title>" site/toc.html || sed -i '0,/<head>/s##<head><title>Contents — GAE Explained</title>#' site/toc.html
# Pages without an icon link (mdBook's toc.html) make browsers ask for /favicon.ico.
cp site/favicon.png site/favicon.ico
# The teacher's kit: reveal.js (npm) for slides.html, whose speaker notes are the chapters'
# guided steps; `make course-pack` and `make handouts` start from this folder.
mkdir -p site/reveal/plugin
cp node_modules/reveal.js/dist/reveal.js node_modules/reveal.js/dist/reveal.css site/reveal/
cp node_modules/reveal.js/dist/plugin/notes.js site/reveal/plugin/
python3 scripts/slide-notes.py site
sizes=$(for m in gae_widgets gae_walker; do printf '%s %s (%s gzipped); ' "$m" \
  "$(stat -c %s "pkg/${m}_bg.wasm")" "$(gzip -9c "pkg/${m}_bg.wasm" | wc -c)"; done)
echo "[build] site/ is ready ($(du -sh site | cut -f1); wasm bytes: ${sizes%; })"
