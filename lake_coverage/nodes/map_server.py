"""
map_server: loads a Nav2 map file and publishes it, latched, as nav_msgs/OccupancyGrid.

Parameters follow Nav2's map_server: ``yaml_filename``, ``topic_name``, ``frame_id``.  Setting
``yaml_filename`` at run time loads and publishes the new map; a bad file rejects the change
with the reason and the old map stays served.

A map made by ``lake-coverage import`` has a geographic reference beside it: it is published,
latched, on ``/map_geo_reference`` (std_msgs/String, the JSON of ``geo.geo_message``: CRS,
origin, grid and surveyed shoreline).  For a map without one the string is ``{}``.
"""

import os

from lake_coverage.errors import LakeCoverageError
from lake_coverage.geo import geo_message, load_geo_reference
from lake_coverage.maps import DEFAULT_MAX_MAP_CELLS, load_map
from lake_coverage.messages import lake_map_to_occupancy_grid
from lake_coverage.nodes.common import (
    describe, exit_with, LakeCoverageNode, LATCHED_QOS, package_share, run_node, StartupError)
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap
from rcl_interfaces.msg import IntegerRange, SetParametersResult
from std_msgs.msg import String

DEFAULT_MAP = 'demo_lake.yaml'


def default_map_path():
    """Return the packaged demo lake's YAML, or '' when the package share is not found."""
    share = package_share()
    return os.path.join(share, 'config', 'maps', DEFAULT_MAP) if share else ''


class MapServer(LakeCoverageNode):
    """Serve one map on a latched topic and on the ``~/map`` service (nav_msgs/GetMap)."""

    NODE_NAME = 'map_server'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        self.declare_parameter('yaml_filename', default_map_path(), describe(
            'Nav2 map YAML to serve (empty: the packaged demo lake); set it at run time to '
            'load another map'))
        self.declare_parameter('topic_name', 'map', describe(
            'topic the map is published on', read_only=True))
        self.declare_parameter('frame_id', 'map', describe('frame of the published map'))
        self.declare_parameter('max_map_cells', DEFAULT_MAX_MAP_CELLS, describe(
            'largest map image accepted (width * height), checked before decoding',
            integer_range=[IntegerRange(from_value=1, to_value=2**40, step=1)]))
        yaml_filename = self.get_parameter('yaml_filename').value or default_map_path()
        if not yaml_filename:
            raise StartupError('no map to serve: set yaml_filename (the packaged demo lake was '
                               'not found; is AMENT_PREFIX_PATH set?)')
        try:
            self.lake_map, self.geo_reference = self._load(
                yaml_filename, self.get_parameter('max_map_cells').value)
        except LakeCoverageError as error:
            raise StartupError(f'cannot serve map: {error}') from None
        self.frame_id = self.get_parameter('frame_id').value
        self._pending_map = None
        self.publisher = self.create_publisher(
            OccupancyGrid, self.get_parameter('topic_name').value, LATCHED_QOS)
        self.geo_publisher = self.create_publisher(String, 'map_geo_reference', LATCHED_QOS)
        self.create_service(GetMap, '~/map', self._serve_map)
        self.add_on_set_parameters_callback(self._check_parameters)
        # yaml_filename was loaded above; its check would load it again.
        self.check_parameters_at_start(self._check_parameters, ['frame_id'])
        self.add_post_set_parameters_callback(self._parameters_set)
        self._publish(yaml_filename)

    @staticmethod
    def _load(yaml_filename, max_cells):
        """Return the map and its GeoReference (None without one) of a map YAML."""
        return load_map(yaml_filename, max_cells), load_geo_reference(yaml_filename)

    def _check_parameters(self, parameters):
        limits = [p.value for p in parameters if p.name == 'max_map_cells']
        max_cells = limits[0] if limits else self.get_parameter('max_map_cells').value
        for parameter in parameters:
            if parameter.name == 'yaml_filename':
                try:
                    self._pending_map = self._load(parameter.value, max_cells)
                except LakeCoverageError as error:
                    return SetParametersResult(successful=False, reason=str(error))
            if parameter.name == 'frame_id' and not parameter.value:
                return SetParametersResult(successful=False, reason='frame_id must not be empty')
        return SetParametersResult(successful=True)

    def _parameters_set(self, parameters):
        names = {parameter.name for parameter in parameters}
        if 'frame_id' in names:
            self.frame_id = self.get_parameter('frame_id').value
        if 'yaml_filename' in names:
            self.lake_map, self.geo_reference = self._pending_map
        if names & {'frame_id', 'yaml_filename'}:
            self._publish(self.get_parameter('yaml_filename').value)

    def _message(self):
        return lake_map_to_occupancy_grid(self.lake_map, self.frame_id,
                                          self.get_clock().now().to_msg())

    def _publish(self, source):
        # The reference first: a planner that gets the map can already place it on the Earth.
        reference = self.geo_reference
        self.geo_publisher.publish(String(data=geo_message(reference, self.lake_map)))
        self.publisher.publish(self._message())
        lake_map = self.lake_map
        if reference is not None:
            latitude, longitude = reference.datum
            self.get_logger().info(
                f'map frame origin at ({latitude:.7f}, {longitude:.7f}) in {reference.crs}'
                + (', with its surveyed shoreline' if lake_map.shore is not None else ''))
        self.get_logger().info(
            f'serving {source}: {lake_map.width} x {lake_map.height} cells at '
            f'{lake_map.resolution:g} m, {int(lake_map.water.sum())} water cells, frame '
            f'{self.frame_id!r}, topic {self.publisher.topic_name}')

    def _serve_map(self, _request, response):
        response.map = self._message()
        return response


def main(args=None):
    """Run the map_server node."""
    exit_with(run_node(MapServer, args))


if __name__ == '__main__':
    main()
