"""
Shared fixtures, the hypothesis profiles, the reliability table and the suite's timing.

The hypothesis profile comes from HYPOTHESIS_PROFILE:

- ``ci`` (the default, what ``make test`` and CI run);
- ``fast`` (``make check``: a tenth of the examples, for the edit-test loop);
- ``thorough`` (4 times the ``ci`` examples, for a long local run).

Tests take their example counts from ``example_count``, so that one variable scales them all.
"""

import json
import os
from pathlib import Path
import time

from hypothesis import HealthCheck, settings
from lake_coverage.maps import load_map, paper_cell_to_grid
import pytest

REPOSITORY = Path(__file__).resolve().parents[1]
PAPER_LAKE_YAML = REPOSITORY / 'config' / 'maps' / 'paper_lake.yaml'
PAPER_FIXTURE = Path(__file__).resolve().parent / 'fixtures' / 'paper_map.json'


#: How many examples each profile runs for every example the ``ci`` profile runs.
EXAMPLE_SCALE = {'ci': 1.0, 'fast': 0.1, 'thorough': 4.0}
HYPOTHESIS_PROFILE = os.environ.get('HYPOTHESIS_PROFILE', 'ci')
if HYPOTHESIS_PROFILE not in EXAMPLE_SCALE:
    raise pytest.UsageError(f'HYPOTHESIS_PROFILE={HYPOTHESIS_PROFILE!r} is not a profile; '
                            f'known profiles: {", ".join(EXAMPLE_SCALE)}')
#: Under CI (the CI variable set, as CI sets it) every run tries the same examples, so that no
#: landing waits on a new draw; on a desk every run draws new ones, which is where new
#: failures show up.  Hypothesis's own ``ci`` profile derandomizes too; this says so here.
DERANDOMIZE = bool(os.environ.get('CI'))
for _name in EXAMPLE_SCALE:
    # No deadline: a large random lake may take seconds.  No example database, so that
    # nothing of hypothesis lands in the repository.  A failure prints the blob that replays it.
    settings.register_profile(_name, deadline=None, database=None, derandomize=DERANDOMIZE,
                              print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(HYPOTHESIS_PROFILE)


def example_count(ci_examples):
    """Return how many examples a test with ``ci_examples`` in the ``ci`` profile runs now."""
    return max(1, round(ci_examples * EXAMPLE_SCALE[HYPOTHESIS_PROFILE]))


def pytest_collection_modifyitems(items):
    """Mark every test that starts a ROS graph ``ros``, so that ``make check`` leaves it out."""
    for item in items:
        if 'graph' in getattr(item, 'fixturenames', ()):
            item.add_marker(pytest.mark.ros)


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
#: When the session started, for the wall time printed at its end.
_STARTED = pytest.StashKey[float]()


def record_reliability(input_class, cases, expected):
    """Count ``cases`` more cases of ``input_class`` that met ``expected``."""
    entry = RELIABILITY.setdefault(input_class, [0, expected])
    entry[0] += cases


def _merge_reliability(counts):
    for input_class, (cases, expected) in counts.items():
        record_reliability(input_class, cases, expected)


def pytest_sessionstart(session):
    session.config.stash[_STARTED] = time.monotonic()


def pytest_sessionfinish(session):
    """Send a pytest-xdist worker's reliability counts to the controller."""
    if hasattr(session.config, 'workeroutput'):
        session.config.workeroutput['reliability'] = dict(RELIABILITY)


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    """Add up the reliability counts of a pytest-xdist worker that finished."""
    _merge_reliability(getattr(node, 'workeroutput', {}).get('reliability', {}))


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if RELIABILITY and not hasattr(config, 'workeroutput'):
        verdict = 'all passed' if exitstatus == 0 else 'NOT all passed'
        terminalreporter.section(f'reliability table ({verdict})')
        terminalreporter.line('| input or fault | cases run | expected outcome |')
        terminalreporter.line('|---|---|---|')
        for input_class, (cases, expected) in sorted(RELIABILITY.items()):
            terminalreporter.line(f'| {input_class} | {cases} | {expected} |')
    workers = os.environ.get('PYTEST_XDIST_WORKER_COUNT') or getattr(
        config.option, 'numprocesses', None) or 1
    wall_s = time.monotonic() - config.stash[_STARTED]
    terminalreporter.section('suite time')
    terminalreporter.line(f'wall time {wall_s:.0f} s with {workers} worker process(es), '
                          f'hypothesis profile {HYPOTHESIS_PROFILE}'
                          + (', derandomized (CI)' if DERANDOMIZE else ', new examples'))
