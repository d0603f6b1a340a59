# Two entry points for a fresh machine with Python 3.11: `make book` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: book test reproduce benchmarks clean

$(STAMP): requirements.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps -e .
	touch $@

book: $(STAMP)  ## build the HTML book (re-executes every chapter)
	$(BIN)/jupyter-book build . -W --keep-going
	@echo "open _build/html/index.html"

test: $(STAMP)  ## run the test suite, a test file per core (pytest-xdist)
	$(BIN)/python -m pytest -n auto --dist loadfile

reproduce: $(STAMP)  ## regenerate every dataset in data/
	$(BIN)/wingaero reproduce

benchmarks: $(STAMP)  ## time the solver (numbers go in benchmarks/README.md)
	$(BIN)/python benchmarks/run.py

clean:
	rm -rf _build $(VENV)
