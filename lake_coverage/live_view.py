"""
The live view: ROS 2 messages served to Foxglove over its WebSocket protocol.

``LiveView`` runs the Foxglove SDK's WebSocket server (``foxglove-sdk``, Foxglove's own
implementation of the protocol) and serves each topic as one channel: the ROS 2 type name as the
schema name, its ``ros2msg`` definition as the schema, and the messages as the CDR bytes a
ROS node sent.  Foxglove's 3D and plot panels decode them as they do from foxglove_bridge.

The protocol has no latched channels, so the view keeps the last message of each latched
topic and sends it to each client that subscribes, to that client alone: a Foxglove window
opened after the map and the path were published still shows them.

Given ``parameters``, the view also has the protocol's parameters capability: Foxglove's
Parameters panel lists, reads and sets the parameters that object gets and sets, by the names
it gives (the node gives ``/NODE.PARAMETER``, as foxglove_bridge does).

No ROS here: the node (``lake_coverage.nodes.foxglove``) subscribes and hands over the bytes,
and reaches the other nodes' parameters.  Every method may be called from any thread; the
server calls back from its own.
"""

import threading

import foxglove
from foxglove.websocket import Capability
from lake_coverage.errors import LakeCoverageError
from lake_coverage.recording import message_definition

#: The address Foxglove's "Open connection" proposes.
DEFAULT_HOST = '127.0.0.1'
DEFAULT_PORT = 8765


class LiveViewError(LakeCoverageError):
    """The live view cannot start; the message names the address and why."""


def to_foxglove_parameter(name, value):
    """
    Return a Foxglove parameter of a native value: bool, int, float, str, bytes or a list.

    A float is marked as one (``1.0`` would read as an integer on the wire), and so is a list
    of floats.
    """
    kind = None
    if isinstance(value, float):
        kind = foxglove.ParameterType.Float64
    elif isinstance(value, bytes):
        kind = foxglove.ParameterType.ByteArray
    elif isinstance(value, list) and value and all(isinstance(v, float) for v in value):
        kind = foxglove.ParameterType.Float64Array
    return foxglove.Parameter(name, value=value, type=kind)


class _Listener:
    """
    The server's callbacks.

    A new subscriber to a latched channel gets its last message; parameter requests go to the
    view's ``parameters``.
    """

    def __init__(self, view):
        self.view = view

    def on_subscribe(self, client, channel):
        self.view._send_latched(client.id, channel.topic)

    def on_unsubscribe(self, client, channel):
        pass

    def on_get_parameters(self, client, param_names, request_id=None):
        return [to_foxglove_parameter(name, value)
                for name, value in self.view.parameters.get_parameters(list(param_names))]

    def on_set_parameters(self, client, parameters, request_id=None):
        asked = [(parameter.name, parameter.get_value()) for parameter in parameters]
        return [to_foxglove_parameter(name, value)
                for name, value in self.view.parameters.set_parameters(asked)]


class LiveView:
    """A Foxglove WebSocket server with one channel per ROS 2 topic."""

    def __init__(self, host=DEFAULT_HOST, port=DEFAULT_PORT, name='lake_coverage',
                 parameters=None, server_time=False):
        """
        Start serving on ``host:port``; port 0 takes a free port (see ``port``).

        ``server_time``: the server has the protocol's time capability, and says what time it
        is with ``broadcast_time``: Foxglove then plays the live data on that clock (a
        simulation's), not on the wall clock.

        ``parameters``, if given, serves clients' parameter requests, from the server's thread:
        its ``get_parameters(names)`` returns ``(name, value)`` pairs of those names (all it
        has for no names), and its ``set_parameters(pairs)`` sets ``(name, value)`` pairs and
        returns the values they have after it.  Values are native: bool, int, float, str,
        bytes, or lists of them.

        :raises LiveViewError: when the address cannot be served, for example a port in use.
        """
        self._lock = threading.Lock()
        self._channels = {}
        self._latched = {}
        self.host = host
        self.parameters = parameters
        capabilities = [Capability.Parameters] if parameters is not None else []
        if server_time:
            capabilities.append(Capability.Time)
        try:
            self._server = foxglove.start_server(name=name, host=host, port=port,
                                                 capabilities=capabilities,
                                                 server_listener=_Listener(self))
        except (RuntimeError, OSError, ValueError, OverflowError) as error:
            reason = str(error).removeprefix('FoxgloveError: ')
            if 'Address already in use' in reason:
                reason = 'the port is in use (another live view, or foxglove_bridge?); ' \
                    'choose another with the port parameter'
            raise LiveViewError(f'cannot serve Foxglove on {host}:{port}: {reason}') from None

    @property
    def port(self):
        """Return the port the server listens on."""
        return self._server.port

    @property
    def url(self):
        """Return the address to open in Foxglove: ``ws://HOST:PORT``."""
        return f'ws://{self.host}:{self.port}'

    @property
    def topics(self):
        """Return the topics served, sorted."""
        with self._lock:
            return sorted(self._channels)

    def advertise(self, topic, type_name, latched=False):
        """
        Serve ``topic`` of ROS 2 type ``type_name``; return False for a type with no definition.

        ``latched`` keeps its last message for clients that subscribe later.  Advertising a
        topic twice does nothing.
        """
        with self._lock:
            if topic in self._channels:
                return True
        definition = message_definition(type_name)
        if definition is None:
            return False
        schema = foxglove.Schema(name=type_name, encoding='ros2msg',
                                 data=definition.encode())
        channel = foxglove.Channel(topic, schema=schema, message_encoding='cdr')
        with self._lock:
            self._channels[topic] = (channel, latched)
        return True

    def log(self, topic, data, time_ns):
        """Send the CDR bytes of one message on an advertised topic to its subscribers."""
        data = bytes(data)
        with self._lock:
            channel, latched = self._channels[topic]
            if latched:
                self._latched[topic] = (data, time_ns)
        channel.log(data, log_time=time_ns)

    def broadcast_time(self, time_ns):
        """Tell every client the server's time, ns since the epoch (with ``server_time``)."""
        self._server.broadcast_time(time_ns)

    def _send_latched(self, client_id, topic):
        with self._lock:
            entry = self._channels.get(topic)
            last = self._latched.get(topic)
        if entry is not None and last is not None:
            entry[0].log(last[0], log_time=last[1], sink_id=client_id)

    def stop(self):
        """Stop the server; clients are disconnected."""
        self._server.stop()
