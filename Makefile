# layerjam: the two commands of the README are `make verify` and `make test`.
PY := .venv/bin/python
SUITE ?= quick
OUT ?= report

.PHONY: setup verify test lint fast clean

setup:
	@bash scripts/setup.sh

verify: setup
	$(PY) -m verify.cli verify --suite $(SUITE) --out $(OUT)

lint: setup
	$(PY) -m ruff check analytic meshes fem verify tests benchmarks
	$(PY) -m ruff format --check analytic meshes fem verify tests benchmarks
	$(PY) -m mypy

test: lint
	$(PY) -m pytest

clean:
	rm -rf report .pytest_cache .mypy_cache .ruff_cache
