# Two entry points for a fresh machine with Python 3.11: `make demo` and `make test`.
PYTHON ?= python3.11
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: install demo test test-slow test-long test-research lint bench clean

$(BIN)/.installed: setup.cfg pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip setuptools wheel
	# torch is pinned to ==2.13.0 in setup.cfg: the CPU build on disk (a looser pin pulls CUDA).
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

install: $(BIN)/.installed

# The optional Ray extra: only test-slow needs it (`make test`, i.e. CI, stays free of Ray).
$(BIN)/.installed-ray: $(BIN)/.installed
	$(BIN)/pip install --quiet -e '.[ray]'
	touch $@

demo: install
	$(BIN)/python scripts/demo.py --out results/demo

test: install
	$(BIN)/pytest -q

# The Ray tests (marked slow) must run here, not skip: Ray has to import, and
# UAVSB3_REQUIRE_RAY=1 turns their skip-without-Ray into a failure (tests/conftest.py).
test-slow: $(BIN)/.installed-ray
	@$(BIN)/python -c "import ray" || { echo "make test-slow: Ray does not import; the Ray tests need it (pip install -e '.[ray]')" >&2; exit 1; }
	UAVSB3_REQUIRE_RAY=1 $(BIN)/pytest -q -m slow

# The hypothesis properties at 2,000 examples each, then the learning tests too long for
# test-slow (the MLP student cloned from EPG, ladder rung b).
test-long: install
	$(BIN)/pytest -q --hypothesis-profile=long
	$(BIN)/pytest -q -m long

# The research probes' tests (research/README.md): not part of `make test` or CI, whose
# pytest collects tests/ only (testpaths in pyproject.toml).
test-research: install
	$(BIN)/pytest -q research/tests

# RLlib in a venv of its own: ray[rllib] pins Gymnasium (2.61: gymnasium==1.2.2, below the
# 1.4 of .venv), so the `rllib` extra never goes into .venv. torch stays at the exact CPU pin.
RLLIB_VENV ?= .venv-rllib
RLLIB_BIN := $(RLLIB_VENV)/bin

.PHONY: install-rllib test-rllib

$(RLLIB_BIN)/.installed: setup.cfg pyproject.toml
	$(PYTHON) -m venv $(RLLIB_VENV)
	$(RLLIB_BIN)/pip install --quiet --upgrade pip setuptools wheel
	$(RLLIB_BIN)/pip install --quiet -e '.[test,rllib]' torch==2.13.0
	touch $@

install-rllib: $(RLLIB_BIN)/.installed

# The RLlib test (one tiny PPO iteration) and the env's quick tests on RLlib's Gymnasium.
test-rllib: install-rllib
	$(RLLIB_BIN)/pytest -q tests/test_rllib.py tests/test_registry.py \
		tests/test_pettingzoo_api.py tests/test_action_masks.py

lint: install
	$(BIN)/ruff check uavsb3 scripts tests

bench: install
	$(BIN)/python scripts/bench_env.py --out results/bench_env.md

clean:
	rm -rf $(VENV) *.egg-info .pytest_cache .hypothesis
