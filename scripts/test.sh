#!/usr/bin/env bash
#! Runs every check: format, lints, native tests, browser tests, the book, and a page smoke test.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n== %s (%s)\n' "$*" "$(date +%T)"; }
# Waits for a background job, prints its log whole and removes it; returns the job's status.
finish() { # PID LOG
  local status=0
  wait "$1" || status=$?
  cat "$2"
  rm -f "$2"
  return "$status"
}

step "cargo fmt --check"
cargo fmt --check

# The site build (two release wasm modules, the book, the pages) runs beside the tests from the
# start, in a target folder of its own (cargo would otherwise make the two wait on one lock), and
# its output is shown when the page tests need it. Most of its time is single-threaded (the fat
# LTO link and npm's wasm-opt, which runs as wasm in node), so on two cores it fills the core the
# test builds leave idle instead of adding its minutes after them.
step "site build (release wasm, book, pages): started in the background"
site_log=$(mktemp)
# setsid: its own process group, so a failing test stops the whole build (cargo, wasm-opt) too.
setsid bash scripts/build-site.sh >"$site_log" 2>&1 &
site_pid=$!
trap 'kill -- -"$site_pid" 2>/dev/null || true' EXIT

# Clippy lints while the tests compile, instead of in check builds of their own: with clippy's
# driver as cargo's workspace wrapper, every crate of this workspace is compiled by clippy-driver
# (rustc plus clippy's lints, the way `cargo clippy` runs it), and the dependencies by plain
# rustc. The lints are the same `-D warnings` as `cargo clippy -- -D warnings`, over the same
# targets, but the dependencies are compiled once per target instead of once to check them and
# again to test (README, "How long `make test` takes", has the measurement).
export RUSTC_WORKSPACE_WRAPPER=clippy-driver
export CLIPPY_ARGS="-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__"

step "cargo test (native; clippy lints every target as it compiles)"
cargo test --all-targets --no-run

# The native tests then run in the background while the wasm32 builds below compile, and their
# log is printed whole when they are waited for. Neither needs the other, cargo holds its lock on
# target/ only while it builds, and each alone leaves a core idle at times (a test binary whose
# last long test runs alone; the wasm32 builds' single-crate stretches). Their failure fails the
# run as before.
step "native tests: started in the background"
native_log=$(mktemp)
setsid cargo test >"$native_log" 2>&1 &
native_pid=$!
trap 'kill -- -"$site_pid" 2>/dev/null || true; kill -- -"$native_pid" 2>/dev/null || true' EXIT
# Until its first test binary starts, so that its check of the build (under cargo's lock) is not
# queued behind the wasm32 build's.
for _ in $(seq 300); do grep -q '^ *Running ' "$native_log" && break; sleep 0.1; done

# The wasm32 builds below compile every dependency unoptimised: Cargo.toml optimises the physics
# crates in test builds for the walker's native tests, but the browser tests only mount and draw
# widgets (2 s either way), and opt-level 0 builds them 20 s sooner. The names are read from
# Cargo.toml's `[profile.dev.package.NAME]` sections, so the two lists cannot drift apart.
WASM_DEBUG_DEPS=()
while read -r name; do
  WASM_DEBUG_DEPS+=(--config "profile.dev.package.$name.opt-level=0")
done < <(sed -n 's/^\[profile\.dev\.package\.\([A-Za-z0-9_-]*\)\]$/\1/p' Cargo.toml)
[ ${#WASM_DEBUG_DEPS[@]} -gt 0 ] || { echo "FAIL: no optimised test dependencies found in Cargo.toml"; exit 1; }

step "wasm-pack test --headless --chrome (browser tests; clippy lints the wasm32 edge as it compiles)"
log=$(mktemp)
wasm-pack test --headless --chrome -- --test web "${WASM_DEBUG_DEPS[@]}" 2>&1 | tee "$log"
# A test file without run_in_browser is silently skipped: insist that tests really ran.
passed=$(grep -Eo 'test result: ok\. [0-9]+ passed' "$log" | awk '{s += $4} END {print s + 0}')
if [ "$passed" -eq 0 ]; then
  echo "FAIL: no browser test ran"
  exit 1
fi
echo "browser tests passed: $passed"

# The two modules the site ships are built with one feature each: lint them as built, in debug
# builds (a few dependencies are rebuilt: without the tests' dev-dependencies their features
# differ; about 40 s for both).
step "clippy: the two shipped wasm32 feature sets (widgets alone, walker alone)"
cargo build --target wasm32-unknown-unknown --lib --no-default-features --features widgets "${WASM_DEBUG_DEPS[@]}"
cargo build --target wasm32-unknown-unknown --lib --no-default-features --features walker "${WASM_DEBUG_DEPS[@]}"

step "the book's math preprocessor (scripts/mdbook-katex.mjs)"
node tests/mdbook-katex.mjs

step "native tests: waiting for them"
finish "$native_pid" "$native_log" || { echo "FAIL: the native tests failed (their log is above)"; exit 1; }

step "site build (release wasm, book, pages): waiting for it"
finish "$site_pid" "$site_log" || { echo "FAIL: the site build exited with $?"; exit 1; }

# One Chromium for the four page tests below: each connects to it rather than starting its own.
step "one headless Chromium for the page tests"
browser_out=$(mktemp)
node tests/browser-server.mjs >"$browser_out" </dev/null &
browser_pid=$!
trap 'kill "$browser_pid" 2>/dev/null || true; rm -f "$browser_out"' EXIT # the site build is done
for _ in $(seq 100); do grep -q '^ws://' "$browser_out" && break; sleep 0.1; done
GAE_BROWSER_WS=$(grep -m1 '^ws://' "$browser_out") || { echo "Chromium did not start:"; cat "$browser_out"; exit 1; }
export GAE_BROWSER_WS
echo "browser at $GAE_BROWSER_WS"

# The page tests run in two lanes at once against that Chromium: one lane alone leaves a core
# idle while it waits on pages (loads, debounced URL updates, timeouts), so two lanes took 5:02
# where one took 6:00 (README). Each lane's log is printed whole when it ends; a failure
# in either fails the run. The lanes are balanced on the times each part printed in a clean-clone
# run (README, "How long `make test` takes"): the chapters' smoke and guided tests, the teacher's
# kit and reach's byte budgets and SVG downloads in one; the walker page and reach's embeds, axe
# audit and touch checks in the other.
lane() { # LOG COMMANDS…: runs a lane's steps in order, stopping at the first failure
  local log=$1
  shift
  (set -e; "$@") >"$log" 2>&1
}
chapters_lane() {
  step "page smoke test (headless Chromium)"
  node tests/smoke.mjs site
  step "guided steps and quizzes: every preset moves its readout as the prose says (headless Chromium)"
  node tests/guided.mjs site
  step "teacher's kit: quizzes without storage, SCORM packages in scorm-again, slide deck, handouts"
  local kit
  kit=$(mktemp -d)
  python3 scripts/course-pack.py --site site --out "$kit/course" --mastery 80
  MASTERY=80 node tests/scorm.mjs "$kit/course"
  node tests/quiz-storage.mjs site
  node tests/slides.mjs site
  node tests/handouts.mjs site
  rm -rf "$kit"
  step "reach, part 1: byte budgets, SVG downloads"
  node tests/reach.mjs site bytes svg
}
walker_reach_lane() {
  step "walker page: shipped policy, refused file, training in the worker matches the native run"
  node tests/walker_page.mjs site
  step "reach, part 2: embeds from another origin, gallery snippets, axe-core audit, touch at 360 px"
  node tests/reach.mjs site embed axe touch
}
step "page tests in two lanes: (smoke, guided, teacher's kit, reach 1) and (walker page, reach 2)"
lane_a=$(mktemp)
lane_b=$(mktemp)
lane "$lane_a" chapters_lane &
pid_a=$!
lane "$lane_b" walker_reach_lane &
pid_b=$!
status_a=0
status_b=0
finish "$pid_a" "$lane_a" || status_a=$?
finish "$pid_b" "$lane_b" || status_b=$?
if [ "$status_a" -ne 0 ] || [ "$status_b" -ne 0 ]; then
  echo "FAIL: a page-test lane failed (smoke, guided, kit, reach 1: exit $status_a; walker page, reach 2: exit $status_b)"
  exit 1
fi

echo "== done ($(date +%T))"
