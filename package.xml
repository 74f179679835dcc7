<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lake_coverage</name>
  <version>0.1.0</version>
  <description>
    Full-coverage route planning and simulation for autonomous garbage-cleaning boats on lakes:
    zigzag sweeps with A* detours, the seed paper's make_turn refinement, and ROS 2 nodes that
    serve the lake map, publish the coverage path and simulate the boat.
  </description>
  <maintainer email="maintainers@lake-coverage.invalid">lake_coverage maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-shapely</exec_depend>
  <exec_depend>python3-pyproj</exec_depend>
  <!-- pyogrio (GDAL for shoreline files) has no rosdep key: pip install pyogrio==0.13.0. -->
  <!-- OMPL's Python module (Dubins curves) comes from PyPI: pip install ompl==2.0.1, as
       requirements.txt pins it.  ROS's own ompl package is the C++ library. -->
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <!-- The live view and the recordings: foxglove-sdk and rosbags come from PyPI
       (pip install foxglove-sdk==0.30.3 rosbags==0.11.9); ROS's foxglove_bridge and rosbag2
       are C++ nodes this package does not need. -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-gpxpy</test_depend>
  <!-- pymavlink (the mission reader of the export tests) comes from PyPI, and so do mcap and
       mcap-ros2-support (the recordings' reader); the Foxglove client, @foxglove/ws-protocol,
       from npm (test/foxglove_client). -->
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
