"""What the three nodes share: the latched QoS, parameter descriptors and ``main``."""

import sys

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from rcl_interfaces.msg import ParameterDescriptor
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

PACKAGE = 'lake_coverage'

#: Reliable + transient local, depth 1: a late subscriber still gets the last message.
LATCHED_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


def describe(description, **constraints):
    """Return a ParameterDescriptor with a description and optional range constraints."""
    return ParameterDescriptor(description=description, **constraints)


def package_share():
    """Return share/lake_coverage of the install this node runs from, or None if not found."""
    try:
        return get_package_share_directory(PACKAGE)
    except (PackageNotFoundError, ValueError, LookupError):
        return None


def run_node(node_class, args=None):
    """
    Start rclpy, spin one node until Ctrl-C or SIGTERM, shut down cleanly.

    A node whose constructor raises ``StartupError`` logs it and the process exits with 1.
    """
    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = node_class()
        rclpy.spin(node)
    except StartupError as error:
        rclpy.logging.get_logger(node_class.NODE_NAME).error(str(error))
        status = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status


class StartupError(Exception):
    """A node cannot start (for example its map file is bad); the message says why."""


def exit_with(status):
    """Exit the process with ``status`` (kept apart so that main() stays one line)."""
    sys.exit(status)
