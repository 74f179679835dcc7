# Every parameter of the nodes, with its default.  Use with any of them:
#   ros2 run lake_coverage planner --ros-args --params-file config/params.yaml
# The boat is described once, under /** (every node reads it; a node's own section wins): the
# planner plans for that boat and the boat node sails it, so the two cannot disagree.  The
# map server and the live view declare none of it.
/**:
  ros__parameters:
    # The hull kept off land, metres: the planner inflates land by hull_width_m / 2 +
    # safety_margin_m, and the boat node keeps its hull off land.  0.0 for the width: the
    # map's resolution.  With truth_map_yaml the boat counts the cells of the real lake these
    # two let the planner reach.
    hull_width_m: 0.0
    safety_margin_m: 0.0
    # The boat model every route is sailed and timed with, and the kinematic boat's limits:
    # cruise speed (m/s), minimum turning radius (m; 0: the boat pivots; .nan: half the tool
    # width), highest turn rate (deg/s).
    speed_mps: 1.5
    turn_radius_m: .nan
    yaw_rate_dps: 30.0
    # true: the boat pivots where no curve fits, and where a Dubins turn would take longer.
    # false: the boat cannot turn on the spot, so where no turn from a corner fits the sailed
    # path cuts the lane end short on a curve, and pivots only where no curve fits at all; the
    # kinematic boat joins a new path on a Dubins curve, and warns where the path's own pivots
    # make it turn on the spot all the same.
    can_pivot: true

map_server:
  ros__parameters:
    # Nav2 map YAML to serve; empty: the packaged demo lake (share/lake_coverage/config/maps).
    yaml_filename: ""
    topic_name: map
    frame_id: map
    # Largest map image accepted, width * height cells; checked before any pixel is decoded.
    max_map_cells: 25000000

planner:
  ros__parameters:
    # A registered planner: cell_boustrophedon, zigzag, zigzag_turn (lake-coverage planners).
    planner: cell_boustrophedon
    # Neighbours per step, 4 or 8; 0: the planner's own default.
    connectivity: 0
    # Start in the map frame, metres; .nan: the top-left cell of the largest body of water.
    start_x: .nan
    start_y: .nan
    # sailed: the curve of the boat model of /** (turns within turn_radius_m, poses with
    # headings, the clearance kept along the whole path); waypoints: the route points where the
    # heading changes; cells: one pose per route cell (those two keep the clearance at cell
    # centres only: the seed paper's route).
    path_mode: sailed
    # The tool's width, metres: the lane spacing and the coverage grid's cell (the boat node
    # reads it from /coverage_grid).  0.0: the map's resolution.
    tool_width_m: 0.0
    # The strongest steady current the sailed path must be held in, m/s (below speed_mps): its
    # turns are as wide as the boat holds in it at its speed, yaw rate and radius
    # (lake_coverage.boat_model).  0: still water.
    current_mps: 0.0
    # Angle of the lanes from the map x axis, degrees (0: along x, 90: along y); .nan: auto, the
    # angle of the least estimated mission time (lake_coverage.lanes.choose_angle).
    lane_angle_deg: .nan
    # true: the sailed path also goes right round every shore, one cell off land, where the
    # route first meets it (lake_coverage.shore_pass): the tool sweeps what lane ends leave.
    # A boat that can pivot (can_pivot) pivots on the pass's convex corners to sweep them.
    shore_pass: false

boat:
  ros__parameters:
    rate_hz: 10.0
    # Boat seconds per wall-clock second.
    time_scale: 1.0
    # true: the boat holds where it is and no boat time passes; false: it sails on.
    paused: false
    # true: the kinematic boat (lake_coverage.steering), with the limits of /** and the
    # current below; steer the planner's path_mode: sailed.  false: the seed paper's point
    # robot, sliding along the path (with path_mode: waypoints, the route's own counts).  Read
    # at start-up.
    steer: true
    # Steady water current over the ground, m/s, along the map's x and y axes.
    current_x_mps: 0.0
    current_y_mps: 0.0
    # The real lake, a Nav2 map on the grid of /map with what /map does not show (obstacles,
    # moved shores): the boat senses it and never enters its land.  "": /map itself.
    truth_map_yaml: ""
    # The sensor: range in metres (.nan: 10 of the map's cells), field of view in degrees.
    sensor_range_m: .nan
    sensor_fov_deg: 360.0
    # How often /coverage/observed_map is published while the sensor finds something, Hz.
    observed_map_rate_hz: 2.0
    # Wall seconds to wait at a path blocked by land before reporting that no new path came.
    blocked_timeout_s: 60.0
    # A new directory for a rosbag2 recording (MCAP) of the run; "": no recording.  Read at
    # start-up; a directory that exists is refused.
    record_path: ""
    # true: the boat is the clock, as a simulator is: boat time on /clock, from the wall-clock
    # time it started, stamping all it publishes and records; start the other nodes with
    # use_sim_time:=true to follow it (not the boat itself).  Read at start-up.
    publish_clock: false

foxglove:
  ros__parameters:
    # The Foxglove WebSocket address: 127.0.0.1 serves this machine only; 0.0.0.0 every network.
    host: 127.0.0.1
    # 0: any free port, named in the log.
    port: 8765
    # Regular expressions: a topic is served when one matches its whole name.
    topics: [".*"]
