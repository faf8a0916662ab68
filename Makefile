# Quick start targets. `make run` and `make test` each set up .venv on first use.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: run test docs setup clean

$(VENV)/.installed-dev: pyproject.toml scripts/setup-venv.sh
	PYTHON=$(PYTHON) bash scripts/setup-venv.sh $(VENV) dev
	touch $@

setup: $(VENV)/.installed-dev

run: setup
	$(PY) -m lipm_push_env.cli eval --env-id LipmPush-v3 --out-dir runs/eval-v3
	$(PY) -m lipm_push_env.cli eval --env-id LipmPush-v2 --out-dir runs/eval-v2

test: setup
	$(PY) -m ruff check --select F,E9 lipm_push_env tests eval train scripts
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(PY) -m pytest -q

docs: setup
	$(PY) -m sphinx -W --keep-going -n -q docs docs/_build/html

clean:
	rm -rf $(VENV) build *.egg-info
