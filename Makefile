# The README's two commands. Each does the whole set-up first (install what is missing, build),
# so both work on a fresh Debian 12 machine.
.PHONY: setup build demo test lint bench screenshots clean help

help:
	@echo "make demo   set up, then run the full system in simulation with a simulated operator"
	@echo "make test   set up, then lint, unit tests, rostests; one summary line"
	@echo "make bench  set up, then run the benchmarks in bench/ (figures to docs/benchmarks.md)"

setup:
	scripts/setup.sh

demo: setup
	scripts/demo.sh

test: setup
	scripts/test.sh

lint: setup
	scripts/env.sh ruff check .

bench: setup
	scripts/bench.sh

clean:
	rm -rf build devel install
