"""
foxglove: the package's topics, live in Foxglove, without RViz.

It serves every topic of the ROS graph that matches ``topics`` (all of them by default) with the
Foxglove WebSocket protocol (``lake_coverage.live_view``), on ``host:port`` (127.0.0.1:8765):
``/map``, ``/coverage_grid``, ``/coverage_path``, the boat's pose, odometry, visit counts,
progress and repetition rate, and any topic that appears later.  It looks for new topics every
``DISCOVERY_PERIOD_S`` and subscribes to each with its publishers' QoS: transient local topics
stay latched for Foxglove windows opened later.  Messages go through as the CDR bytes received,
never decoded.  Open ``ws://HOST:PORT`` in Foxglove ("Open connection", "Foxglove WebSocket")
with the layout ``config/lake_coverage.foxglove.json``.
"""

import re

from lake_coverage.errors import LakeCoverageError
from lake_coverage.live_view import DEFAULT_HOST, DEFAULT_PORT, LiveView
from lake_coverage.messages import message_class
from lake_coverage.nodes.common import describe, exit_with, LakeCoverageNode, run_node
from lake_coverage.nodes.common import StartupError
from rcl_interfaces.msg import IntegerRange, ParameterType
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: How often the graph is searched for new topics, seconds.
DISCOVERY_PERIOD_S = 0.5


def subscription_qos(publishers):
    """
    Return the QoS that hears every publisher of a topic, and whether the topic is latched.

    Reliable when every publisher is reliable, else best effort (a reliable subscriber does not
    match a best-effort publisher).  Transient local, keeping one message per publisher, when a
    publisher is: then it is latched.
    """
    reliable = all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers)
    latched = any(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                  for p in publishers)
    qos = QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=max(1, len(publishers)) if latched else 10,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
    return qos, latched


class FoxgloveView(LakeCoverageNode):
    """Serve the graph's topics to Foxglove over its WebSocket protocol."""

    NODE_NAME = 'foxglove'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        self.declare_parameter('host', DEFAULT_HOST, describe(
            'address to serve on: 127.0.0.1 for this machine only, 0.0.0.0 for every network; '
            'read at start-up', read_only=True))
        self.declare_parameter('port', DEFAULT_PORT, describe(
            'TCP port to serve on; 0: any free port (the log says which); read at start-up',
            read_only=True, integer_range=[IntegerRange(from_value=0, to_value=65535, step=1)]))
        self.declare_parameter('topics', ['.*'], describe(
            'regular expressions: a topic is served when one matches its whole name; read at '
            'start-up', read_only=True, type=ParameterType.PARAMETER_STRING_ARRAY))
        try:
            self.patterns = [re.compile(p) for p in self.get_parameter('topics').value]
        except re.error as error:
            raise StartupError(f'topics: bad regular expression {error.pattern!r}: {error}')
        host, port = self.get_parameter('host').value, self.get_parameter('port').value
        try:
            self.view = LiveView(host, port)
        except LakeCoverageError as error:
            raise StartupError(str(error)) from None
        # Topics served, and topics that cannot be (each reported once).
        self.served = {}
        self.refused = set()
        self.get_logger().info(
            f'serving Foxglove on {self.view.url}: in Foxglove, Open connection, Foxglove '
            'WebSocket, this address; layout: config/lake_coverage.foxglove.json')
        self._discover()
        self.create_timer(DISCOVERY_PERIOD_S, self._discover)

    def _discover(self):
        for topic, types in self.get_topic_names_and_types():
            if topic in self.served or topic in self.refused:
                continue
            if not any(pattern.fullmatch(topic) for pattern in self.patterns):
                self.refused.add(topic)
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            self._serve(topic, types, publishers)

    def _serve(self, topic, types, publishers):
        type_name = types[0]
        if len(types) > 1:
            self.get_logger().warning(f'{topic} has {len(types)} types ({", ".join(types)}); '
                                      f'serving {type_name}')
        try:
            kind = message_class(type_name)
        except ValueError as error:
            self.refused.add(topic)
            self.get_logger().warning(f'not serving {topic}: {error}')
            return
        qos, latched = subscription_qos(publishers)
        if not self.view.advertise(topic, type_name, latched):
            self.refused.add(topic)
            self.get_logger().warning(f'not serving {topic}: no definition of {type_name}')
            return
        self.served[topic] = self.create_subscription(
            kind, topic, lambda data, t=topic: self.view.log(
                t, data, self.get_clock().now().nanoseconds), qos, raw=True)
        self.get_logger().info(f'serving {topic} ({type_name}{", latched" if latched else ""})')

    def destroy_node(self):
        """Stop the server, then destroy the node."""
        self.view.stop()
        super().destroy_node()


def main(args=None):
    """Run the foxglove node."""
    exit_with(run_node(FoxgloveView, args))


if __name__ == '__main__':
    main()
