"""
``make demo``: the three nodes as a user runs them, on the packaged demo lake.

Starts ``ros2 run lake_coverage foxglove`` (the live view: its address is printed, to open in
Foxglove), ``map_server``, ``planner`` and, once the path is planned, ``boat`` (sped up so that it
sails the whole path in about 30 s, recording the run into out/demo_bag), shows the coverage
progress, prints the boat's summary, draws what the boat sailed and stops the nodes.  It runs on
a random ROS_DOMAIN_ID, printed first, so that other terminals can watch with the same id.

out/demo_bag is the demo's own output, like its pictures: a previous demo's is removed first.
FOXGLOVE_PORT sets the live view's port (8765 by default; 0: any free port), DEMO_ROS_DOMAIN_ID
the domain, DEMO_SAIL_SECONDS the wall-clock seconds the boat takes to sail the path (30 by
default; the tests take 5).  A machine too slow to step the kinematic boat that fast gets a
warning in out/demo_boat.log, and the sail takes longer.
"""

import math
import os
from pathlib import Path
import random
import re
import shutil
import signal
import subprocess
import sys
import time

from lake_coverage.messages import path_to_points
from lake_coverage.nodes.common import LATCHED_QOS
from lake_coverage.run_bags import sailed_picture
from nav_msgs.msg import OccupancyGrid, Path as PathMessage
import numpy as np
import rclpy
from rclpy.node import Node
from std_msgs.msg import Float32

REPOSITORY = Path(__file__).resolve().parents[1]
OUT = Path(os.environ.get('OUT', REPOSITORY / 'out'))
ROS2 = shutil.which('ros2') or str(Path(sys.executable).parent / 'ros2')
BOAT_SPEED_MPS = 1.5


def sail_seconds():
    """Return DEMO_SAIL_SECONDS (30 when unset), or exit with what was wrong with it."""
    text = os.environ.get('DEMO_SAIL_SECONDS') or '30'
    try:
        seconds = float(text)
    except ValueError:
        seconds = math.nan
    if not 0.0 < seconds < math.inf:
        raise SystemExit(f'demo: DEMO_SAIL_SECONDS is {text!r}; it must be a positive number '
                         'of seconds')
    return seconds


def start(executable, log_name, *ros_arguments):
    """Start one node with ros2 run, its output in out/LOG_NAME."""
    log = open(OUT / log_name, 'w')
    arguments = [ROS2, 'run', 'lake_coverage', executable]
    if ros_arguments:
        arguments += ['--ros-args', *ros_arguments]
    print(f'$ {" ".join(arguments[1:])}   (log: {OUT / log_name})')
    return subprocess.Popen(arguments, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL)


def last_log_match(log_name, pattern):
    """Return the last match of ``pattern`` in out/LOG_NAME, or None."""
    found = re.findall(pattern, (OUT / log_name).read_text())
    return found[-1] if found else None


def wait_for(node, condition, timeout, what):
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise SystemExit(f'demo: no {what} within {timeout:.0f} s; see the logs in {OUT}')
        rclpy.spin_once(node, timeout_sec=0.1)


def main():
    """Run the demo; exit status 0 when the boat covered the lake and every node stopped."""
    sail_s = sail_seconds()
    OUT.mkdir(parents=True, exist_ok=True)
    # A domain of its own, so that other ROS graphs on the machine neither hear nor disturb it;
    # DEMO_ROS_DOMAIN_ID chooses it (the tests give it one of theirs).
    domain = int(os.environ.get('DEMO_ROS_DOMAIN_ID') or random.SystemRandom().randint(1, 100))
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    print(f'ROS_DOMAIN_ID={domain} (export it in another terminal to watch the topics)')
    bag = OUT / 'demo_bag'
    if bag.exists():
        shutil.rmtree(bag)
        print(f"removed the previous demo's {bag}")
    latest = {}
    rclpy.init()
    node = Node('_lake_coverage_demo')
    for topic, kind, qos in [('/map', OccupancyGrid, LATCHED_QOS),
                             ('/coverage_grid', OccupancyGrid, LATCHED_QOS),
                             ('/coverage_path', PathMessage, LATCHED_QOS),
                             ('/coverage/visit_counts', OccupancyGrid, LATCHED_QOS),
                             ('/coverage/progress', Float32, 10),
                             ('/coverage/repetition_rate', Float32, 10)]:
        node.create_subscription(kind, topic, lambda m, t=topic: latest.__setitem__(t, m), qos)
    processes = {'foxglove': start('foxglove', 'demo_foxglove.log', '-p',
                                   f'port:={os.environ.get("FOXGLOVE_PORT", "8765")}')}
    try:
        serving = r'serving Foxglove on (ws://[^:]+:\d+)'
        wait_for(node, lambda: last_log_match('demo_foxglove.log', serving) or
                 processes['foxglove'].poll() is not None, 60, 'live view')
        url = last_log_match('demo_foxglove.log', serving)
        if url is None:
            raise SystemExit('demo: the live view did not start: '
                             f'{last_log_match("demo_foxglove.log", r"ERROR.*")} (set '
                             'FOXGLOVE_PORT to another port, or 0 for any free one)')
        print(f'live view: open {url} in Foxglove (Open connection, Foxglove WebSocket), '
              'with the layout config/lake_coverage.foxglove.json')
        processes['map_server'] = start('map_server', 'demo_map_server.log')
        processes['planner'] = start('planner', 'demo_planner.log')
        wait_for(node, lambda: '/coverage_path' in latest and '/map' in latest, 180, 'path')
        path = latest['/coverage_path']
        planned = (OUT / 'demo_planner.log').read_text()
        print('planner: ' + re.findall(r'planned .*', planned)[-1])
        # The boat's time is the planner's estimate under the boat model, which the kinematic
        # boat sails within a few per cent of; the path's length at cruise speed without one.
        estimate = re.findall(r'sailed path: estimated time ([\d,]+\.\d) s', planned)
        if estimate:
            boat_s = float(estimate[-1].replace(',', ''))
        else:
            points = path_to_points(path)
            boat_s = float(np.hypot(*np.diff(points, axis=0).T).sum()) / BOAT_SPEED_MPS
        time_scale = max(1.0, boat_s / sail_s)
        processes['boat'] = start('boat', 'demo_boat.log', '-p', f'speed_mps:={BOAT_SPEED_MPS}',
                                  '-p', f'time_scale:={time_scale:.1f}',
                                  '-p', f'record_path:={bag}')
        began = time.monotonic()
        next_report = began
        done = False
        while not done:
            rclpy.spin_once(node, timeout_sec=0.1)
            progress = latest.get('/coverage/progress')
            # Done when the boat says so: the kinematic boat's footprint may leave a cell of a
            # shore corner, so its progress need not reach 1.0.
            done = progress is not None and 'path done' in (OUT / 'demo_boat.log').read_text()
            if time.monotonic() >= next_report or done:
                next_report += 1.0
                value = progress.data if progress else 0.0
                rate = latest.get('/coverage/repetition_rate')
                bar = '#' * int(value * 40)
                print(f'  [{bar:<40}] {value:6.1%} covered, repetition '
                      f'{(rate.data if rate else 0.0):5.1%}, {time.monotonic() - began:4.1f} s',
                      flush=True)
            # The sail takes sail_s of wall clock at the time scale chosen; the rest is slack
            # for a loaded machine.
            if time.monotonic() - began > sail_s + 100.0:
                raise SystemExit(f'demo: the boat did not finish within {sail_s + 100.0:.0f} s')
        print('boat: ' + re.findall(r'path done: .*', (OUT / 'demo_boat.log').read_text())[-1])
        # The boat publishes its final visit counts before it logs "path done", but the grid
        # may still be on its way when the small progress message has come: once a picture
        # showed unvisited water under "coverage 100.0%". A subscription made now is sent the
        # latched last counts, which are the final ones.
        final_counts = []
        node.create_subscription(OccupancyGrid, '/coverage/visit_counts', final_counts.append,
                                 LATCHED_QOS)
        wait_for(node, lambda: final_counts, 10, 'visit counts')
        latest['/coverage/visit_counts'] = final_counts[-1]
        picture = OUT / 'demo_lake_sailed.png'
        rate = latest['/coverage/repetition_rate'].data
        sailed_picture(latest, picture)
        print(f'wrote {picture}')
    finally:
        codes = {}
        for name, process in processes.items():
            process.send_signal(signal.SIGINT)
        for name, process in processes.items():
            try:
                codes[name] = process.wait(20)
            except subprocess.TimeoutExpired:
                # Its log then shows where each of its threads waits (nodes.common.run_node).
                process.send_signal(signal.SIGUSR1)
                time.sleep(1.0)
                process.kill()
                codes[name] = 'killed'
        print('stopped: ' + ', '.join(f'{name} exit {code}' for name, code in codes.items()))
        recorded = last_log_match('demo_boat.log', r'recorded \d+ messages on \d+ topics to \S+')
        if recorded:
            print(f'boat: {recorded}; redraw it with: lake-coverage replay {bag} --png '
                  f'{OUT / "demo_replay.png"}')
        node.destroy_node()
        rclpy.try_shutdown()
    return 0 if all(code == 0 for code in codes.values()) and math.isfinite(rate) else 1


if __name__ == '__main__':
    sys.exit(main())
