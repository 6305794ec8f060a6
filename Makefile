# The two commands: `make demo` (the main job) and `make test` (every test). Both set up first.
.PHONY: setup demo test unit system integration lint bench
SHELL := /bin/bash

setup:
	bash scripts/setup

demo: setup
	bash scripts/demo

test: setup
	bash scripts/run_tests all

unit: setup
	bash scripts/run_tests unit

system: setup
	bash scripts/run_tests system

integration: setup
	bash scripts/run_tests integration

lint: setup
	bash scripts/run_tests lint

bench: setup
	bash scripts/bench
