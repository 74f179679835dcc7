"""
Start real node processes with ``ros2 run`` and talk to them from an rclpy context.

Each RosGraph takes a ROS_DOMAIN_ID of its own and keeps discovery on localhost, so parallel test
runs never hear each other: pytest-xdist workers share the domains 1 to 100 out in disjoint
ranges, and the graphs of one worker take the ids of its range in turn, from a random one on.
A graph holds a lock on its id (``claim_domain_id``) until it closes, so that two test sessions
on one machine, whose workers have the same ranges, never use one domain at once.
"""

import fcntl
import itertools
import os
from pathlib import Path
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

ROS2 = shutil.which('ros2') or str(Path(sys.executable).parent / 'ros2')
#: The domain ids the test graphs use: all below 101, which Fast DDS maps to distinct ports.
DOMAIN_IDS = range(1, 101)
#: A service request unanswered for this many seconds is sent again (``RosGraph._call``).
RESEND_AFTER_S = 5.0


def own_domain_ids():
    """Return the range of ROS_DOMAIN_IDs of this pytest-xdist worker (all for no worker)."""
    workers = int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1'))
    worker = int(os.environ.get('PYTEST_XDIST_WORKER', 'gw0').removeprefix('gw'))
    size = max(1, len(DOMAIN_IDS) // workers)
    first = worker * size % len(DOMAIN_IDS)
    return DOMAIN_IDS[first:first + size]


def _domain_ids():
    """Yield this process's ROS_DOMAIN_IDs, one per RosGraph, from its worker's own range."""
    own = own_domain_ids()
    offset = random.SystemRandom().randrange(len(own))
    for turn in itertools.count():
        yield own[(offset + turn) % len(own)]


_NEXT_DOMAIN_ID = _domain_ids()


def next_domain_id():
    """Return the next ROS_DOMAIN_ID of this test process's own range."""
    return next(_NEXT_DOMAIN_ID)


def domain_lock_path(domain_id):
    """Return the file whose lock says a test graph on this machine uses ``domain_id``."""
    return Path(tempfile.gettempdir()) / f'lake_coverage_ros_domain_{domain_id}.lock'


def try_lock_domain_id(domain_id):
    """Return the open lock file of ``domain_id`` if no other graph holds it, else None."""
    lock = open(domain_lock_path(domain_id), 'w')
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        lock.close()
        return None
    return lock


def claim_domain_id():
    """
    Return (domain id, its open lock file): the next id of this process's range not in use.

    Closing the file releases the id; so does the process's end, however it ends.
    """
    for _ in own_domain_ids():
        domain_id = next_domain_id()
        lock = try_lock_domain_id(domain_id)
        if lock is not None:
            return domain_id, lock
    raise RuntimeError(f'every ROS_DOMAIN_ID of this test process is in use by other test '
                       f'graphs on this machine (locks {domain_lock_path("N")})')


class NodeProcess:
    """One ``ros2 run lake_coverage EXE`` process with its output in a file."""

    def __init__(self, arguments, environment):
        self.arguments = arguments
        self.output = tempfile.NamedTemporaryFile(prefix='node_', suffix='.log', delete=False)
        self.process = subprocess.Popen(arguments, stdout=self.output, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, env=environment)

    def log(self):
        return Path(self.output.name).read_text(errors='replace')

    def wait_for_log(self, pattern, timeout=60.0, count=1):
        """Wait until ``pattern`` (a regex) occurs ``count`` times in the output; return it."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            found = re.findall(pattern, self.log())
            if len(found) >= count:
                return found[count - 1]
            if self.process.poll() is not None:
                break
            time.sleep(0.1)
        raise AssertionError(f'{pattern!r} x{count} not seen in {self.arguments[3]} output '
                             f'(exit {self.process.poll()}):\n{self.log()}')

    def alive(self):
        return self.process.poll() is None

    def stop(self, signal_number=signal.SIGINT, timeout=20.0):
        """
        Send ``signal_number`` and return the exit code.

        A code other than 0 puts the end of the process's output on stderr, which pytest shows
        with a failed test: an ``assert ....stop() == 0`` says only the code.
        """
        running = self.process.poll() is None
        if running:
            self.process.send_signal(signal_number)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.process.returncode != 0:
            sys.stderr.write(f'{self.arguments[3]} exited {self.process.returncode} '
                             f'({"after the signal" if running else "before the signal"}); '
                             f'its output ends:\n{self.log()[-4000:]}\n')
        return self.process.returncode


class RosGraph:
    """A private ROS domain: node processes plus a test node to publish and listen."""

    def __init__(self):
        self.domain_id, self._domain_lock = claim_domain_id()
        self.environment = dict(os.environ, ROS_DOMAIN_ID=str(self.domain_id),
                                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                                RCUTILS_LOGGING_BUFFERED_STREAM='0', PYTHONUNBUFFERED='1')
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.node = Node('_test_harness', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.processes = []

    def start(self, executable, *ros_arguments, package='lake_coverage'):
        arguments = [ROS2, 'run', package, executable]
        if ros_arguments:
            arguments += ['--ros-args', *ros_arguments]
        process = NodeProcess(arguments, self.environment)
        self.processes.append(process)
        return process

    def spin_until(self, condition, timeout=30.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.05)
        return condition()

    def receive(self, message_type, topic, qos, condition=lambda message: True, timeout=60.0):
        """Subscribe (late) to ``topic`` and return the first message meeting ``condition``."""
        received = []
        subscription = self.node.create_subscription(
            message_type, topic, lambda message: received.append(message), qos)
        try:
            found = self.spin_until(lambda: any(condition(m) for m in received), timeout)
            assert found, f'no matching message on {topic} within {timeout} s'
            return next(m for m in received if condition(m))
        finally:
            self.node.destroy_subscription(subscription)

    def set_parameters(self, node_name, parameters, timeout=30.0):
        """Call ``/node_name/set_parameters``; return the list of SetParametersResult."""
        from rcl_interfaces.srv import SetParameters
        request = SetParameters.Request(
            parameters=[parameter.to_parameter_msg() for parameter in parameters])
        return self._call(SetParameters, f'/{node_name}/set_parameters', request,
                          timeout).results

    def get_parameters(self, node_name, names, timeout=30.0):
        """Call ``/node_name/get_parameters``; return the values in the order of ``names``."""
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import parameter_value_to_python
        response = self._call(GetParameters, f'/{node_name}/get_parameters',
                              GetParameters.Request(names=list(names)), timeout)
        return [parameter_value_to_python(value) for value in response.values]

    def _call(self, service_type, name, request, timeout):
        """
        Call the service ``name`` and return its response, within ``timeout`` seconds in all.

        On Fast DDS a client can see a service ready before the service has matched the
        client's reply reader, and the reply to a request sent then is lost (a set_parameters
        right after a node started went unanswered for 30 s, once in a full run).  A request
        unanswered after ``RESEND_AFTER_S`` is sent again.  A repeated set_parameters sets the
        same values again: the node answers it as it did the first, and a planner may plan
        twice.
        """
        client = self.node.create_client(service_type, name)
        try:
            assert self.spin_until(lambda: client.service_is_ready(), timeout), \
                f'{name} not available'
            deadline = time.monotonic() + timeout
            while True:
                future = client.call_async(request)
                wait = max(0.0, min(RESEND_AFTER_S, deadline - time.monotonic()))
                if self.spin_until(future.done, wait):
                    return future.result()
                client.remove_pending_request(future)
                assert time.monotonic() < deadline, f'{name} did not answer'
        finally:
            self.node.destroy_client(client)

    def close(self):
        codes = [process.stop() for process in self.processes]
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._domain_lock.close()
        return codes
