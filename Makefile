# The README's two commands, `make demo` and `make test`, set themselves up through `venv`.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out
# pytest-xdist worker processes for `make test` and `make check`: one more than the cores. The
# node tests spend part of their time waiting on the processes they start (with one worker per
# core, a fresh clone's pytest used 826 CPU-seconds in 500 s on 2 cores); a third worker fills
# that: 431 s (one run each).
JOBS ?= $(shell cores=$$(nproc 2>/dev/null || echo 1); echo $$((cores + 1)))

.PHONY: venv bytecode demo geo-demo geo-bench sail-bench paper bench figures test check clean

venv: $(STAMP)

$(STAMP): requirements.txt constraints.txt setup.py setup.cfg package.xml tools/ros2_compat/setup.py
	@command -v $(PYTHON) >/dev/null || { echo "make: $(PYTHON) not found; set PYTHON=python3.11 or install Python 3.11" >&2; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -r requirements.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt --no-deps --no-build-isolation -e .
	@# An editable install leaves share/ empty: link it to the source tree, as colcon's
	@# --symlink-install does, so ament_index finds the package and its config/.
	mkdir -p $(VENV)/share/ament_index/resource_index/packages $(VENV)/share/lake_coverage
	touch $(VENV)/share/ament_index/resource_index/packages/lake_coverage
	ln -sfn $(CURDIR)/config $(VENV)/share/lake_coverage/config
	ln -sf $(CURDIR)/package.xml $(VENV)/share/lake_coverage/package.xml
	@# The ROS 2 wheels have no ros2cli: add the small ros2 of tools/ros2_compat unless a real
	@# one is on PATH (a sourced ROS 2 install).
	if command -v ros2 >/dev/null 2>&1; then echo "using $$(command -v ros2)"; else \
		$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e tools/ros2_compat; fi
	touch $@

demo: venv
	@mkdir -p $(OUT)
	OUT=$(OUT) $(BIN)/python tools/demo.py

# A real lake from its shoreline in latitude and longitude to an autopilot's mission: import,
# plan for a 20 m boat, export every format and draw the route over the shoreline.
GEO_OUT := $(OUT)/geo
geo-demo: venv
	@mkdir -p $(GEO_OUT)
	$(BIN)/lake-coverage import config/lakes/labrador_lake.geojson --resolution 10 \
		-o $(GEO_OUT)/labrador_lake.yaml
	$(BIN)/lake-coverage plan $(GEO_OUT)/labrador_lake.yaml --tool-width 20 --hull-width 10 \
		--safety-margin 5 --json $(GEO_OUT)/route.json \
		$(foreach format,geojson gpx waypoints plan png,--export $(GEO_OUT)/route.$(format))

# Import plus plan of a 10 km2 lake at 2 m (2.5 M cells), timed, with peak memory.
geo-bench: venv
	OUT=$(OUT) $(BIN)/python tools/geo_bench.py

# The benchmark lakes sailed with obstacles their maps do not show, against omniscient plans:
# the quick lakes; `lake-coverage bench --obstacles` alone sails the whole suite.
sail-bench: venv
	@mkdir -p $(OUT)
	$(BIN)/lake-coverage bench --obstacles --quick --markdown $(OUT)/sail_benchmark.md

paper: venv
	@mkdir -p $(OUT)
	@for planner in $$($(BIN)/lake-coverage planners | cut -d' ' -f1); do \
		echo "== $$planner on config/maps/paper_lake.yaml"; \
		$(BIN)/lake-coverage plan config/maps/paper_lake.yaml --planner $$planner \
			--json $(OUT)/paper_lake_$$planner.json --png $(OUT)/paper_lake_$$planner.png || exit $$?; \
	done

bench: venv
	@mkdir -p $(OUT)/bench
	$(BIN)/lake-coverage bench --markdown $(OUT)/benchmark.md --png-dir $(OUT)/bench

figures: venv
	OUT=$(OUT) $(BIN)/python tools/figures.py

# The tests' Foxglove WebSocket client: Foxglove's own @foxglove/ws-protocol, under Node.
FOXGLOVE_CLIENT := test/foxglove_client
$(FOXGLOVE_CLIENT)/node_modules/.installed: $(FOXGLOVE_CLIENT)/package.json $(FOXGLOVE_CLIENT)/package-lock.json
	@command -v npm >/dev/null || { echo "make: npm not found: the live-view tests run Foxglove's client under Node.js; install Node.js 20 and npm" >&2; exit 2; }
	npm ci --prefix $(FOXGLOVE_CLIENT) --no-audit --no-fund --loglevel=error
	touch $@

# Where PYTHONDONTWRITEBYTECODE is set (it is on our CI machines), every node and CLI process
# a test starts compiled the package's modules afresh: 1.4 s to import the boat and planner
# nodes, 0.9 s from bytecode. Compile them once; a file edited later is compiled in memory.
bytecode: venv
	PYTHONDONTWRITEBYTECODE= $(BIN)/python -m compileall -q lake_coverage tools/ros2_compat/ros2_compat

# Everything CI runs: unit, property and fuzz tests at the ci example counts, the linters,
# the node processes, the Foxglove client and the colcon build. Workers steal tests from each
# other's queues at the end (tests take 0.01 to 60 s): for the same CPU time, a fresh clone ran
# pytest in 512.8 s against 531.5 s with xdist's default `load` (one run each).
test: venv bytecode $(FOXGLOVE_CLIENT)/node_modules/.installed
	$(BIN)/python -m pytest -n $(JOBS) --dist worksteal

# The edit-test loop: unit and property tests at a tenth of the examples, no ROS processes
# and no colcon build.
check: venv bytecode
	HYPOTHESIS_PROFILE=fast $(BIN)/python -m pytest -n $(JOBS) --dist worksteal -m 'not ros'

clean:
	rm -rf $(VENV) $(OUT) build install log .pytest_cache .hypothesis $(FOXGLOVE_CLIENT)/node_modules
