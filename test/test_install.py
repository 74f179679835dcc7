"""A colcon build of the repository, and ``ros2 run`` from that install, as a ROS user does."""

import os
from pathlib import Path
import signal
import subprocess
import sys

from conftest import REPOSITORY
import pytest
from ros_harness import NodeProcess, ROS2, RosGraph

pytestmark = pytest.mark.ros

COLCON = Path(sys.executable).parent / 'colcon'
EXECUTABLES = ('boat', 'foxglove', 'lake-coverage', 'map_server', 'planner')


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    folder = tmp_path_factory.mktemp('colcon')
    result = subprocess.run(
        [str(COLCON), 'build', '--base-paths', str(REPOSITORY), '--build-base', 'build',
         '--install-base', 'install'], cwd=folder, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return folder


def sourced_environment(workspace, base):
    """Return the environment after ``. install/setup.sh``, as a user's shell has it."""
    result = subprocess.run(['sh', '-c', '. install/setup.sh && env -0'], cwd=workspace,
                            capture_output=True, env=base, timeout=60, check=True)
    pairs = (entry.split('=', 1) for entry in result.stdout.decode().split('\0') if '=' in entry)
    return dict(pairs)


def test_colcon_installs_the_standard_layout(workspace):
    install = workspace / 'install' / 'lake_coverage'
    for name in EXECUTABLES:
        path = install / 'lib' / 'lake_coverage' / name
        assert path.is_file() and os.access(path, os.X_OK), path
    assert (install / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / 'lake_coverage').is_file()
    assert (install / 'share' / 'lake_coverage' / 'package.xml').is_file()
    for name in ('demo_lake.yaml', 'demo_lake.pgm', 'paper_lake.yaml', 'paper_lake.pgm'):
        assert (install / 'share' / 'lake_coverage' / 'config' / 'maps' / name).is_file()
    # The ros2 stand-in is never part of a colcon install.
    assert not any(path.name == 'ros2' for path in (workspace / 'install').rglob('*'))
    assert not (workspace / 'install' / 'ros2_compat').exists()


def test_ros2_run_starts_the_installed_node(workspace):
    graph = RosGraph()
    try:
        environment = sourced_environment(workspace, graph.environment)
        prefixes = environment['AMENT_PREFIX_PATH'].split(os.pathsep)
        assert str(workspace / 'install' / 'lake_coverage') in prefixes
        listing = subprocess.run([ROS2, 'pkg', 'executables', 'lake_coverage'],
                                 capture_output=True, text=True, env=environment, timeout=60)
        assert listing.stdout.splitlines() == [f'lake_coverage {name}' for name in EXECUTABLES]
        planner = NodeProcess([ROS2, 'run', 'lake_coverage', 'planner'], environment)
        planner.wait_for_log(r'waiting for a map on /map')
        command_line = Path(f'/proc/{planner.process.pid}/cmdline').read_bytes().split(b'\0')
        installed = str(workspace / 'install' / 'lake_coverage' / 'lib' / 'lake_coverage')
        assert any(part.decode().startswith(installed) for part in command_line), command_line
        assert planner.stop(signal.SIGINT) == 0
        assert 'Traceback' not in planner.log()
    finally:
        graph.close()
