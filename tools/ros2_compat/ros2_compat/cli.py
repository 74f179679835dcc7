"""
The ``ros2`` command: a ros2cli-compatible subset for installs without ros2cli.

``ros2 run``, ``ros2 pkg executables``, ``ros2 topic list|echo|hz``, ``ros2 node list`` and
``ros2 param set|get|list|describe|dump|load``, with ros2cli's arguments and output formats.
Graph commands run a hidden node (its name starts with an underscore, so ``ros2 node list``
does not show it) without a daemon.
"""

import argparse
import importlib
import math
import os
import sys
import time

from ros2_compat.formatting import message_to_yaml
from ros2_compat.packages import default_prefix, executables

HIDDEN_NODE = '_ros2cli_compat_{pid}'
#: How long list commands listen before answering: one discovery announcement period.
DISCOVERY_SECONDS = 3.0


def _ensure_ament_prefix_path():
    # ROS 2 wheels keep their share/ in the environment's prefix; nodes look there for it.
    if not os.environ.get('AMENT_PREFIX_PATH'):
        os.environ['AMENT_PREFIX_PATH'] = default_prefix()


def command_run(arguments):
    """Replace this process with the executable, so signals and exit code are the child's."""
    found = executables(arguments.package)
    if found is None:
        print(f"Package '{arguments.package}' not found", file=sys.stderr)
        return 1
    if arguments.executable not in found:
        print('No executable found', file=sys.stderr)
        return 1
    path = str(found[arguments.executable])
    sys.stdout.flush()
    try:
        os.execv(path, [path, *arguments.argv])
    except OSError as error:
        print(f'cannot run {path}: {error.strerror}', file=sys.stderr)
        return 126


def command_pkg_executables(arguments):
    """Print ``PACKAGE EXECUTABLE`` per executable, as ros2 pkg executables does."""
    found = executables(arguments.package)
    if found is None:
        print(f"Package '{arguments.package}' not found", file=sys.stderr)
        return 1
    for name in sorted(found):
        print(f'{arguments.package} {name}')
    return 0


class _Graph:
    """A hidden rclpy node for graph queries and subscriptions."""

    def __init__(self):
        import rclpy
        from rclpy.node import Node
        self.rclpy = rclpy
        rclpy.init()
        self.node = Node(HIDDEN_NODE.format(pid=os.getpid()), start_parameter_services=False,
                         enable_rosout=False)

    def spin_for(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.rclpy.spin_once(self.node, timeout_sec=min(0.05, seconds))

    def settle(self, minimum_seconds, query, quiet_seconds=1.0, maximum_seconds=10.0):
        """
        Spin at least ``minimum_seconds``, then until ``query()`` stops changing.

        Without a daemon, discovery is all there is: a participant can take one Fast DDS
        announcement period (about 3 s) to show up, hence the 3 s default minimum, and an empty
        answer (only this hidden node) is never taken as settled before the maximum.
        """
        began = time.monotonic()
        self.spin_for(minimum_seconds)
        answer, changed = query(), time.monotonic()
        while time.monotonic() - began < maximum_seconds and (
                time.monotonic() - changed < quiet_seconds or not self._others(answer)):
            self.spin_for(0.1)
            latest = query()
            if latest != answer:
                answer, changed = latest, time.monotonic()
        return answer

    def _others(self, answer):
        own = self.node.get_name()
        return any(entry[0] != own and entry[0] not in ('/rosout', '/parameter_events')
                   for entry in answer)

    def close(self):
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def _with_graph(function):
    def run(arguments, *given):
        graph = _Graph()
        from rclpy.executors import ExternalShutdownException
        try:
            return function(graph, arguments, *given)
        except (KeyboardInterrupt, ExternalShutdownException):
            return 0
        except UnknownMessageType as error:
            print(error, file=sys.stderr)
            return 1
        finally:
            graph.close()
    return run


@_with_graph
def command_topic_list(graph, arguments):
    """Print the topics of the graph (with ``-t``, their types)."""
    topics = graph.settle(arguments.spin_time, graph.node.get_topic_names_and_types)
    for name, types in sorted(topics):
        print(f'{name} [{", ".join(types)}]' if arguments.show_types else name)
    return 0


def _node_names(graph, spin_time):
    """Return the fully qualified names of the graph's visible nodes, sorted."""
    nodes = graph.settle(spin_time, graph.node.get_node_names_and_namespaces)
    return sorted({namespace.rstrip('/') + '/' + name for name, namespace in nodes
                   if not name.startswith('_')})


@_with_graph
def command_node_list(graph, arguments):
    """Print the fully qualified names of the graph's visible nodes."""
    for name in _node_names(graph, arguments.spin_time):
        print(name)
    return 0


class UnknownMessageType(Exception):
    """A message type name that does not import; ros2cli calls it invalid, and so do we."""


def _message_class(type_name):
    try:
        package, kind, name = type_name.split('/')
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ValueError, ImportError, AttributeError):
        raise UnknownMessageType(f"The message type '{type_name}' is invalid") from None


def _topic_type(graph, topic, given_type):
    if given_type:
        return _message_class(given_type)
    warned = False
    patience = time.monotonic() + 2.0
    while True:
        for name, types in graph.node.get_topic_names_and_types():
            if name == topic and types:
                return _message_class(types[0])
        if not warned and time.monotonic() > patience:
            print(f'WARNING: topic [{topic}] does not appear to be published yet',
                  file=sys.stderr)
            warned = True
        graph.spin_for(0.2)


def _subscription_qos(graph, topic, arguments):
    """Choose the QoS as ros2cli does: match every publisher unless told otherwise."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    publishers = graph.node.get_publishers_info_by_topic(topic)
    reliability, durability = ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE
    if publishers:
        if all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers):
            reliability = ReliabilityPolicy.RELIABLE
        if all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
               for p in publishers):
            durability = DurabilityPolicy.TRANSIENT_LOCAL
    if arguments.qos_reliability:
        reliability = ReliabilityPolicy[arguments.qos_reliability.upper()]
    if arguments.qos_durability:
        durability = DurabilityPolicy[arguments.qos_durability.upper()]
    return QoSProfile(depth=arguments.qos_depth, reliability=reliability, durability=durability)


def _resolved(topic):
    return topic if topic.startswith('/') else '/' + topic


@_with_graph
def command_topic_echo(graph, arguments):
    """Print each message of a topic as YAML followed by ``---``."""
    topic = _resolved(arguments.topic_name)
    message_class = _topic_type(graph, topic, arguments.message_type)
    qos = _subscription_qos(graph, topic, arguments)
    truncate_length = None if arguments.full_length else arguments.truncate_length
    received = []

    def on_message(message):
        sys.stdout.write(message_to_yaml(message, truncate_length, arguments.no_arr,
                                         arguments.no_str))
        sys.stdout.write('---\n')
        sys.stdout.flush()
        received.append(True)

    graph.node.create_subscription(message_class, topic, on_message, qos)
    while not (arguments.once and received):
        graph.rclpy.spin_once(graph.node, timeout_sec=0.1)
    return 0


@_with_graph
def command_topic_hz(graph, arguments):
    """Print the rate of a topic's messages about once a second, as ros2 topic hz does."""
    topic = _resolved(arguments.topic_name)
    message_class = _topic_type(graph, topic, arguments.message_type)
    qos = _subscription_qos(graph, topic, arguments)
    arrivals = []

    def on_message(_message, message_info):
        # The middleware stamps each message as it arrives. This process's own turn to run the
        # callback comes later, and on a busy machine several at once: a rate from callback
        # times read 13.6 Hz for a 10 Hz topic in CI.
        arrivals.append(message_info['received_timestamp'] * 1e-9)
        del arrivals[:-(arguments.window + 1)]

    graph.node.create_subscription(message_class, topic, on_message, qos)
    next_report = time.monotonic() + 1.0
    while True:
        graph.rclpy.spin_once(graph.node, timeout_sec=0.05)
        if time.monotonic() < next_report:
            continue
        next_report += 1.0
        if len(arrivals) < 2:
            continue
        gaps = [b - a for a, b in zip(arrivals, arrivals[1:])]
        mean = sum(gaps) / len(gaps)
        deviation = math.sqrt(sum((gap - mean) ** 2 for gap in gaps) / len(gaps))
        print(f'average rate: {1.0 / mean:.3f}\n\tmin: {min(gaps):.3f}s max: '
              f'{max(gaps):.3f}s std dev: {deviation:.5f}s window: {len(arrivals)}', flush=True)


#: How long ``ros2 param`` waits for a node's parameter services, and for their answer.
PARAMETER_SECONDS = 5.0


def _parameter_client(graph, node_name, not_found='Node not found'):
    """Return a parameter client of ``node_name`` once its services are up, or None (said)."""
    from rclpy.parameter_client import AsyncParameterClient
    client = AsyncParameterClient(graph.node, _resolved(node_name))
    if not client.wait_for_services(timeout_sec=PARAMETER_SECONDS):
        print(not_found, file=sys.stderr)
        return None
    return client


def _answer(graph, future, failed):
    """Return a request's answer, or None, said on stderr after ``failed``, if none came."""
    graph.rclpy.spin_until_future_complete(graph.node, future, timeout_sec=PARAMETER_SECONDS)
    if future.result() is None:
        print(f'{failed}: no answer', file=sys.stderr)
    return future.result()


def _ask(graph, node_name, call, failed, not_found='Node not found'):
    """
    Return the answer of ``node_name``'s parameter services to ``call(client)``, or None.

    None, said on stderr, when the node's services do not come up (``not_found``) or do not
    answer within ``PARAMETER_SECONDS``; ``failed`` begins the second message.
    """
    client = _parameter_client(graph, node_name, not_found)
    return None if client is None else _answer(graph, call(client), failed)


@_with_graph
def command_param_set(graph, arguments):
    """Set one parameter, the value read as YAML as ros2cli reads it; say whether it took."""
    from rcl_interfaces.msg import Parameter as ParameterMessage
    from rclpy.parameter import get_parameter_value, Parameter
    parameter = Parameter.from_parameter_msg(ParameterMessage(
        name=arguments.parameter_name, value=get_parameter_value(arguments.value)))
    response = _ask(graph, arguments.node_name,
                    lambda client: client.set_parameters([parameter]), 'Setting parameter failed')
    if response is None:
        return 1
    result = response.results[0]
    if result.successful:
        print('Set parameter successful')
        return 0
    print('Setting parameter failed' + (f': {result.reason}' if result.reason else ''),
          file=sys.stderr)
    return 1


@_with_graph
def command_param_get(graph, arguments):
    """Print one parameter's value, as ``<Type> value is: <value>``."""
    from rcl_interfaces.msg import ParameterType
    from rclpy.parameter import parameter_value_to_python
    response = _ask(graph, arguments.node_name,
                    lambda client: client.get_parameters([arguments.parameter_name]),
                    'Getting parameter failed')
    if response is None:
        return 1
    if not response.values or response.values[0].type == ParameterType.PARAMETER_NOT_SET:
        print('Parameter not set.', file=sys.stderr)
        return 1
    value = response.values[0]
    kinds = {ParameterType.PARAMETER_BOOL: 'Boolean', ParameterType.PARAMETER_INTEGER: 'Integer',
             ParameterType.PARAMETER_DOUBLE: 'Double', ParameterType.PARAMETER_STRING: 'String'}
    print(f'{kinds.get(value.type, "Array")} value is: {parameter_value_to_python(value)}')
    return 0


@_with_graph
def command_param_list(graph, arguments):
    """
    Print a node's parameter names, indented, in order.

    With no node named, every visible node's, each under its name and a colon, as ros2cli
    does; a node that does not answer is named on stderr, and the exit status is then 1.
    """
    every_node = arguments.node_name is None
    node_names = _node_names(graph, arguments.spin_time) if every_node else \
        [arguments.node_name]
    status = 0
    for node_name in node_names:
        response = _ask(graph, node_name, lambda client: client.list_parameters(),
                        f'Listing parameters of {node_name} failed',
                        not_found=f'Node not found: {node_name}' if every_node
                        else 'Node not found')
        if response is None:
            status = 1
            continue
        if every_node:
            print(f'{node_name}:')
        for name in sorted(response.result.names):
            print(f'  {name}')
    return status


#: ``ros2 param describe``'s names of the parameter types, as ros2cli prints them.
TYPE_NAMES = ('not set', 'boolean', 'integer', 'double', 'string', 'byte array',
              'boolean array', 'integer array', 'double array', 'string array')


@_with_graph
def command_param_describe(graph, arguments):
    """Print each named parameter's type, description and constraints, as ros2cli does."""
    client = _parameter_client(graph, arguments.node_name)
    listed = client and _answer(graph, client.list_parameters(), 'Listing parameters failed')
    if listed is None:
        return 1
    # rclpy describes nothing at all when one name asked is not declared: ask for the rest.
    declared = [name for name in arguments.parameter_names if name in listed.result.names]
    response = _answer(graph, client.describe_parameters(declared),
                       'Describing parameters failed') if declared else None
    if declared and response is None:
        return 1
    described = {descriptor.name: descriptor
                 for descriptor in (response.descriptors if response else [])}
    status = 0
    for name in arguments.parameter_names:
        descriptor = described.get(name)
        if descriptor is None:
            print(f'Parameter not declared: {name}', file=sys.stderr)
            status = 1
            continue
        print(f'Parameter name: {descriptor.name}')
        print(f'  Type: {TYPE_NAMES[descriptor.type]}')
        if descriptor.description:
            print(f'  Description: {descriptor.description}')
        print('  Constraints:')
        if descriptor.read_only:
            print('    Read only: true')
        ranges = [*descriptor.floating_point_range, *descriptor.integer_range]
        if ranges:
            print(f'    Min value: {ranges[0].from_value}')
            print(f'    Max value: {ranges[0].to_value}')
            if ranges[0].step:
                print(f'    Step: {ranges[0].step}')
        if descriptor.additional_constraints:
            print(f'    Additional constraints: {descriptor.additional_constraints}')
    return status


@_with_graph
def command_param_dump(graph, arguments):
    """
    Print a node's parameters as a parameter file: ``/NODE:``, ``ros__parameters:``, values.

    Names with dots nest, as ros2cli writes them; ``ros2 param load`` and ``--params-file``
    read the file back.
    """
    import yaml
    from rcl_interfaces.msg import ParameterType
    from rclpy.parameter import parameter_value_to_python
    node_name = _resolved(arguments.node_name)
    client = _parameter_client(graph, node_name)
    listed = client and _answer(graph, client.list_parameters(), 'Listing parameters failed')
    if listed is None:
        return 1
    names = sorted(listed.result.names)
    got = _answer(graph, client.get_parameters(names), 'Getting parameters failed') \
        if names else None
    if names and got is None:
        return 1
    values = {}
    for name, value in zip(names, got.values if got else []):
        if value.type == ParameterType.PARAMETER_NOT_SET:
            continue
        *groups, leaf = name.split('.')
        level = values
        for group in groups:
            level = level.setdefault(group, {})
        level[leaf] = parameter_value_to_python(value)
    print(yaml.safe_dump({node_name: {'ros__parameters': values}}, default_flow_style=False),
          end='')
    return 0


def _flattened(values, prefix=''):
    """Yield (dotted name, value) of a ``ros__parameters`` mapping, nested names joined."""
    for key, value in values.items():
        if isinstance(value, dict):
            yield from _flattened(value, f'{prefix}{key}.')
        else:
            yield f'{prefix}{key}', value


def _parameter_file_values(path, node_name, use_wildcard):
    """
    Return the (name, value) pairs a parameter file gives ``node_name``; raise ValueError.

    The sections read are ``/**`` (with ``use_wildcard``), then the node's own, named with or
    without its leading slash as ``--params-file`` reads them; a later one wins.
    """
    import yaml
    try:
        with open(path, encoding='utf-8') as stream:
            document = yaml.safe_load(stream)
    except OSError as error:
        raise ValueError(f'cannot read {path}: {error.strerror}') from None
    except yaml.YAMLError as error:
        mark = getattr(error, 'problem_mark', None)
        where = f'line {mark.line + 1}, column {mark.column + 1}: ' if mark else ''
        raise ValueError(f'{path} is not YAML: {where}'
                         f'{getattr(error, "problem", None) or error}') from None
    if not isinstance(document, dict):
        raise ValueError(f'{path} is not a parameter file: it holds no mapping of node names')
    keys = (['/**'] if use_wildcard else []) + [node_name.lstrip('/'), node_name]
    sections = [key for key in keys if key in document]
    if not sections:
        raise ValueError(f'{path} has no parameters for {node_name}, only for: '
                         f'{", ".join(map(str, document)) or "no node"}')
    pairs = {}
    for key in sections:
        section = document[key]
        if not isinstance(section, dict) or not isinstance(
                section.get('ros__parameters'), dict):
            raise ValueError(f'{path}: {key} has no ros__parameters mapping, as ros2 param '
                             'dump writes one')
        pairs.update(_flattened(section['ros__parameters']))
    return list(pairs.items())


def command_param_load(arguments):
    """
    Set a node's parameters from a parameter file; say of each whether it took.

    As ros2cli: one line each, ``Set parameter NAME successful`` on stdout, or ``Set parameter
    NAME failed: `` and the node's reason on stderr.  The exit status is 1 when any failed.
    The file is read before ROS starts: a file that cannot be loaded is said at once.
    """
    from rclpy.parameter import Parameter
    node_name = _resolved(arguments.node_name)
    try:
        pairs = _parameter_file_values(arguments.parameter_file, node_name,
                                       arguments.use_wildcard)
    except ValueError as error:
        print(error, file=sys.stderr)
        return 1
    status = 0
    parameters = []
    for name, value in pairs:
        if value is None:
            # A parameter set to no value is deleted: never from an empty line in a file.
            print(f'Set parameter {name} failed: the file gives it no value', file=sys.stderr)
            status = 1
            continue
        try:
            parameters.append(Parameter(name, value=value))
        except TypeError:
            print(f'Set parameter {name} failed: {value!r} is not a ROS parameter value',
                  file=sys.stderr)
            status = 1
    return max(status, _set_loaded_parameters(arguments, node_name, parameters))


@_with_graph
def _set_loaded_parameters(graph, arguments, node_name, parameters):
    """Set ``parameters`` on ``node_name``; say of each whether it took; return 1 if any failed."""
    status = 0
    client = _parameter_client(graph, node_name)
    response = client and _answer(graph, client.set_parameters(parameters),
                                  'Setting parameters failed')
    if response is None:
        return 1
    for parameter, result in zip(parameters, response.results):
        if result.successful:
            print(f'Set parameter {parameter.name} successful')
        else:
            status = 1
            print(f'Set parameter {parameter.name} failed'
                  + (f': {result.reason}' if result.reason else ''), file=sys.stderr)
    return status


def _add_qos_arguments(parser):
    parser.add_argument('--qos-depth', type=int, default=10, metavar='N',
                        help='queue size to subscribe with')
    parser.add_argument('--qos-reliability', choices=('reliable', 'best_effort'),
                        help='reliability to subscribe with (default: that of the publishers)')
    parser.add_argument('--qos-durability', choices=('transient_local', 'volatile'),
                        help='durability to subscribe with (default: that of the publishers)')


def build_parser():
    """Return the argument parser of the ``ros2`` subset."""
    parser = argparse.ArgumentParser(prog='ros2', description='ros2 is an extensible command-'
                                     'line tool for ROS 2 (the subset of ros2_compat).')
    commands = parser.add_subparsers(dest='command', required=True, metavar='Commands')

    run = commands.add_parser('run', help='Run a package specific executable')
    run.add_argument('package', help='Name of the ROS package')
    run.add_argument('executable', help='Name of the executable')
    run.add_argument('argv', nargs=argparse.REMAINDER, help='Pass arbitrary arguments')
    run.set_defaults(handler=command_run)

    pkg = commands.add_parser('pkg', help='Various package related sub-commands')
    pkg_commands = pkg.add_subparsers(dest='pkg_command', required=True)
    pkg_executables = pkg_commands.add_parser('executables', help='Output executables')
    pkg_executables.add_argument('package', help='The package name')
    pkg_executables.set_defaults(handler=command_pkg_executables)

    topic = commands.add_parser('topic', help='Various topic related sub-commands')
    topic_commands = topic.add_subparsers(dest='topic_command', required=True)
    topic_list = topic_commands.add_parser('list', help='Output a list of available topics')
    topic_list.add_argument('-t', '--show-types', action='store_true',
                            help='Additionally show the topic type')
    topic_list.add_argument('--spin-time', type=float, default=DISCOVERY_SECONDS,
                            help='Spin time in seconds to wait for discovery')
    topic_list.set_defaults(handler=command_topic_list)
    echo = topic_commands.add_parser('echo', help='Output messages from a topic')
    echo.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    echo.add_argument('message_type', nargs='?',
                      help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    _add_qos_arguments(echo)
    echo.add_argument('--once', action='store_true', help='Print the first message received '
                      'and then exit')
    echo.add_argument('--full-length', '-f', action='store_true',
                      help='Output all elements for arrays, bytes, and string with a length > '
                      "'--truncate-length'")
    echo.add_argument('--truncate-length', '-l', type=int, default=128,
                      help='The length to truncate arrays, bytes, and string to (default: 128)')
    echo.add_argument('--no-arr', action='store_true', help="Don't print array fields of "
                      'messages')
    echo.add_argument('--no-str', action='store_true', help="Don't print string fields of "
                      'messages')
    echo.set_defaults(handler=command_topic_echo)
    hz = topic_commands.add_parser('hz', help='Print the average publishing rate to screen')
    hz.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    hz.add_argument('message_type', nargs='?', help='Type of the ROS message')
    hz.add_argument('--window', '-w', type=int, default=10000,
                    help='window size, in # of messages, for calculating rate')
    _add_qos_arguments(hz)
    hz.set_defaults(handler=command_topic_hz)

    node = commands.add_parser('node', help='Various node related sub-commands')
    node_commands = node.add_subparsers(dest='node_command', required=True)
    node_list = node_commands.add_parser('list', help='Output a list of available nodes')
    node_list.add_argument('--spin-time', type=float, default=DISCOVERY_SECONDS,
                           help='Spin time in seconds to wait for discovery')
    node_list.set_defaults(handler=command_node_list)

    param = commands.add_parser('param', help='Various param related sub-commands')
    param_commands = param.add_subparsers(dest='param_command', required=True)
    param_set = param_commands.add_parser('set', help='Set parameter')
    param_set.add_argument('node_name', help='Name of the ROS node')
    param_set.add_argument('parameter_name', help='Name of the parameter')
    param_set.add_argument('value', help='Value of the parameter (YAML: true, 2.5, text)')
    param_set.set_defaults(handler=command_param_set)
    param_get = param_commands.add_parser('get', help='Get parameter')
    param_get.add_argument('node_name', help='Name of the ROS node')
    param_get.add_argument('parameter_name', help='Name of the parameter')
    param_get.set_defaults(handler=command_param_get)
    param_list = param_commands.add_parser('list', help='Output a list of available parameters')
    param_list.add_argument('node_name', nargs='?',
                            help='Name of the ROS node (default: every node)')
    param_list.add_argument('--spin-time', type=float, default=DISCOVERY_SECONDS,
                            help='Spin time in seconds to wait for discovery (only applies '
                            'when not naming a node)')
    param_list.set_defaults(handler=command_param_list)
    param_describe = param_commands.add_parser(
        'describe', help='Show descriptive information about declared parameters')
    param_describe.add_argument('node_name', help='Name of the ROS node')
    param_describe.add_argument('parameter_names', nargs='+', help='Names of the parameters')
    param_describe.set_defaults(handler=command_param_describe)
    param_dump = param_commands.add_parser(
        'dump', help='Show all of the parameters of a node in a YAML file format')
    param_dump.add_argument('node_name', help='Name of the ROS node')
    param_dump.set_defaults(handler=command_param_dump)
    param_load = param_commands.add_parser('load', help='Load parameter file for a node')
    param_load.add_argument('node_name', help='Name of the ROS node')
    param_load.add_argument('parameter_file', help='Parameter file')
    param_load.add_argument('--use-wildcard', action='store_true',
                            help="Load parameters in the '/**' namespace into the node")
    param_load.set_defaults(handler=command_param_load)
    return parser


def main(argv=None):
    """Run ``ros2``; the exit status is the command's (for ``run``, the executable's)."""
    _ensure_ament_prefix_path()
    arguments = build_parser().parse_args(argv)
    return arguments.handler(arguments)


if __name__ == '__main__':
    sys.exit(main())
