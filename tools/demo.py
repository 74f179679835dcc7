"""
``make demo``: the three nodes as a user runs them, on the packaged demo lake.

Starts ``ros2 run lake_coverage map_server``, ``planner`` and, once the path is planned,
``boat`` (sped up so that it sails the whole path in about 20 s), shows the coverage progress,
prints the boat's summary, draws what the boat sailed and stops the three nodes.  It runs on a
random ROS_DOMAIN_ID, printed first, so that other terminals can watch with the same id.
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

from lake_coverage.geometry import points_to_cells
from lake_coverage.messages import occupancy_grid_to_lake_map, path_to_points
from lake_coverage.nodes.common import LATCHED_QOS
from lake_coverage.render import draw_route
from nav_msgs.msg import OccupancyGrid, Path as PathMessage
import numpy as np
import rclpy
from rclpy.node import Node
from std_msgs.msg import Float32

REPOSITORY = Path(__file__).resolve().parents[1]
OUT = Path(os.environ.get('OUT', REPOSITORY / 'out'))
ROS2 = shutil.which('ros2') or str(Path(sys.executable).parent / 'ros2')
BOAT_SPEED_MPS = 1.5
SAIL_SECONDS = 20.0


def start(executable, log_name, *ros_arguments):
    """Start one node with ros2 run, its output in out/LOG_NAME."""
    log = open(OUT / log_name, 'w')
    arguments = [ROS2, 'run', 'lake_coverage', executable]
    if ros_arguments:
        arguments += ['--ros-args', *ros_arguments]
    print(f'$ {" ".join(arguments[1:])}   (log: {OUT / log_name})')
    return subprocess.Popen(arguments, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL)


def wait_for(node, condition, timeout, what):
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise SystemExit(f'demo: no {what} within {timeout:.0f} s; see the logs in {OUT}')
        rclpy.spin_once(node, timeout_sec=0.1)


def main():
    """Run the demo; exit status 0 when the boat covered the lake and every node stopped."""
    OUT.mkdir(parents=True, exist_ok=True)
    domain = random.SystemRandom().randint(1, 100)
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    print(f'ROS_DOMAIN_ID={domain} (export it in another terminal to watch the topics)')
    latest = {}
    rclpy.init()
    node = Node('_lake_coverage_demo')
    for topic, kind, qos in [('/map', OccupancyGrid, LATCHED_QOS),
                             ('/coverage_path', PathMessage, LATCHED_QOS),
                             ('/coverage/visit_counts', OccupancyGrid, LATCHED_QOS),
                             ('/coverage/progress', Float32, 10),
                             ('/coverage/repetition_rate', Float32, 10)]:
        node.create_subscription(kind, topic, lambda m, t=topic: latest.__setitem__(t, m), qos)
    processes = {'map_server': start('map_server', 'demo_map_server.log'),
                 'planner': start('planner', 'demo_planner.log')}
    try:
        wait_for(node, lambda: '/coverage_path' in latest and '/map' in latest, 180, 'path')
        path, lake_map = latest['/coverage_path'], occupancy_grid_to_lake_map(latest['/map'])
        planned = (OUT / 'demo_planner.log').read_text()
        print('planner: ' + re.findall(r'planned .*', planned)[-1])
        points = path_to_points(path)
        length = float(np.hypot(*np.diff(points, axis=0).T).sum())
        time_scale = max(1.0, length / (BOAT_SPEED_MPS * SAIL_SECONDS))
        processes['boat'] = start('boat', 'demo_boat.log', '-p', f'speed_mps:={BOAT_SPEED_MPS}',
                                  '-p', f'time_scale:={time_scale:.1f}')
        began = time.monotonic()
        next_report = began
        done = False
        while not done:
            rclpy.spin_once(node, timeout_sec=0.1)
            progress = latest.get('/coverage/progress')
            done = progress is not None and progress.data >= 1.0 and \
                'path done' in (OUT / 'demo_boat.log').read_text()
            if time.monotonic() >= next_report or done:
                next_report += 1.0
                value = progress.data if progress else 0.0
                rate = latest.get('/coverage/repetition_rate')
                bar = '#' * int(value * 40)
                print(f'  [{bar:<40}] {value:6.1%} covered, repetition '
                      f'{(rate.data if rate else 0.0):5.1%}, {time.monotonic() - began:4.1f} s',
                      flush=True)
            if time.monotonic() - began > 120:
                raise SystemExit('demo: the boat did not finish within 120 s')
        print('boat: ' + re.findall(r'path done: .*', (OUT / 'demo_boat.log').read_text())[-1])
        wait_for(node, lambda: '/coverage/visit_counts' in latest, 10, 'visit counts')
        counts = np.frombuffer(latest['/coverage/visit_counts'].data, dtype=np.int8).reshape(
            lake_map.height, lake_map.width).clip(min=0)
        picture = OUT / 'demo_lake_sailed.png'
        rate = latest['/coverage/repetition_rate'].data
        draw_route(lake_map, points_to_cells(points, lake_map), picture,
                   f'what the boat sailed on the demo lake: coverage '
                   f'{latest["/coverage/progress"].data:.1%}, repetition {rate:.1%}\n'
                   f'{length:.0f} m, {len(path.poses)} poses', counts=counts)
        print(f'wrote {picture}')
    finally:
        codes = {}
        for name, process in processes.items():
            process.send_signal(signal.SIGINT)
        for name, process in processes.items():
            try:
                codes[name] = process.wait(20)
            except subprocess.TimeoutExpired:
                process.kill()
                codes[name] = 'killed'
        print('stopped: ' + ', '.join(f'{name} exit {code}' for name, code in codes.items()))
        node.destroy_node()
        rclpy.try_shutdown()
    return 0 if all(code == 0 for code in codes.values()) and math.isfinite(rate) else 1


if __name__ == '__main__':
    sys.exit(main())
