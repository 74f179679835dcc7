"""
Ctrl-C a node while it takes messages as fast as they come, many times; count its exit codes.

Each run starts a node (the planner by default) on a domain of its own, floods it with
``geometry_msgs/PoseStamped`` on ``/boat/pose`` (which the planner takes) for 2 to 3 s, sends
SIGINT and waits for it to end.  Every node should end with exit status 0
(``nodes.common.run_node``).  A signal that lands while rclpy converts a message used to come
out as a RuntimeError and exit 1 (``common.spin_until_stopped`` says how); this is the test
of that, too slow and too random for the suite.  It prints the end of the output of each run
that did not exit 0, then the count.

    .venv/bin/python tools/signal_stress.py [--runs 50] [--node planner]
"""

import argparse
import os
import random
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import PoseStamped
import rclpy


def main():
    """Run the node ``--runs`` times, Ctrl-C each, and print how many exited 0."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--runs', type=int, default=50, help='runs (default 50)')
    parser.add_argument('--node', default='planner',
                        help="the node's executable in this environment (default planner)")
    arguments = parser.parse_args()
    executable = os.path.join(sys.prefix, 'bin', arguments.node)
    if arguments.runs < 1:
        parser.error(f'--runs must be at least 1, got {arguments.runs}')
    if not os.path.isfile(executable):
        parser.error(f'no node executable {executable}; run it from the venv that has it')
    # A domain of its own, on this machine only, for the node and the flood alike.
    os.environ.update(ROS_DOMAIN_ID=str(random.randint(150, 229)),
                      ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    rclpy.init()
    flood = rclpy.create_node('signal_stress')
    publisher = flood.create_publisher(PoseStamped, 'boat/pose', 10)
    message = PoseStamped()
    codes = []
    for _ in range(arguments.runs):
        node = subprocess.Popen([executable], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
        until = time.monotonic() + 2.0 + random.random()
        while time.monotonic() < until:
            publisher.publish(message)
        node.send_signal(signal.SIGINT)
        output, _ = node.communicate(timeout=60)
        codes.append(node.returncode)
        if node.returncode != 0:
            print(f'exit {node.returncode}; its output ends:\n{output[-600:]}', flush=True)
    flood.destroy_node()
    rclpy.try_shutdown()
    print(f'{codes.count(0)} of {len(codes)} runs of {arguments.node} exited 0 on SIGINT')


if __name__ == '__main__':
    main()
