"""What the nodes share: the latched QoS, parameter descriptors and checks, and ``main``."""

import contextlib
import faulthandler
import math
import os
import re
import signal
import sys

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from lake_coverage.boat_model import BoatModel
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

PACKAGE = 'lake_coverage'
SIGNAL_POLL_SECONDS = 0.2
#: A shutdown longer than this prints every thread's stack to stderr, to show what it waits on.
SLOW_SHUTDOWN_SECONDS = 10.0

#: Reliable + transient local, depth 1: a late subscriber still gets the last message.
LATCHED_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


def boat_model(speed_mps, turn_radius_m, yaw_rate_dps, current_mps=0.0, can_pivot=True):
    """Return the BoatModel of a node's parameters, where a NaN radius is the default."""
    return BoatModel(speed_mps, None if math.isnan(turn_radius_m) else turn_radius_m,
                     yaw_rate_dps, current_mps, can_pivot)


def turn_radius_refused(parameter):
    """
    Return the refusal of a ``turn_radius_m`` change that is not 0 or more metres or NaN.

    Returns None for a good value or another parameter.  A NaN default cannot carry a range
    constraint, so the planner and the boat check the radius here.
    """
    if parameter.name == 'turn_radius_m' and not (
            math.isnan(parameter.value) or 0.0 <= parameter.value < math.inf):
        return SetParametersResult(
            successful=False, reason='turn_radius_m must be 0 or more metres, or NaN (half '
            f'the tool width), got {parameter.value}')
    return None


def describe(description, **constraints):
    """Return a ParameterDescriptor with a description and optional range constraints."""
    return ParameterDescriptor(description=description, **constraints)


def package_share():
    """
    Return share/lake_coverage of the install this node runs from, or None if not found.

    The ament index (AMENT_PREFIX_PATH) comes first; without it, the prefix of this Python
    environment, where a pip install of the ROS 2 wheels keeps its share/.
    """
    try:
        return get_package_share_directory(PACKAGE)
    except (PackageNotFoundError, OSError, ValueError, LookupError):
        fallback = os.path.join(sys.prefix, 'share', PACKAGE)
        return fallback if os.path.isdir(fallback) else None


class _Interrupts:
    """
    Where Ctrl-C and SIGTERM may stop a node: anywhere but inside a deferred section.

    ``received`` says a signal came: the KeyboardInterrupt its handler raises can surface as
    another error (``spin_until_stopped``).
    """

    deferring = 0
    pending = False
    received = False


def _interrupt(_signal_number, _frame):
    _Interrupts.received = True
    if _Interrupts.deferring:
        _Interrupts.pending = True
        return
    raise KeyboardInterrupt


def spin_until_stopped(executor, ok=rclpy.ok):
    """
    Spin ``executor`` ``SIGNAL_POLL_SECONDS`` at a time while ``ok()``, until a signal stops it.

    The signal's KeyboardInterrupt is raised wherever Python runs, and that can be inside
    rclpy's own C++ taking a message: pybind11 then turns it into a RuntimeError ("Unable to
    convert call argument '0' to Python object"), and the node exited 1 with a traceback on
    Ctrl-C (seen in a node test under load).  After a signal any error of a spin is taken for
    the interrupt; before one, it is raised.
    """
    while ok():
        try:
            executor.spin_once(timeout_sec=SIGNAL_POLL_SECONDS)
        except Exception:
            if _Interrupts.received:
                raise KeyboardInterrupt from None
            raise


@contextlib.contextmanager
def interrupts_deferred():
    """
    Run a block that Ctrl-C or SIGTERM must not cut in two; the signal takes effect after it.

    For writes whose half would corrupt a file, such as one message of a recording.
    """
    _Interrupts.deferring += 1
    try:
        yield
    finally:
        _Interrupts.deferring -= 1
        if not _Interrupts.deferring and _Interrupts.pending:
            _Interrupts.pending = False
            raise KeyboardInterrupt


def decimal_point_hint(message):
    """
    Return how to write the double rclpy's ``message`` says a whole number was given for.

    ``-p time_scale:=60`` is read as an integer, which a double parameter refuses; the hint is
    ``; a double is written with a decimal point: -p time_scale:=60.0`` ('' for other errors).
    """
    given = re.match(r"Trying to set parameter '([^']+)' to '([^']*)' of type 'INTEGER"
                     r"(_ARRAY)?', expecting type '(?:Type\.)?DOUBLE", message)
    if given is None:
        return ''
    name, value, array = given.groups()
    if array:
        value = '[' + ', '.join(f'{item.strip()}.0' for item in value.strip('[]').split(',')) \
            + ']'
    else:
        value += '.0'
    return f'; a double is written with a decimal point: -p {name}:={value}'


def nan_for_auto_hint(message):
    """
    Return how to write a double parameter's automatic value, where rclpy says auto was given.

    The CLI's ``--lane-angle auto`` is ``lane_angle_deg`` NaN on a node, and so are the other
    automatic values (``turn_radius_m``, ``start_x``, ``sensor_range_m``): the hint is
    ``; a double parameter's automatic value is nan: -p lane_angle_deg:=nan`` ('' otherwise).
    """
    given = re.match(r"Trying to set parameter '([^']+)' to 'auto' of type 'STRING', "
                     r"expecting type '(?:Type\.)?DOUBLE'", message, re.IGNORECASE)
    if given is None:
        return ''
    return f"; a double parameter's automatic value is nan: -p {given.group(1)}:=nan"


def run_node(node_class, args=None):
    """
    Start rclpy, spin one node until Ctrl-C or SIGTERM, shut down cleanly (exit status 0).

    Signals are handled in Python rather than by rclpy: under load rclpy's handler was seen
    not to wake a waiting executor (2 SIGTERMs in 15 lost), so the executor waits at most
    ``SIGNAL_POLL_SECONDS`` at a time and the handlers raise KeyboardInterrupt
    (``spin_until_stopped``).  A node whose
    constructor raises ``StartupError``, or is given a parameter of the wrong type or out of
    its range, or ROS arguments rcl cannot parse, logs it in one line and the process exits
    with 1.

    For a node that hangs: SIGUSR1 prints every thread's Python stack to stderr, and so does a
    shutdown that takes over ``SLOW_SHUTDOWN_SECONDS``.
    """
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except RCLError as error:
        # The ROS arguments do not parse (``-p frame_id:=``, say); rcl's text names the rule.
        rclpy.logging.get_logger(node_class.NODE_NAME).error(f'cannot start: {error}')
        return 1
    _Interrupts.received = False
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    node = None
    status = 0
    try:
        node = node_class()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        spin_until_stopped(executor)
    except StartupError as error:
        rclpy.logging.get_logger(node_class.NODE_NAME).error(str(error))
        status = 1
    except (InvalidParameterTypeException, InvalidParameterValueException) as error:
        # A --ros-args -p override of the wrong type or out of its range: rclpy names the
        # parameter, the value and what it expects.
        rclpy.logging.get_logger(node_class.NODE_NAME).error(
            f'cannot start: {error}{decimal_point_hint(str(error))}'
            f'{nan_for_auto_hint(str(error))}')
        status = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        faulthandler.dump_traceback_later(SLOW_SHUTDOWN_SECONDS)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        faulthandler.cancel_dump_traceback_later()
    return status


class LakeCoverageNode(Node):
    """A Node that logs every rejected parameter change with its reason."""

    def check_parameters_at_start(self, check, names=None):
        """
        Raise StartupError when ``check`` refuses a value given at start (``-p NAME:=VALUE``).

        rclpy checks types and ranges as it declares a parameter, but a node's own checks (the
        callback given to ``add_on_set_parameters_callback``, here ``check``) see only the
        changes made later.  So each value is put to ``check`` once the callback is in place.

        :param names: the parameters to check; None for every declared one.
        """
        names = self.list_parameters([], 0).names if names is None else names
        result = check([self.get_parameter(name) for name in names])
        if not result.successful:
            raise StartupError(f'cannot start: {result.reason}')

    def set_parameters_atomically(self, parameter_list):
        """Set parameters as rclpy does; log a rejection (type, range or our own check)."""
        result = super().set_parameters_atomically(parameter_list)
        if not result.successful:
            names = ', '.join(parameter.name for parameter in parameter_list)
            self.get_logger().error(f'rejected parameter change ({names}): {result.reason}; '
                                    f'keeping the old value')
        return result


class StartupError(Exception):
    """A node cannot start (for example its map file is bad); the message says why."""


def exit_with(status):
    """Exit the process with ``status`` (kept apart so that main() stays one line)."""
    sys.exit(status)
