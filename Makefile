# emacorr: two commands on a fresh machine with Python 3.11, make and gcc.
#   make demo   create .venv, install emacorr, run the bundled study (emacorr study) -> demo-out/report.html
#   make test   create/update .venv with the test extras and run the whole suite
PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python
PIP     = $(PY) -m pip
DEMO_OUT ?= demo-out

.PHONY: demo test lint test-nastran venv install install-test bench clean screenshot notebooks

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip

venv: $(VENV)/bin/python

# pip runs again only when pyproject.toml changed (stamp files in the venv): a rerun of
# `make demo` does no packaging work
$(VENV)/.installed: pyproject.toml | $(VENV)/bin/python
	$(PIP) install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(VENV)/bin/python
	$(PIP) install --quiet -e ".[test]"
	touch $@ $(VENV)/.installed

install: $(VENV)/.installed

install-test: $(VENV)/.installed-test

# the bundled study as one command (docs/study.md); a rerun reuses DEMO_OUT/cache
demo: install
	MPLBACKEND=Agg $(PY) -m emacorr study measurements/nasa_rig_study.toml --out $(DEMO_OUT)

test: install-test lint
	MPLBACKEND=Agg $(PY) -m pytest -q -p no:cacheprovider tests

# the README's picture of the report: headless Chromium (Debian package 'chromium') on DEMO_OUT/report.html
screenshot:
	test -f $(DEMO_OUT)/report.html || $(MAKE) demo
	mkdir -p docs/img
	chromium --headless --no-sandbox --disable-gpu --disable-background-networking --disable-component-update \
	  --disable-sync --no-first-run --hide-scrollbars --user-data-dir=$$(mktemp -d) --window-size=1280,1250 \
	  --virtual-time-budget=10000 --screenshot=docs/img/study_report.png file://$(abspath $(DEMO_OUT))/report.html

# the notebooks (notebooks/NN_*.py, jupytext percent format, paired with NN_*.ipynb): each .ipynb
# rebuilt from its source (jupytext --sync: the newer of the pair wins), then executed top to bottom
# in a fresh Jupyter kernel of this venv (nbclient's jupyter-execute) with the outputs saved in it
NOTEBOOKS = $(sort $(wildcard notebooks/[0-9][0-9]_*.py))
notebooks: install-test
	$(PY) -m ipykernel install --sys-prefix --name python3 --display-name "Python 3 (ipykernel)" >/dev/null
	@for nb in $(NOTEBOOKS); do \
	  $(VENV)/bin/jupytext --sync $$nb || exit 1; \
	  t0=$$(date +%s); \
	  env -u MPLBACKEND $(VENV)/bin/jupyter-execute --inplace --kernel_name=python3 $${nb%.py}.ipynb || exit 1; \
	  echo "$${nb%.py}.ipynb: executed in $$(( $$(date +%s) - t0 )) s"; \
	done

lint: install-test
	$(VENV)/bin/ruff check .

# pyNastran 1.4 pins numpy<2, so the OP2 reader is tested in a venv of its own
NASTRAN_VENV ?= .venv-nastran
test-nastran:
	test -x $(NASTRAN_VENV)/bin/python || $(PYTHON) -m venv $(NASTRAN_VENV)
	$(NASTRAN_VENV)/bin/python -m pip install --quiet -e ".[test,nastran]"
	MPLBACKEND=Agg $(NASTRAN_VENV)/bin/python -m pytest -q -p no:cacheprovider tests/fe/test_nastran.py

bench: install-test
	MPLBACKEND=Agg $(PY) benchmarks/run_all.py

clean:
	rm -rf $(VENV) $(NASTRAN_VENV) $(DEMO_OUT) build *.egg-info
