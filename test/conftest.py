"""Shared fixtures: the packaged paper lake and the paper's published routes."""

import json
from pathlib import Path

from lake_coverage.maps import load_map, paper_cell_to_grid
import pytest

REPOSITORY = Path(__file__).resolve().parents[1]
PAPER_LAKE_YAML = REPOSITORY / 'config' / 'maps' / 'paper_lake.yaml'
PAPER_FIXTURE = Path(__file__).resolve().parent / 'fixtures' / 'paper_map.json'


@pytest.fixture
def graph():
    """Yield a private ROS domain for node processes (see ros_harness); close it afterwards."""
    from ros_harness import RosGraph
    ros_graph = RosGraph()
    yield ros_graph
    ros_graph.close()


@pytest.fixture(scope='session')
def paper_lake():
    return load_map(PAPER_LAKE_YAML)


@pytest.fixture(scope='session')
def paper_data():
    return json.loads(PAPER_FIXTURE.read_text())


def published_route(paper_data, key):
    """Return a published paper route converted to grid (x, y) cells."""
    height = len(paper_data['grid'])
    return [paper_cell_to_grid(row, column, height)
            for row, column in paper_data[key]['sequence']]


# The reliability table: every class of bad input or fault the suite tries, how many cases of
# it ran, and the outcome each must have.  Printed at the end of the run for the README.
RELIABILITY = {}


def record_reliability(input_class, cases, expected):
    """Count ``cases`` more cases of ``input_class`` that met ``expected``."""
    entry = RELIABILITY.setdefault(input_class, [0, expected])
    entry[0] += cases


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not RELIABILITY:
        return
    verdict = 'all passed' if exitstatus == 0 else 'NOT all passed'
    terminalreporter.section(f'reliability table ({verdict})')
    terminalreporter.line('| input or fault | cases run | expected outcome |')
    terminalreporter.line('|---|---|---|')
    for input_class, (cases, expected) in RELIABILITY.items():
        terminalreporter.line(f'| {input_class} | {cases} | {expected} |')
