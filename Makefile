# The two commands a user needs: `make serve` and `make test`. Both install what is missing.
.PHONY: setup build serve test bench bench-web bench-walker figures clean course-pack handouts

PORT ?= 8000

setup:
	@bash scripts/setup.sh

build: setup
	@bash scripts/build-site.sh

serve: build
	@echo "Serving the explainer at http://127.0.0.1:$(PORT)/ (Ctrl-C stops)"
	@python3 scripts/serve.py $(PORT) site

test: setup
	@bash scripts/test.sh

# Native criterion benchmarks (numbers printed; nothing asserted).
bench: setup
	cargo bench

# Browser benchmark of every widget in headless Chromium (prints medians and memory).
bench-web: build
	node tests/bench-web.mjs site

# Regenerates the cart-pole results of chapter 8 (CSV, figures, tables; about 3 minutes).
figures:
	cargo run --release --bin gae -- cartpole-lambda
	cargo run --release --bin gae -- cartpole-grid

# The walker in headless Chromium: worker throughput, then time to walk for seeds 1-5 from the
# page's Train button (several minutes). `make bench-walker ARGS="--minutes 30"` measures memory.
bench-walker: build
	node tests/bench-walker.mjs site $(ARGS)

clean:
	rm -rf site pkg out

# The λ study on the walker's default torque task (λ 0, 0.9, 0.96, 0.99, 1 × 5 seeds × 400
# iterations; 2,182 s on 2 idle cores): CSV and SVG in book/src/figures, table in book/src/generated.
# Its runs collect each batch as one stream of episodes (`--segments 1`), as every run did before
# the page collected in parallel; chapter 8 says so beside its figure.
# scripts/cluster/ runs it in shards (every core, Slurm, Kubernetes): README, "The λ study on a cluster".
# `make walker-study-pd` runs the PD-target variant (150 iterations), `make walker-study-quadruped`
# the quadruped's (100 iterations, evaluated every 5, its own settings), `make walker-study-getup`
# getting up's (2,000 iterations, evaluated every 25: about three hours on 2 cores; run here to
# 500 iterations only, chapter 8; a cluster shards it as the biped's).
.PHONY: walker-study walker-study-pd walker-study-quadruped walker-study-getup
walker-study:
	cargo build --release --bin walker
	nice -n 10 target/release/walker lambda-study --task torque --iters 400 --eval-every 10 --segments 1

walker-study-pd:
	cargo build --release --bin walker
	nice -n 10 target/release/walker lambda-study --task pd-target --iters 150 --eval-every 10 --segments 1

walker-study-quadruped:
	cargo build --release --bin walker
	nice -n 10 target/release/walker lambda-study --quadruped --iters 100 --eval-every 5

walker-study-getup:
	cargo build --release --bin walker
	nice -n 10 target/release/walker lambda-study --get-up --iters 2000 --eval-every 25

# The teacher's kit (README, "Teaching with it"). `make course-pack` writes SCORM 1.2 and 2004
# packages of the whole book and of each chapter to site/course/; the mastery score (percent of
# a chapter's quiz answers right for "passed") is MASTERY. `make handouts` prints each chapter to
# site/handouts/chNN.pdf through headless Chromium. Both start from the site build.
MASTERY ?= 80
course-pack: build
	python3 scripts/course-pack.py --site site --mastery $(MASTERY)

handouts: build
	node scripts/handouts.mjs site
