"""
Recordings: rosbag2 directories in MCAP storage, written and read without a ROS install.

A recording holds serialized ROS 2 messages (CDR bytes), each with its topic, its type name
(``nav_msgs/msg/OccupancyGrid``) and the time it was received, in nanoseconds since the epoch.
The directory has ``metadata.yaml`` and one ``.mcap`` file, as ``ros2 bag record -s mcap``
writes them, so ``ros2 bag info`` and ``ros2 bag play`` on a full ROS install, and Foxglove,
open it.  The rosbag2 format comes from ``rosbags``, a maintained pure-Python implementation
(rosbag2 itself is not on any registry).

A recording never overwrites: it refuses a directory that exists.  Once writing fails (a full
disk, an unwritable path), it says why once, through ``on_failure``, and drops every later
message, so that whatever feeds it carries on.
"""

from pathlib import Path

from lake_coverage.errors import LakeCoverageError
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime
from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer, WriterError
from rosbags.typesys import get_typestore, Stores

#: The rosbag2 metadata version: 9 names the QoS policies, as rosbag2 writes them since Jazzy.
METADATA_VERSION = 9

_TYPESTORE = None


class RecordingError(LakeCoverageError):
    """A recording cannot be made or read; the message names the directory and why."""


def typestore():
    """Return the ROS 2 Jazzy message types (definitions and CDR), built once."""
    global _TYPESTORE
    if _TYPESTORE is None:
        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


def message_definition(type_name):
    """
    Return the ``ros2msg`` definition of a ROS 2 message type, or None for an unknown type.

    The text is the type's fields followed by each type it uses, after a line of ``=`` and
    ``MSG: package/Type``: the form rosbag2's MCAP storage and Foxglove read.
    """
    store = typestore()
    if type_name not in store.types:
        return None
    definition, _ = store.generate_msgdef(type_name, ros_version=2)
    return definition


def _qos(latched):
    """Return the QoS a topic was offered with: latched (transient local, depth 1) or not."""
    never = QosTime(sec=0x7FFFFFFF, nsec=0xFFFFFFFF)
    return Qos(history=QosHistory.KEEP_LAST, depth=1 if latched else 10,
               reliability=QosReliability.RELIABLE,
               durability=QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
               deadline=never, lifespan=never, liveliness=QosLiveliness.AUTOMATIC,
               liveliness_lease_duration=never, avoid_ros_namespace_conventions=False)


def refuse_existing(path):
    """
    Raise RecordingError when ``path`` exists: a recording never overwrites anything.

    :raises RecordingError: naming the path.
    """
    path = Path(path)
    if path.exists() or path.is_symlink():
        raise RecordingError(f'recording directory {path} already exists; a recording never '
                             'overwrites: choose a new directory or remove this one')


class BagRecorder:
    """
    Write messages to a new rosbag2 directory in MCAP storage.

    ``on_failure(text)`` is called once, when writing first fails; ``failure`` then holds the
    text and later messages are dropped.  ``counts`` maps each topic to the messages written.
    Call ``close`` to finish the recording: only then is ``metadata.yaml`` written.
    """

    def __init__(self, path, on_failure=None):
        """
        Start a recording in ``path``, which must not exist.

        :raises RecordingError: when ``path`` exists (nothing is touched).  Other failures,
            such as an unwritable parent directory, go to ``on_failure``.
        """
        self.path = Path(path)
        refuse_existing(self.path)
        self.failure = None
        self.counts = {}
        self._on_failure = on_failure
        self._connections = {}
        self._unknown_topics = set()
        self._writer = Writer(self.path, version=METADATA_VERSION,
                              storage_plugin=StoragePlugin.MCAP)
        try:
            self._writer.open()
        except (OSError, WriterError) as error:
            self._writer = None
            self._fail(f'cannot create {self.path}: {error}')

    @property
    def recording(self):
        """Tell whether messages are still being written."""
        return self._writer is not None and self.failure is None

    def _fail(self, text):
        if self.failure is None:
            self.failure = f'recording stopped: {text}'
            if self._on_failure is not None:
                self._on_failure(self.failure)

    def write(self, topic, type_name, data, time_ns, latched=False):
        """
        Write one serialized message; return whether it was written.

        ``latched`` marks a topic offered transient local, so that ``ros2 bag play`` offers
        it the same way; it is read from a topic's first message.
        """
        if not self.recording or topic in self._unknown_topics:
            return False
        try:
            connection = self._connections.get(topic)
            if connection is None:
                store = typestore()
                if type_name not in store.types:
                    self._fail_topic(topic, type_name)
                    return False
                connection = self._writer.add_connection(
                    topic, type_name, typestore=store, offered_qos_profiles=[_qos(latched)])
                self._connections[topic] = connection
            self._writer.write(connection, int(time_ns), bytes(data))
        except (OSError, WriterError) as error:
            self._fail(f'cannot write {topic} to {self.path}: {error}')
            return False
        self.counts[topic] = self.counts.get(topic, 0) + 1
        return True

    def _fail_topic(self, topic, type_name):
        # Skipping one topic of an unknown type would silently lose it: say so, once per topic.
        self._unknown_topics.add(topic)
        if self._on_failure is not None:
            self._on_failure(f'not recording {topic}: no definition of {type_name}')

    def close(self):
        """Finish the recording (writes ``metadata.yaml``); safe to call twice."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        try:
            writer.close()
        except (OSError, WriterError) as error:
            self._fail(f'cannot finish {self.path}: {error}')


def read_bag(path):
    """
    Yield ``(topic, type_name, data, time_ns)`` for every message of a rosbag2 directory.

    Messages come in time order.  Reads every storage rosbags reads (MCAP, SQLite 3).

    :raises RecordingError: when ``path`` is not a finished rosbag2 directory.
    """
    path = Path(path)
    if not path.is_dir():
        raise RecordingError(f'{path} is not a directory: a rosbag2 recording is a directory '
                             'with metadata.yaml')
    if not (path / 'metadata.yaml').is_file():
        raise RecordingError(f'{path} has no metadata.yaml: not a rosbag2 recording, or one '
                             'that did not finish')
    try:
        with Reader(path) as reader:
            for connection, time_ns, data in reader.messages():
                yield connection.topic, connection.msgtype, data, time_ns
    except (ReaderError, OSError, KeyError, ValueError) as error:
        raise RecordingError(f'cannot read the recording {path}: {error}') from error
