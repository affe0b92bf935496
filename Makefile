# cbers-srp: every target sets up a virtual environment from the pinned lock first.
#   make test [PYTHON=python3.13]          ruff and mypy, then the test suite (it also executes every notebook)
#   make book [TLE=f] [SAT=s] [NORAD=n]    execute every notebook and build the HTML book
#   make pdf [TLE=f] [SAT=s] [NORAD=n]     the whole book as one PDF (book/_build/pdf/cbers-srp.pdf)
#   make lab [TLE=f] [SAT=s] [NORAD=n]     open JupyterLab on notebooks/
#   make bench                             run the benchmarks (benchmarks/results.md)
#   make fuzz [FUZZ_RUNS=n]                fuzz the TLE reader, then the command line, n inputs each (default 200000)
#
# PYTHON may be any Python 3.11, 3.12 or 3.13 (default python3.11, else python3); a name that
# pyenv knows but has not activated (python3.13 with pyenv's global 3.11) is found in pyenv's
# versions.  The default Python's environment is .venv; PYTHON=... given on the command line or
# in the environment gets .venv-X.Y, so that several live side by side.

# A value given on the command line is data: shq quotes it for the shell (single quotes, each '
# as '\''), and $(value X) takes it as typed, so make expands no $ in it.
shq = '$(subst ','\'',$(1))'

PYTHON ?= $(shell command -v python3.11 >/dev/null 2>&1 && python3.11 -c '' 2>/dev/null \
                  && echo python3.11 || echo python3)
# PYTHON as typed (the default is the $(shell ...) above, expanded).
PYTHON_TYPED := $(if $(filter command line environment,$(origin PYTHON)),$(value PYTHON),$(PYTHON))
define newline


endef
ifneq ($(findstring $(newline),$(PYTHON_TYPED)),)
$(error make: PYTHON holds a line break; give the name or the path of a Python)
endif
PY     := $(shell p=$(call shq,$(PYTHON_TYPED)); if "$$p" -c '' >/dev/null 2>&1; then command -v "$$p" || echo "$$p"; \
            elif command -v pyenv >/dev/null 2>&1; then \
              for v in $$(pyenv versions --bare 2>/dev/null); do \
                c="$$(pyenv root)/versions/$$v/bin/$$(basename "$$p")"; \
                if [ -x "$$c" ] && "$$c" -c '' >/dev/null 2>&1; then echo "$$c"; break; fi; \
              done; fi)
PYVER  := $(shell $(call shq,$(PY)) -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)
ifneq ($(filter command line environment,$(origin PYTHON)),)
VENV   ?= .venv-$(PYVER)
else
VENV   ?= .venv
endif
# VENV and FUZZ_RUNS go into recipes and target names as they are: a value with a space, a
# quote or a $ is refused in one line rather than read by make or a shell.
plain_path = $(shell printf '%s' $(call shq,$(1)) | LC_ALL=C grep -qx '[A-Za-z0-9_./+-]*' && echo ok)
ifneq ($(filter command line environment,$(origin VENV)),)
ifneq ($(call plain_path,$(value VENV)),ok)
$(error make: VENV may hold letters, digits and _ . / + - only, got '$(value VENV)')
endif
endif
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
# One lock pins the same versions on 3.11, 3.12 and 3.13; a requirements/pyXYZ.lock, if one is
# ever needed for a Python whose wheels differ, is taken instead for that Python.
LOCK   := $(or $(wildcard requirements/py$(subst .,,$(PYVER)).lock),requirements.lock)
TLE    ?=
SAT    ?=
NORAD  ?=
FAST   ?=
FUZZ_RUNS ?= 200000
ifneq ($(shell printf '%s' $(call shq,$(value FUZZ_RUNS)) | LC_ALL=C grep -qx '[0-9][0-9]*' && echo ok),ok)
$(error make: FUZZ_RUNS is a number of inputs (digits), got '$(value FUZZ_RUNS)')
endif

# The book's inputs reach book/build.py, book/pdf.py and JupyterLab as environment variables,
# verbatim: no shell parses them, make expands no $ in them (make book SAT='"; touch x; "'
# looks for a satellite of that name; TLE='in/$sat.tle' is that file).
# make itself would export a variable given on its command line, expanded ($(shell ...) run):
# these four go as CBERS_SRP_* only.
unexport TLE SAT NORAD FAST PYTHON VENV FUZZ_RUNS
book pdf lab: export CBERS_SRP_TLE = $(value TLE)
book pdf lab: export CBERS_SRP_SAT = $(value SAT)
book pdf lab: export CBERS_SRP_NORAD = $(value NORAD)
book pdf lab: export CBERS_SRP_FAST = $(value FAST)

export PIP_DISABLE_PIP_VERSION_CHECK := 1

.PHONY: venv test book pdf lab bench fuzz clean

$(STAMP): $(LOCK) pyproject.toml
	@test -n $(call shq,$(PY)) || { printf 'make: cannot run PYTHON=%s (not on PATH, nor among pyenv'"'"'s versions)\n' $(call shq,$(PYTHON_TYPED)) >&2; exit 2; }
	@$(call shq,$(PY)) -c 'import sys; sys.version_info >= (3, 11) or sys.exit("make: Python 3.11 or newer is needed (3.11-3.13 are tested); PYTHON=" + sys.argv[1] + " is " + sys.version.split()[0])' $(call shq,$(PYTHON_TYPED))
	$(call shq,$(PY)) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip==26.3"
	$(BIN)/python -m pip install --quiet --no-deps -r $(LOCK)
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python -m pip check
	@touch $@

venv: $(STAMP)

# The gates first (pyproject.toml configures both): the linter, the type checker, then the tests.
test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy
	$(BIN)/python -m pytest

book: $(STAMP)
	$(BIN)/python book/build.py

pdf: $(STAMP)
	$(BIN)/python book/pdf.py

lab: $(STAMP)
	$(BIN)/jupyter lab notebooks/

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

# Coverage-guided with atheris (pinned in requirements.lock); -seed fixes the run.
# tests/fuzz_cli.py: random argument lists, TLE files and output folders into cbers_srp.cli.main.
fuzz: $(STAMP)
	$(BIN)/python tests/fuzz_tle.py -runs=$(FUZZ_RUNS) -seed=1
	$(BIN)/python tests/fuzz_cli.py -runs=$(FUZZ_RUNS) -seed=1

clean:
	rm -rf book/_build

# The sweep (issue 22 point 5, tests/sweep.py): every chapter notebook for each of its 43
# satellites (every orbit class of the book, several of each), fast, two at a time, with every
# claim check and the page checks on the outputs; then a full book of a geostationary
# satellite and one of a highly eccentric orbit, by Sphinx.  It lists every failure.
.PHONY: sweep
sweep: $(STAMP)
	$(BIN)/python tests/sweep.py
