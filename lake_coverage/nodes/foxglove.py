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

Foxglove's Parameters panel lists and sets every node's parameters, named ``/NODE.PARAMETER``
as foxglove_bridge names them: ``/boat.paused`` pauses the boat.  The node forwards each
request to that node's parameter services, as ``ros2 param`` does, and logs what it set and
what a node refused, with the node's reason.

With ``use_sim_time:=true`` (beside a boat with ``publish_clock``), as foxglove_bridge does, the
server has the protocol's time capability and broadcasts the time of ``/clock``: Foxglove plays
the live data on the simulation's clock, and every message is logged at that time.
"""

import re
import threading

from lake_coverage.errors import LakeCoverageError
from lake_coverage.live_view import DEFAULT_HOST, DEFAULT_PORT, LiveView
from lake_coverage.messages import message_class
from lake_coverage.nodes.common import describe, exit_with, LakeCoverageNode, run_node
from lake_coverage.nodes.common import StartupError
from rcl_interfaces.msg import IntegerRange, ParameterType
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from rosgraph_msgs.msg import Clock

#: How often the graph is searched for new topics and nodes, seconds.
DISCOVERY_PERIOD_S = 0.5
#: How long a Foxglove parameter request waits for one node's answer, seconds.
PARAMETER_ANSWER_S = 2.0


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


class GraphParameters:
    """
    The parameters of the graph's nodes, by Foxglove's names ``/NODE.PARAMETER``.

    The live view's ``parameters``: its two methods run on the server's thread and wait
    (at most ``PARAMETER_ANSWER_S`` a node) for the node's executor, spinning on its own
    thread, to bring the answers.  The service clients are made there too, by ``discover``.
    """

    def __init__(self, node):
        self.node = node
        self.clients = {}

    def discover(self):
        """Make a parameter client for each node that has appeared (on the node's thread)."""
        for name, namespace in self.node.get_node_names_and_namespaces():
            full_name = f'{namespace.rstrip("/")}/{name}'
            if not name.startswith('_') and full_name not in self.clients:
                self.clients[full_name] = AsyncParameterClient(self.node, full_name)
                self.node.get_logger().info(
                    f"forwarding {full_name}'s parameters, as {full_name}.NAME in Foxglove")

    def get_parameters(self, names):
        """Return ``(name, value)`` of the names that are set; of every parameter for none."""
        if not names:
            pairs = []
            for node_name, client in self._ready():
                listed = self._answer(node_name, client.list_parameters())
                if listed is not None:
                    pairs += self._values(node_name, client, sorted(listed.result.names))
            return pairs
        pairs = []
        for node_name, asked in self._by_node(names, 'get').items():
            pairs += self._values(node_name, self.clients[node_name], asked)
        return pairs

    def set_parameters(self, pairs):
        """Set ``(name, value)`` pairs; log each, and return every value asked after it."""
        values = dict(pairs)
        answered = []
        for node_name, asked in self._by_node([name for name, _ in pairs], 'set').items():
            client = self.clients[node_name]
            declared = dict(self._values(node_name, client, asked))
            parameters = []
            for name in asked:
                full_name = f'{node_name}.{name}'
                value = self._as_declared(values[full_name], declared.get(full_name))
                try:
                    parameters.append(Parameter(name, value=value))
                except TypeError:
                    self.node.get_logger().warning(
                        f'Foxglove asked to set {full_name} to {value!r}: not a ROS parameter '
                        'value')
            response = self._answer(node_name, client.set_parameters(parameters)) \
                if parameters else None
            for parameter, result in zip(parameters, response.results if response else []):
                full_name = f'{node_name}.{parameter.name}'
                if result.successful:
                    self.node.get_logger().info(
                        f'Foxglove set {full_name} to {parameter.value!r}')
                else:
                    self.node.get_logger().warning(
                        f'{node_name} refused Foxglove setting {parameter.name} to '
                        f'{parameter.value!r}: {result.reason or "no reason given"}')
            answered += self._values(node_name, client, asked)
        return answered

    @staticmethod
    def _as_declared(value, declared):
        """Return ``value`` as a float (or floats) where the parameter holds floats."""
        def whole(item):
            return isinstance(item, int) and not isinstance(item, bool)
        if isinstance(declared, float) and whole(value):
            return float(value)
        if isinstance(declared, list) and declared and isinstance(declared[0], float) and \
                isinstance(value, list) and all(whole(item) for item in value):
            return [float(item) for item in value]
        return value

    def _ready(self):
        # A copy in one step: ``discover`` may add a client meanwhile, on the node's thread.
        clients = dict(self.clients)
        return [(name, clients[name]) for name in sorted(clients)
                if clients[name].services_are_ready()]

    def _by_node(self, names, verb):
        """
        Group ``/NODE.PARAMETER`` names by node; log the ones no node here has.

        Each node's services are waited for once, however many of its names are asked.
        """
        asked = {}
        for full_name in names:
            node_name, dot, name = full_name.partition('.')
            asked.setdefault(node_name if dot else None, []).append((full_name, name))
        grouped = {}
        for node_name, pairs in asked.items():
            client = self.clients.get(node_name)
            if client is not None and client.wait_for_services(timeout_sec=PARAMETER_ANSWER_S):
                grouped[node_name] = [name for _, name in pairs]
                continue
            for full_name, _ in pairs:
                self.node.get_logger().warning(
                    f'Foxglove asked to {verb} {full_name!r}: no node '
                    f'{full_name.partition(".")[0]!r} answers parameter requests (a name is '
                    '/NODE.PARAMETER)')
        return grouped

    def _values(self, node_name, client, names):
        response = self._answer(node_name, client.get_parameters(names)) if names else None
        return [(f'{node_name}.{name}', parameter_value_to_python(value))
                for name, value in zip(names, response.values if response else [])
                if value.type != ParameterType.PARAMETER_NOT_SET]

    def _answer(self, node_name, future):
        """Wait for a request's answer; None, logged, when none comes in time."""
        answered = threading.Event()
        future.add_done_callback(lambda _: answered.set())
        if answered.wait(PARAMETER_ANSWER_S) and future.result() is not None:
            return future.result()
        self.node.get_logger().warning(
            f'{node_name} did not answer a parameter request within {PARAMETER_ANSWER_S:g} s')
        return None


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
        self.parameters = GraphParameters(self)
        # Under sim time (a boat with publish_clock), Foxglove's timeline is the /clock's.
        sim_time = self.get_parameter('use_sim_time').value
        try:
            self.view = LiveView(host, port, parameters=self.parameters, server_time=sim_time)
        except LakeCoverageError as error:
            raise StartupError(str(error)) from None
        if sim_time:
            self.create_subscription(
                Clock, '/clock', lambda message: self.view.broadcast_time(
                    Time.from_msg(message.clock).nanoseconds), qos_profile_sensor_data)
            self.get_logger().info('use_sim_time: the messages are stamped with, and Foxglove '
                                   'plays them on, the time of /clock')
        # Topics served, and topics that cannot be (each reported once).
        self.served = {}
        self.refused = set()
        self.get_logger().info(
            f'serving Foxglove on {self.view.url}: in Foxglove, Open connection, Foxglove '
            'WebSocket, this address; layout: config/lake_coverage.foxglove.json')
        self._discover()
        self.create_timer(DISCOVERY_PERIOD_S, self._discover)

    def _discover(self):
        self.parameters.discover()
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
