# rlbook — the two commands are `make book` and `make test`; both set up .venv on first use.
#
#   make book      set up, execute every notebook, build _build/html (warnings are errors)
#   make test      set up, run every test (library, notebooks through nbval, build, browser)
#   make execute   re-run every chapter notebook in place so its stored outputs are fresh
#   make lab       JupyterLab on the book
#   make student   student copies of every notebook (solutions removed) in student/
#   make bench     speed benchmarks (print ratios against baselines)

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
ASSETS := book/_vendor/.installed
NOTEBOOKS := $(sort $(wildcard book/[0-9][0-9]_*.ipynb))

# Every kernel the Makefile starts (book build, nbval, execute) pre-renders explorable figures.
export RLBOOK_STATIC_WIDGETS := 1
export PYDEVD_DISABLE_FILE_VALIDATION := 1

.PHONY: setup book test execute lab student bench clean

setup: $(STAMP) $(ASSETS)

$(STAMP): requirements.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 --display-name "Python 3 (rlbook)" >/dev/null
	touch $@

# MathJax, the ipywidgets HTML manager and RequireJS come from npm (pinned in package-lock.json)
# and are served from the site itself, so the book never asks a CDN for anything.
$(ASSETS): package.json package-lock.json
	npm ci --no-audit --no-fund --loglevel=error
	rm -rf book/_vendor && mkdir -p book/_vendor/mathjax book/_vendor/html-manager
	cp -r node_modules/mathjax/es5/. book/_vendor/mathjax/
	cp -r node_modules/@jupyter-widgets/html-manager/dist/. book/_vendor/html-manager/
	cp node_modules/requirejs/require.js book/_vendor/require.js
	touch $@

book: setup
	$(BIN)/jupyter-book build . -W -n --keep-going

test: setup
	$(BIN)/python -m pytest

execute: setup
	$(BIN)/jupyter nbconvert --to notebook --execute --inplace \
		--ExecutePreprocessor.timeout=600 --ExecutePreprocessor.kernel_name=python3 \
		--ExecutePreprocessor.record_timing=False $(NOTEBOOKS)

lab: setup
	unset RLBOOK_STATIC_WIDGETS; $(BIN)/jupyter lab book/

student: setup
	$(BIN)/python -m rlbook_lib.exercises student student/

bench: setup
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf _build student book/_vendor node_modules
