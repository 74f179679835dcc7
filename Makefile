# The README's two commands, `make demo` and `make test`, set themselves up through `venv`.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: venv demo test clean

venv: $(STAMP)

$(STAMP): requirements.txt constraints.txt setup.py setup.cfg package.xml
	@command -v $(PYTHON) >/dev/null || { echo "make: $(PYTHON) not found; set PYTHON=python3.11 or install Python 3.11" >&2; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -r requirements.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt --no-deps --no-build-isolation -e .
	touch $@

demo: venv
	@mkdir -p $(OUT)
	@for planner in $$($(BIN)/lake-coverage planners | cut -d' ' -f1); do \
		echo "== $$planner on config/maps/paper_lake.yaml"; \
		$(BIN)/lake-coverage plan config/maps/paper_lake.yaml --planner $$planner \
			--json $(OUT)/paper_lake_$$planner.json --png $(OUT)/paper_lake_$$planner.png || exit $$?; \
		echo "   wrote $(OUT)/paper_lake_$$planner.png and .json"; \
	done

test: venv
	$(BIN)/python -m pytest

clean:
	rm -rf $(VENV) $(OUT) build install log .pytest_cache .hypothesis
