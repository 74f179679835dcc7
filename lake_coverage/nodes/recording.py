"""
A node's recording: what it publishes, as it publishes it, and the package's latched topics.

``NodeRecording`` writes a rosbag2 directory (``lake_coverage.recording``) for one node.  The
node's own messages are recorded when it publishes them, so that the bag holds every one of
them, in order, from the first.  The package's latched topics that other nodes publish come
through raw subscriptions (the CDR bytes as received, never decoded and encoded again).
"""

from lake_coverage.messages import message_type_name
from lake_coverage.nodes.common import interrupts_deferred, LATCHED_QOS
from lake_coverage.recording import BagRecorder
from nav_msgs.msg import OccupancyGrid, Path
from rclpy.qos import DurabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import NavSatFix
from std_msgs.msg import String

#: The package's latched topics that the map server and the planner publish.
LATCHED_INPUTS = (('/map', OccupancyGrid), ('/coverage_grid', OccupancyGrid),
                  ('/coverage_path', Path), ('/map_geo_reference', String),
                  ('/datum', NavSatFix), ('/coverage_path_geo', String))


class RecordedPublisher:
    """A publisher whose every message is also written to the node's recording."""

    def __init__(self, publisher, recording, latched):
        self.publisher = publisher
        self.recording = recording
        self.latched = latched

    def publish(self, message):
        """Publish ``message``, then record it: Ctrl-C comes before both or after both."""
        # A signal between the two left a message published and not recorded: the demo's boat
        # once logged /boat/pose 342/343 as it stopped.
        with interrupts_deferred():
            self.publisher.publish(message)
            self.recording.record(self.publisher.topic_name, message, self.latched)


class NodeRecording:
    """The recording of one node into ``path``; failures are logged once, never raised."""

    def __init__(self, node, path, now_ns=None):
        """
        Start recording into ``path``, each message stamped with ``now_ns()`` (ns).

        ``now_ns``: by default the node's clock.
        :raises RecordingError: when ``path`` exists: nothing is overwritten.
        """
        self.node = node
        self.now_ns = now_ns or (lambda: node.get_clock().now().nanoseconds)
        # Messages published or heard on each topic, recorded or not: the log compares them.
        self.offered = {}
        self.recorder = BagRecorder(path, on_failure=node.get_logger().error)
        for topic, message_class in LATCHED_INPUTS:
            node.create_subscription(
                message_class, topic, lambda data, t=topic, c=message_class: self._heard(
                    t, message_type_name(c), data), LATCHED_QOS, raw=True)
        if self.recorder.recording:
            node.get_logger().info(f'recording to {path}')

    def publisher(self, message_class, topic, qos):
        """Return a publisher of ``node`` whose messages are recorded as well."""
        publisher = self.node.create_publisher(message_class, topic, qos)
        latched = getattr(qos, 'durability', None) == DurabilityPolicy.TRANSIENT_LOCAL
        return RecordedPublisher(publisher, self, latched)

    def record(self, topic, message, latched=False):
        """Record a message the node publishes; counted as offered only with its write."""
        with interrupts_deferred():
            self.offered[topic] = self.offered.get(topic, 0) + 1
            if self.recorder.recording:
                self.write(topic, message_type_name(type(message)), serialize_message(message),
                           latched)

    def _heard(self, topic, message_type, data):
        with interrupts_deferred():
            self.offered[topic] = self.offered.get(topic, 0) + 1
            self.write(topic, message_type, data, latched=True)

    def write(self, topic, message_type, data, latched=False):
        """Record serialized message ``data`` on ``topic``, stamped with ``now_ns()``."""
        # Ctrl-C in the middle of a write would leave half a record in the MCAP chunk.
        with interrupts_deferred():
            self.recorder.write(topic, message_type, data, self.now_ns(), latched)

    def close(self):
        """Finish the recording; log, per topic, the messages recorded of those offered."""
        with interrupts_deferred():
            self.recorder.close()
        counts = self.recorder.counts
        topics = ', '.join(f'{topic} {counts.get(topic, 0)}/{offered}'
                           for topic, offered in sorted(self.offered.items()))
        self.node.get_logger().info(
            f'recorded {sum(counts.values())} messages on {len(counts)} topics to '
            f'{self.recorder.path} (recorded/published or heard: {topics or "none"})')
