"""The ``lake-coverage`` command: plan routes offline and list the planners."""

import argparse
import json
import math
import os
from pathlib import Path
import signal
import sys

from lake_coverage.boat_model import BoatModel, DEFAULT_SPEED_MPS, DEFAULT_YAW_RATE_DPS
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.errors import LakeCoverageError, PlanningInputError
from lake_coverage.lanes import aligned_start, parse_lane_angle
from lake_coverage.maps import DEFAULT_MAX_MAP_CELLS, load_map
from lake_coverage.planners import DEFAULT_PLANNER, PLANNERS
from lake_coverage.sailed_plan import plan_and_sail

PROGRAM = 'lake-coverage'
EXIT_BAD_INPUT = 2
#: What a shell reports for a command that SIGPIPE ended: 128 + the signal's number.
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE


def format_metrics(route):
    """Return the metrics table that ``plan`` prints, one figure per line."""
    metrics, sweep, grid = route.metrics, route.sweep, route.grid
    boat, areas = sweep.boat, sweep.areas
    cell_m = grid.lake_map.resolution
    unreachable = metrics.unreachable_water_cells
    kind = 'water cells' if grid.is_map_grid else 'coverage cells'
    rows = [
        ('planner', route.planner),
        ('start', f'({route.start[0]}, {route.start[1]}) '
                  + ('cell' if grid.is_map_grid else 'coverage cell')),
        ('connectivity', f'{route.connectivity}'),
        ('boat', f'tool {boat.tool_width_m:g} m, hull {boat.hull_width_m:g} m, safety margin '
                 f'{boat.safety_margin_m:g} m: keeps {boat.clearance_m:g} m from land'),
        ('coverage grid', f'{grid.lake_map.width} x {grid.lake_map.height} cells of {cell_m:g} m'
                          + (' (the map grid)' if grid.is_map_grid else '')),
        ('coverage', f'{metrics.coverage:.1%} ({metrics.covered_water_cells} / '
                     f'{metrics.reachable_water_cells} reachable {kind})'),
        ('repetition rate', f'{metrics.repetition_rate:.1%} ({metrics.revisits} revisits / '
                            f'{metrics.distinct_cells} distinct cells)'),
        ('path length', f'{metrics.path_length_m:.2f} m ({metrics.route_points} points, '
                        f'{cell_m:g} m cells)'),
        ('turns', f'{metrics.turns}'),
        ('turning angle', f'{metrics.turning_angle_deg:.0f} deg'),
        ('planning time', f'{metrics.planning_time_s * 1000.0:.1f} ms, after '
                          f'{route.preparation_time_s * 1000.0:.1f} ms of map preparation'),
        ('swept area', f'{sweep.swept_m2:,.1f} of {sweep.sweepable_m2:,.1f} m2 sweepable '
                       f'({sweep.footprint_coverage:.1%}), tool footprint counted'),
        ('unsweepable water', f'{areas.unsweepable_m2:,.1f} of {areas.water_m2:,.1f} m2: '
                              f'{areas.clearance_m2:,.1f} within the clearance, '
                              f'{areas.footprint_m2:,.1f} where no whole tool cell fits'),
        ('unreachable water', f'{unreachable} {"cells" if grid.is_map_grid else kind} '
                              f'({sweep.unreachable_m2:,.1f} m2)'),
    ]
    lines = [f'{label:<18} {value}' for label, value in rows]
    if unreachable:
        cells = ', '.join(f'({x}, {y})' for x, y in route.unreachable_cells[:8].tolist())
        more = f' and {unreachable - 8} more' if unreachable > 8 else ''
        lines.append(f'{"":<18} at {cells}{more}')
    return '\n'.join(lines)


def format_lanes(plan):
    """Return the lines that say at which angle the lanes run, and why."""
    lake_map, angle = plan.lanes_map, plan.angle_deg
    grid = '' if angle == 0.0 else (f'; planned on a {lake_map.width} x {lake_map.height} grid '
                                    f'turned by {angle:g} deg')
    line = (f'{"lane angle":<18} {angle:g} deg from the map x axis, '
            f'{plan.angle_reason("as asked (--lane-angle)")}{grid}')
    notes = [text for text in (plan.describe_choice(), plan.describe_route_lanes()) if text]
    lost = plan.describe_lost_water()
    return line + ''.join(f'\n{"":<18} {text}' for text in notes) + (
        f'\n{"warning":<18} {lost}' if lost else '')


def _pivot_reasons(sailed):
    """Return, in parentheses, how many pivots were chosen and why, or '' if none was."""
    reasons = [(count, why) for count, why in (
        (sailed.quicker_pivots, 'where a Dubins turn fits but takes longer'),
        (sailed.shore_corner_pivots, 'on convex corners of the shore pass, which only a pivot '
                                     'sweeps'),
        (sailed.sweeping_pivots, 'on corners of lane ends whose outer corner a fillet would '
                                 'leave unswept')) if count]
    if not reasons:
        return ''
    (count, why), rest = reasons[0], reasons[1:]
    return f' ({count} of them {why}' + ''.join(f', {n} {w}' for n, w in rest) + ')'


def _unsailable_row(sailed):
    """Return [the warning row] for pivots a boat that cannot pivot would meet, or []."""
    count, first = sailed.unsailable_pivots
    if not count:
        return []
    return [('warning', f'{count} pivots where no curve fits, which a boat that cannot pivot '
                        'must turn some other way (reversing, say) or leave out; the first at '
                        f'({first[0]:.1f}, {first[1]:.1f}) m')]


def format_sailing(sailed):
    """Return the table of the sailed path that ``plan`` prints below the route's."""
    model = sailed.model
    radius = sailed.tightest_radius_m
    rows = [
        ('boat model', f'{model.speed_mps:g} m/s, turning radius {model.turn_radius_m:g} m, '
                       f'yaw rate {model.yaw_rate_dps:g} deg/s'
                       + (f'; in a current of {model.current_mps:g} m/s the path turns no '
                          f'tighter than {model.path_turn_radius_m:.3g} m'
                          if model.current_mps > 0 else '')
                       + ('; it cannot pivot (--no-pivot)' if not model.can_pivot else '')),
        ('estimated time', '{} s, {} x the floor of {} s'.format(*sailed.time_figures())
                           + ' (sweepable area / (tool width x speed)); '
                           f'{sailed.turning_time_s:,.1f} s of it turning slower than the speed '
                           'allows'),
        ('sailed length', f'{sailed.length_m:,.2f} m ({len(sailed.poses)} poses)'),
        ('sailed turning', f'{sailed.turning_deg:,.0f} deg: {sailed.fillets} fillets, '
                           f'{sailed.dubins_turns} Dubins turns'
                           + (f' ({sailed.cut_turns} of them cut short of a corner)'
                              if not model.can_pivot else '')
                           + f', {sailed.pivots} pivots'
                           + (' where no curve fits' if not model.can_pivot else '')
                           + _pivot_reasons(sailed)
                           + (f'; tightest radius {radius:g} m' if radius is not None else '')),
        *_unsailable_row(sailed),
        ('lowest clearance', f'{sailed.lowest_clearance_m:.3f} m from land along the path '
                             f'(needs {sailed.clearance_m:g} m); {sailed.too_close_m:,.2f} m '
                             'of path closer'),
        ('swept coverage', f'{sailed.swept_coverage:.2%} ({sailed.swept_m2:,.1f} of '
                           f'{sailed.sweepable_m2:,.1f} m2) by the tool along the path; '
                           f'{sailed.swept_twice_m2:,.1f} m2 swept twice; no path can sweep '
                           f'more than {sailed.swept_coverage_bound:.2%} (the tool reaches '
                           'no farther)'),
        ('cells sailed', f'repetition {sailed.repetition_rate:.1%} with '
                         f'{sailed.corners_cleared} land corners sailed round'
                         + (f' and {sailed.shore_loops} shores sailed right round (--shore-pass)'
                            if sailed.shore_loops else '')
                         + f'; as the boat node counts the path: coverage '
                         f'{sailed.boat_coverage:.1%}, repetition '
                         f'{sailed.boat_repetition_rate:.1%}'),
    ]
    return '\n'.join(f'{label:<18} {value}' for label, value in rows)


def format_steering(steered, sailed, safety_margin_m=None):
    """
    Return the table of the kinematic boat that ``plan --steer`` prints.

    :param safety_margin_m: the boat's margin (metres): with 0, a stop short of land says why.
    """
    state = 'reached the end' if steered.finished else \
        f'stopped: {steered.stopped}' + _no_margin_hint(steered.stopped, safety_margin_m)
    cx, cy = steered.current
    rows = [
        ('steered boat', f'current ({cx:g}, {cy:g}) m/s; {state}'),
        ('steered time', f'{steered.time_s:,.1f} s (the estimate: '
                         f'{sailed.estimated_time_s:,.1f} s)'),
        ('cross-track error', f'max {steered.max_cross_track_m:.3f} m, RMS '
                              f'{steered.rms_cross_track_m:.3f} m (tool '
                              f'{sailed.tool_width_m:g} m)'),
        ('track clearance', f'{steered.lowest_clearance_m:.3f} m from land at the least'),
        ('track sweeps', f'{steered.swept_coverage:.2%} of the sweepable water; cells: coverage '
                         f'{steered.coverage:.1%}, repetition {steered.repetition_rate:.1%}'),
    ]
    if steered.recovery_turns:
        rows.append(('recovery turns', f'{steered.recovery_turns}: turned on the spot off the '
                                       "path's pivots, where no step toward or along the path "
                                       'kept its hull off land'))
    if steered.pivots_it_cannot_make:
        rows.append(('warning', f'the boat turned on the spot at '
                                f'{steered.pivots_it_cannot_make} pivots of the path, which a '
                                'boat that cannot pivot (--no-pivot) must turn some other way '
                                '(reversing, say)'))
    return '\n'.join(f'{label:<18} {value}' for label, value in rows)


def _no_margin_hint(stopped, safety_margin_m):
    """Return why a boat with no safety margin stopped before land, or '' for another stop."""
    if safety_margin_m == 0 and ('of land' in (stopped or '')
                                 or 'guard against land' in (stopped or '')):
        return ('; with no safety margin the path runs exactly half the hull from land, so '
                'any tracking error there is contact: give the boat a margin '
                '(--safety-margin)')
    return ''


def command_plan(arguments):
    """Plan one route, sail it and print its metrics; write JSON and PNG when asked."""
    check_outputs(arguments.json, arguments.png, arguments.export or ())
    lake_map = load_map(arguments.map, arguments.max_map_cells)
    boat = BoatGeometry(arguments.tool_width, arguments.hull_width, arguments.safety_margin)
    from lake_coverage.steering import checked_current, steer
    # The path's turns are planned for the current it is to be sailed in.
    current = checked_current(arguments.current)
    model = BoatModel(arguments.speed, arguments.turn_radius, arguments.yaw_rate,
                      math.hypot(*current), arguments.can_pivot)
    # Check the model and the exports before planning, so that a bad value costs no planning.
    model.resolved(boat.resolved(lake_map.resolution).tool_width_m)
    reference = export_reference(arguments) if arguments.export else None
    if arguments.bag:
        from lake_coverage.recording import refuse_existing
        refuse_existing(arguments.bag)
    map_frame_map = lake_map
    start = tuple(arguments.start) if arguments.start else None
    plan = plan_and_sail(map_frame_map, parse_lane_angle(arguments.lane_angle),
                         arguments.planner,
                         lambda grid_map: aligned_start(map_frame_map, grid_map, start),
                         arguments.connectivity, boat, model, shore_pass=arguments.shore_pass)
    lake_map, angle = plan.lanes_map, plan.angle_deg
    route, sailed = plan.route, plan.sailed
    print(format_lanes(plan))
    print(format_metrics(route))
    print(format_sailing(sailed))
    steered = recorder = None
    if arguments.steer and arguments.bag:
        # The recording is of the boat whose figures are printed: steered once, recorded as
        # it sails.
        from lake_coverage.run_bags import record_steered_run
        recorder, steered = record_steered_run(arguments.bag, map_frame_map, route, sailed,
                                               current)
    elif arguments.steer:
        steered = steer(route, map_frame_map, sailed, current)
    if steered is not None:
        print(format_steering(steered, sailed, boat.resolved(lake_map.resolution)
                              .safety_margin_m))
    if arguments.json:
        document = route.as_dict()
        document['map'] = str(arguments.map)
        document['resolution'] = lake_map.resolution
        document['lane_angle_deg'] = angle
        document['route_lane_angle_deg'] = plan.route_lane_angle_deg
        # The revisits a lane was priced at in planning (null: the planner's own price).
        document['lane_worth'] = plan.lane_worth
        # A fixed turned angle's water against lanes along x's (null otherwise).
        document['lane_grid_sweepable_m2'] = plan.lane_grid_sweepable_m2
        document['axis_sweepable_m2'] = plan.axis_sweepable_m2
        # Where the lanes' grid lies in the map frame: its cells are those of "cells".
        document['lane_grid_origin'] = list(lake_map.origin)
        document['sailing'] = sailed.report()
        document['path'] = sailed.as_dict()
        if steered is not None:
            document['steering'] = steered.as_dict()
        _write(arguments.json, json.dumps(document, indent=1) + '\n')
    if arguments.png:
        from lake_coverage.render import draw_route, route_title
        _ensure_folder(arguments.png)
        draw_route(route.grid.lake_map, route.cells, arguments.png, route_title(route),
                   sailed=sailed.poses)
    if arguments.export:
        export_route(arguments, lake_map, route, sailed, model, reference, map_frame_map)
    if recorder is not None:
        _report_recording(recorder, arguments.bag)
    elif arguments.bag:
        record_run(arguments.bag, map_frame_map, route, model.speed_mps, sailed.poses)
    return 0


def record_run(path, map_frame_map, route, speed_mps, poses):
    """Write the run of ``route``, along ``poses``, as a rosbag2 recording; failing is an error."""
    from lake_coverage.run_bags import record_planned_run
    _report_recording(record_planned_run(path, map_frame_map, route, speed_mps, poses=poses),
                      path, ': the sliding boat along the path (--steer records the kinematic '
                      'boat, as the boat node sails by default)')


def _report_recording(recorder, path, of_what=''):
    """Print what a finished recording holds, and ``of_what``; a failed one is an error."""
    from lake_coverage.recording import RecordingError
    if recorder.failure is not None:
        raise RecordingError(recorder.failure)
    counts = recorder.counts
    print(f'recorded {sum(counts.values())} messages on {len(counts)} topics to {path}'
          f'{of_what}')


def steered_sail(arguments, lake_map, truth, boat, model, sensor_range, current):
    """``sail --steer``: the sail loop with sailed paths and the kinematic boat."""
    from lake_coverage.steered_sail import LOOK_EVERY_S, steer_with_replanning
    recording = None
    if arguments.bag:
        from lake_coverage.run_bags import SteeredSailRecording
        recording = SteeredSailRecording(arguments.bag, lake_map, LOOK_EVERY_S)
    result = steer_with_replanning(
        lake_map, truth, sensor_range, arguments.planner,
        tuple(arguments.start) if arguments.start else None, arguments.connectivity, boat,
        model, parse_lane_angle(arguments.lane_angle), arguments.sensor_fov,
        current, arguments.shore_pass, observer=recording, replan_lag_s=arguments.replan_lag)
    report = result.report()
    jumps = report['jumps_m']
    rows = [
        ('ended', report['ended'] + _no_margin_hint(
            report['ended'], boat.resolved(lake_map.resolution).safety_margin_m)),
        ('swept', f"{report['swept_coverage']:.2%} of the truth's reachable sweepable water by "
                  f"the tool along the track; cells: coverage {report['coverage']:.2%}, "
                  f"repetition {report['repetition_rate']:.2%}"),
        ('sailed', f"{report['length_m']:,.1f} m in {report['time_s']:,.1f} s of boat time "
                   f"(the first path's estimate: {report['estimated_time_s']:,.1f} s)"),
        ('cross-track', f"max {report['max_cross_track_m']:.3f} m, RMS "
                        f"{report['rms_cross_track_m']:.3f} m"),
        ('clearance', f"{report['lowest_clearance_m']:.3f} m from the truth's land at the least "
                      f"(the hull needs {report['half_hull_m']:g} m)"),
        ('found', f"{report['obstacle_cells_found']} obstacle cells, "
                  f"{report['water_cells_found']} water cells where the map had land"),
        ('replans', f"{report['replans']}, median latency "
                    + (f"{report['median_replan_latency_s']:.3f} s"
                       if report['median_replan_latency_s'] is not None else '-')
                    + (f' (the boat sails on {arguments.replan_lag:g} s of boat time before '
                       'it takes each)' if arguments.replan_lag else
                       ' (the boat waits for each)')),
        ('stops', f"{len(report['stops'])} before land"
                  + (f'; put on {len(jumps)} rests it could not join, up to {max(jumps):.1f} m '
                     'away' if jumps else '')
                  + (f"; {report['recovery_turns']} recovery turns on the spot"
                     if report['recovery_turns'] else '')),
    ]
    joins = report['joins']
    taken = [f'{joins[kind]} {words}' for kind, words in (
        ('first_pose', 'at their first pose'), ('on_the_way_it_came', 'on the way it came'),
        ('round_land', 'round land')) if joins[kind]]
    if joins['further_along']:
        taken.append(f"{joins['further_along']} further along ({joins['further_along_m']:.1f} m "
                     'of path left out, not sailed)')
    if taken:
        rows.insert(-1, ('joins', ', '.join(taken)))
    if report['pivots_it_cannot_make']:
        unable = report['pivots_it_cannot_make']
        rows.append(('warning', f'the boat turned on the spot at {unable} pivots of its paths, '
                                'which a boat that cannot pivot (--no-pivot) must turn some '
                                'other way (reversing, say)'))
    _report_sail(arguments, lake_map, result, rows, report, sensor_range,
                 {'steer': True, 'current': list(current),
                  'replan_lag_s': arguments.replan_lag},
                 f'steered with a {sensor_range:g} m sensor: swept '
                 f"{report['swept_coverage']:.1%}, {report['replans']} replans\n"
                 f"{report['length_m']:,.0f} m, {report['obstacle_cells_found']} obstacle "
                 'cells found')
    if recording is not None:
        _report_recording(recording.close(), arguments.bag)
    return 0


def _report_sail(arguments, lake_map, result, rows, report, sensor_range, extra, title):
    """
    Print a sail's rows; write its ``--json`` document and its ``--png`` picture, where asked.

    :param extra: the document's keys beside those every sail has (its figures ``report``,
        the track, the replans and the final visit counts).
    """
    print('\n'.join(f'{label:<14} {value}' for label, value in rows))
    if arguments.json:
        counts = result.visit_counts
        document = {'map': str(arguments.map), 'truth': str(arguments.truth), **extra,
                    'sensor_range_m': sensor_range, 'sensor_fov_deg': arguments.sensor_fov,
                    'metrics': report, 'planning': result.planning,
                    'track': {'frame': 'map', 'points': result.track.round(4).tolist()},
                    'replans': [replan.as_dict() for replan in result.replans],
                    'visit_counts': {'width': int(counts.shape[1]),
                                     'height': int(counts.shape[0]),
                                     'origin': list(result.grid.lake_map.origin),
                                     'cell_m': result.grid.lake_map.resolution,
                                     'data': counts.ravel().tolist()}}
        _write(arguments.json, json.dumps(document) + '\n')
    if arguments.png:
        from lake_coverage.render import draw_sail
        _ensure_folder(arguments.png)
        draw_sail(lake_map, result, arguments.png, title)


def command_obstacles(arguments):
    """Write a truth map: the map with seeded obstacles the boat will have to find."""
    from lake_coverage.maps import save_map
    from lake_coverage.obstacles import add_obstacles
    check_map_output(arguments.output)
    _ensure_folder(arguments.output)
    lake_map = load_map(arguments.map, arguments.max_map_cells)
    if arguments.output.exists() or arguments.output.with_suffix('.pgm').exists():
        raise PlanningInputError(f'{arguments.output} or its image exists; choose a new '
                                 'name (nothing is overwritten)')
    start = tuple(arguments.start) if arguments.start else None
    truth, obstacles = add_obstacles(lake_map, arguments.count, arguments.size, arguments.seed,
                                     start)
    save_map(truth, arguments.output)
    kinds = {}
    for obstacle in obstacles:
        kinds[obstacle.kind] = kinds.get(obstacle.kind, 0) + 1
    cells = sum(len(obstacle.cells) for obstacle in obstacles)
    made = ', '.join(f'{count} x {kind}' for kind, count in kinds.items())
    made = f' ({made})' if made else ''
    short = '' if len(obstacles) == arguments.count else \
        f' of the {arguments.count} asked for: no water was left for more'
    print(f'{len(obstacles)} obstacles{short}{made}: {cells} cells, '
          f'{cells * lake_map.resolution ** 2:,.1f} m2 of the water')
    print(f'wrote {arguments.output}')
    return 0


def command_sail(arguments):
    """Sail a map whose real lake is a truth map: sense, replan, and report what it did."""
    from lake_coverage.replanning import sail_with_replanning
    check_outputs(arguments.json, arguments.png)
    lake_map = load_map(arguments.map, arguments.max_map_cells)
    truth = load_map(arguments.truth, arguments.max_map_cells)
    if arguments.bag:
        from lake_coverage.recording import refuse_existing
        refuse_existing(arguments.bag)
    if not arguments.steer:
        for option, given in (('--no-pivot', not arguments.can_pivot),
                              ('--shore-pass', arguments.shore_pass),
                              ('--current', tuple(arguments.current) != (0.0, 0.0)),
                              ('--replan-lag', arguments.replan_lag != 0.0)):
            if given:
                raise LakeCoverageError(f'{option} does nothing with sail: it sails the '
                                        "route's cells, not a sailed path (add --steer)")
    if not (math.isfinite(arguments.replan_lag) and arguments.replan_lag >= 0.0):
        raise LakeCoverageError(f'--replan-lag must be a finite number of seconds of at least 0, '
                                f'got {arguments.replan_lag:g}')
    boat = BoatGeometry(arguments.tool_width, arguments.hull_width, arguments.safety_margin)
    from lake_coverage.steering import checked_current
    # As plan: the paths' turns are planned for the current they are to be sailed in.
    current = checked_current(arguments.current)
    model = BoatModel(arguments.speed, arguments.turn_radius, arguments.yaw_rate,
                      math.hypot(*current), arguments.can_pivot)
    model.resolved(boat.resolved(lake_map.resolution).tool_width_m)
    sensor_range = arguments.sensor_range if arguments.sensor_range is not None else \
        10 * lake_map.resolution
    if arguments.steer:
        return steered_sail(arguments, lake_map, truth, boat, model, sensor_range, current)
    result = sail_with_replanning(
        lake_map, truth, sensor_range, arguments.planner,
        tuple(arguments.start) if arguments.start else None, arguments.connectivity, boat,
        model, parse_lane_angle(arguments.lane_angle), arguments.sensor_fov, arguments.speed)
    report = result.report()
    rows = [
        ('coverage', f"{report['coverage']:.2%} of the truth's reachable sweepable water"),
        ('repetition', f"{report['repetition_rate']:.2%} on the coverage grid"),
        ('sailed', f"{report['length_m']:,.1f} m, estimated {report['estimated_time_s']:,.1f} s"),
        ('found', f"{report['obstacle_cells_found']} obstacle cells, "
                  f"{report['water_cells_found']} water cells where the map had land"),
        ('replans', f"{report['replans']}, median latency "
                    + (f"{report['median_replan_latency_s']:.3f} s"
                       if report['median_replan_latency_s'] is not None else '-')),
        ('safety', f"{report['truth_land_entries']} entries into the truth's land; "
                   f"{report['stops_at_unseen_obstacles']} stops before unseen obstacles"),
        ('unreachable', f"{report['unreachable_cells']} cells, {report['unreachable_m2']:,.1f} "
                        'm2 sealed off by what was found'),
    ]
    _report_sail(arguments, lake_map, result, rows, report, sensor_range, {},
                 f"sailed with a {sensor_range:g} m sensor: coverage {report['coverage']:.1%}, "
                 f"repetition {report['repetition_rate']:.1%}, {report['replans']} replans\n"
                 f"{report['length_m']:,.0f} m, {report['obstacle_cells_found']} obstacle cells "
                 'found')
    if arguments.bag:
        from lake_coverage.run_bags import record_sail
        _report_recording(record_sail(arguments.bag, lake_map, result, arguments.speed),
                          arguments.bag)
    return 0


def command_replay(arguments):
    """Draw the picture of a recorded run and print what the recording holds."""
    from lake_coverage.run_bags import replay_picture
    check_outputs(png_path=arguments.png)
    title, counts = replay_picture(arguments.recording, arguments.png)
    for topic, count in sorted(counts.items()):
        print(f'{topic:<32} {count:>7} messages')
    print(title.replace('\n', '; '))
    print(f'wrote {arguments.png}')
    return 0


def export_reference(arguments):
    """Return the map's GeoReference, once every ``--export`` name has a known format."""
    from lake_coverage import geo, missions
    for path in arguments.export:
        missions.export_format(path)
    missions.check_mission_options(arguments.max_deviation, arguments.acceptance_radius,
                                   arguments.max_items)
    reference = geo.load_geo_reference(arguments.map)
    if reference is None:
        raise LakeCoverageError(
            f'{arguments.map}: has no geographic reference '
            f'({geo.geo_reference_path(arguments.map)} is missing), so the route cannot be given '
            'in latitude and longitude; make the map with lake-coverage import')
    return reference


def export_route(arguments, lake_map, route, sailed, model, reference, map_frame_map):
    """
    Write the route in latitude and longitude to every ``--export`` file; print the mission.

    ``lake_map`` is the map the route was planned on (turned to the lanes), ``map_frame_map``
    the map as loaded, whose surveyed shoreline the picture draws.
    """
    from lake_coverage import geo, missions
    mission = missions.build_mission(sailed, lake_map, reference, arguments.max_deviation,
                                     arguments.acceptance_radius)
    properties = missions.route_properties(Path(arguments.map).stem, route, sailed, model,
                                           reference, mission)
    shoreline = geo.shore_lonlat(map_frame_map, reference)
    texts = missions.export_texts(arguments.export, mission, properties, model.speed_mps,
                                  arguments.max_items, shoreline)
    missions.write_texts(texts)
    print(format_mission(mission))
    for path in texts:
        print(f'{"exported":<18} {path}')


def format_mission(mission):
    """Return the table of the exported mission that ``plan --export`` prints."""
    shore = 'no surveyed shoreline beside the map' if mission.shore_clearance_m is None else (
        f'{mission.shore_clearance_m:.3f} m from the surveyed shoreline, legs '
        + ('inside the water' if mission.legs_in_water else 'NOT all inside the water'))
    rows = [
        ('mission', f'{mission.mission_items} items: home and {len(mission.waypoints_map)} '
                    f'waypoints, acceptance radius {mission.acceptance_radius_m:g} m'),
        ('thinning', f'legs at most {mission.max_deviation_m:g} m from the sailed path, split '
                     'further where a leg would come closer to land than the path'),
        ('mission clearance', f"{mission.lowest_clearance_m:.3f} m from the map's land (needs "
                              f'{mission.clearance_m:g} m); {shore}'),
        ('corner cuts', f'{mission.corner_clearance_m:.3f} m from land for an autopilot that '
                        f'turns {mission.acceptance_radius_m:g} m before each waypoint (the '
                        'acceptance radius)'),
    ]
    lines = [f'{label:<18} {value}' for label, value in rows]
    if not mission.corners_keep_clearance:
        lines.append(f'{"warning":<18} turning within the acceptance radius cuts corners '
                     f'closer to land than the clearance of {mission.clearance_m:g} m; '
                     f'--acceptance-radius {mission.keeping_radius_m:g} keeps it')
    if mission.shore_clearance_m is not None and \
            (mission.shore_clearance_m < mission.clearance_m or not mission.legs_in_water):
        lines.append(f'{"warning":<18} the legs come closer to the surveyed shoreline than the '
                     'clearance, or leave the water: check the map and its shoreline files')
    return '\n'.join(lines)


def command_import(arguments):
    """Rasterise a shoreline into a Nav2 map with its geo reference; print what was found."""
    from lake_coverage import geo
    where = None
    if arguments.no_go_where is not None:
        key, equals, value = arguments.no_go_where.partition('=')
        if not equals or not key:
            raise LakeCoverageError(f'--no-go-where must be KEY=VALUE, got '
                                    f'{arguments.no_go_where!r}')
        where = (key, value)
    check_map_output(arguments.output)
    shoreline = geo.read_shoreline(arguments.shoreline, arguments.no_go, where,
                                   arguments.source_crs)
    result = geo.import_shoreline(shoreline, arguments.resolution, arguments.crs,
                                  arguments.max_map_cells)
    written = geo.write_import(result, arguments.output)
    print(format_import(result))
    for path in written:
        print(f'{"wrote":<16} {path}')
    return 0


def format_import(result):
    """Return the table that ``import`` prints."""
    report = result.report()
    latitude, longitude = report['datum']
    rows = [
        ('shoreline', f'{report["source"]} ({report["source_crs"]})'),
        ('projected to', f'{report["crs"]}; map origin at ({latitude:.7f}, {longitude:.7f})'),
        ('grid', f'{report["width"]} x {report["height"]} = {report["cells"]:,} cells of '
                 f'{report["resolution_m"]:g} m; {report["water_cells"]:,} water cells'),
        ('water area', f'{report["geodesic_area_m2"] / 1e6:,.4f} km2 geodesic (WGS 84), '
                       f'{report["raster_area_m2"] / 1e6:,.4f} km2 in the raster '
                       f'({report["area_error"]:+.2%})'),
        ('islands', f'{report["islands"]}'
                    + ''.join(f'; {island.area_m2:,.0f} m2 ({island.land_cells} cells)'
                              for island in result.islands[:8])
                    + ('; ...' if len(result.islands) > 8 else '')),
        ('bodies of water', f'{report["water_bodies"]}'),
    ]
    lines = [f'{label:<16} {value}' for label, value in rows]
    lines += [f'{"warning":<16} {warning}' for warning in result.warnings]
    return '\n'.join(lines)


def command_planners(_arguments):
    """Print one line per registered planner."""
    width = max(len(name) for name in PLANNERS)
    for name, planner in sorted(PLANNERS.items()):
        default = ' (default)' if name == DEFAULT_PLANNER else ''
        print(f'{name:<{width}} {planner.summary}{default}')
    return 0


def default_paper_map():
    """Return the packaged paper lake: installed under share/, else in the source tree."""
    candidates = [Path(sys.prefix) / 'share' / 'lake_coverage' / 'config' / 'maps',
                  Path(__file__).resolve().parent.parent / 'config' / 'maps']
    for folder in candidates:
        if (folder / 'paper_lake.yaml').is_file():
            return folder / 'paper_lake.yaml'
    raise LakeCoverageError('cannot find paper_lake.yaml in '
                            + ' or '.join(str(folder) for folder in candidates)
                            + '; give it with --paper-map')


def command_bench(arguments):
    """Run the benchmark suite and print (and optionally write) its tables."""
    from lake_coverage import benchmark
    # Before a run of minutes, not after it.
    check_outputs(others=[arguments.markdown] if arguments.markdown else [])
    planners = arguments.planners or sorted(PLANNERS)
    unknown = [name for name in planners if name not in PLANNERS]
    if unknown:
        raise LakeCoverageError(f'unknown planner {unknown[0]!r}; known planners: '
                                f'{", ".join(sorted(PLANNERS))}')
    # Each mode's own options: one given to the other mode would be silently unused.
    given = {option: getattr(arguments, option.lstrip('-').replace('-', '_')) is not None
             for option in ('--repeat', '--baseline-repeat', '--paper-map', '--seeds',
                            '--current-speed')}
    # --obstacles sails cells, not curved paths, so a current would widen no turn there.
    unused = [option for option in (('--seeds',) if not arguments.obstacles else
                                    ('--repeat', '--baseline-repeat', '--paper-map',
                                     '--current-speed'))
              if given[option]]
    if arguments.steer and not arguments.obstacles:
        unused = ['--steer'] + unused
    if unused:
        raise LakeCoverageError(f'{unused[0]} does nothing '
                                + ('without --obstacles' if not arguments.obstacles else
                                   'with --obstacles'))
    arguments.repeat = 3 if arguments.repeat is None else arguments.repeat
    arguments.baseline_repeat = 1 if arguments.baseline_repeat is None else \
        arguments.baseline_repeat
    arguments.seeds = 3 if arguments.seeds is None else arguments.seeds
    for option, value in (('--repeat', arguments.repeat),
                          ('--baseline-repeat', arguments.baseline_repeat),
                          ('--seeds', arguments.seeds)):
        if value < 1:
            raise LakeCoverageError(f'{option} must be at least 1, got {value}')
    if arguments.png_dir is not None and not arguments.png_dir.is_dir():
        raise LakeCoverageError(f'{arguments.png_dir}: no such folder for --png-dir')
    sized = (arguments.tool_width, arguments.hull_width, arguments.safety_margin) != \
        (None, None, 0.0)
    boat = BoatGeometry(arguments.tool_width, arguments.hull_width, arguments.safety_margin)
    # Check the widths given before any lake is built; None stays the map's resolution.
    boat.resolved(1.0)
    model = BoatModel(arguments.speed, arguments.turn_radius, arguments.yaw_rate,
                      arguments.current_speed or 0.0, arguments.can_pivot)
    model.resolved(1.0)
    if arguments.obstacles:
        if arguments.planners is not None and len(planners) != 1:
            raise LakeCoverageError('--obstacles sails one planner; give one with --planners, '
                                    f'not {len(planners)}')
        if arguments.png_dir is not None:
            raise LakeCoverageError('--png-dir draws the planners on the suite; --obstacles '
                                    'draws nothing (use lake-coverage sail --png)')
        if parse_lane_angle(arguments.lane_angle) != 0:
            raise LakeCoverageError('--obstacles sails lanes along x, as its omniscient plans '
                                    f'do; --lane-angle {arguments.lane_angle} is not that')
        for option, given in (('--shore-pass', arguments.shore_pass),
                              ('--no-pivot', not arguments.can_pivot)):
            if given and not arguments.steer:
                raise LakeCoverageError(f'{option} does nothing with --obstacles: it sails the '
                                        "route's cells, not a sailed path (add --steer)")
        lakes = _bench_lakes(benchmark.suite(arguments.quick), arguments.lakes)
        return _bench_obstacles(arguments, benchmark, lakes, planners[0] if arguments.planners
                                else DEFAULT_PLANNER, boat if sized else None, model)
    lane_angle = parse_lane_angle(arguments.lane_angle)
    paper_map = arguments.paper_map or default_paper_map()
    lakes = _bench_lakes(benchmark.suite(arguments.quick, paper_map), arguments.lakes)
    keep = benchmark.DRAWN_NAMES if arguments.png_dir is not None else ()
    ours, baseline = DEFAULT_PLANNER, 'zigzag_turn'
    results = benchmark.run(lakes, planners, arguments.repeat,
                            progress=lambda line: print(line, file=sys.stderr, flush=True),
                            keep=keep, baseline_repeat=arguments.baseline_repeat,
                            boat=boat if sized else None, model=model, sail=(ours,),
                            lane_angle_deg=lane_angle, shore_pass=arguments.shore_pass)
    boat_line = (f'  The boat: tool {_width(arguments.tool_width)}, hull '
                 f'{_width(arguments.hull_width)}, safety margin {arguments.safety_margin:g} m; '
                 'every lake is planned on its coverage grid, and the grid sizes and cells '
                 'below are coverage cells.' if sized else '')
    sections = [
        f'Machine: {benchmark.machine()}.  Every planner at 8-connectivity.  Times are medians '
        f'of {arguments.repeat} runs ({arguments.baseline_repeat} for '
        f'{" and ".join(benchmark.BASELINES)}, which run only on grids of at most '
        f'{benchmark.BASELINE_MAX_CELLS:,} cells).  Peak RSS: a forked process planning the '
        'lake once, interpreter and map included.  Lanes: '
        + ('along x (--lane-angle 0)' if lane_angle == 0 else
           "auto on each lake (--lane-angle auto): the estimate's angle or, where that is "
           'turned and sails in more time per m2 swept, along x'
           if lane_angle is None else f'at {lane_angle:g} degrees (--lane-angle)')
        + "; every planner plans each lake on its lanes' grid (the \"lane angle (s)\" column: "
        'the estimate, the comparison and the map resampled on that grid, counted as '
        'planning).' + boat_line,
        '## Targets\n\n' + benchmark.targets_table(
            benchmark.targets(results, ours, baseline)),
        '## Every planner on every lake\n\n' + benchmark.results_table(results),
        '## Scaling\n\n' + benchmark.scaling_table(results),
        f'## {ours} against {baseline}\n\n' + benchmark.ratio_table(results, ours, baseline),
    ]
    if sized:
        sections.append(f'## What {ours} sweeps with this boat\n\n'
                        + benchmark.boat_table(results, ours))
    sailing = benchmark.sailing_targets(results)
    if sailing:
        sections.append(
            f'## The sailed path of {ours}\n\nThe boat model: {model.speed_mps:g} m/s, '
            f'turning radius {_radius(model.turn_radius_m)}, yaw rate {model.yaw_rate_dps:g} '
            'deg/s'
            + (f', paths held in a current of up to {model.current_mps:g} m/s (turns as '
               'wide as the boat holds in it, `BoatModel.path_turn_radius_m`)'
               if model.current_mps else '')
            + (', with the shore pass (--shore-pass: right round every shore, where the '
               'route first meets it)' if arguments.shore_pass else '')
            + (', a boat that cannot pivot (--no-pivot: lane ends cut short where no turn from '
               'a corner fits)' if not model.can_pivot else '')
            + ' (`sailing.sail_route`; times by `boat_model.estimated_time_s`).  "Time '
            'pivoting" and "swept pivoting" are of the same route sailed with radius 0; '
            + '"today\'s time" and "today\'s turning" are of today\'s route (issue 11\'s '
            "baseline: `--lane-angle 0`, the planner's own way, sailed with radius 0; "
            '`benchmark.todays_route`), with the same options otherwise; "tool '
            'reach" is the most any path that keeps the clearance can sweep '
            '(`sailing.tool_reach`).  Targets of issue 11:\n\n'
            + benchmark.targets_table(sailing) + '\n\n' + benchmark.sailing_table(results))
    text = '\n\n'.join(sections) + '\n'
    print(text, end='')
    if arguments.markdown:
        _write(arguments.markdown, text)
    if arguments.png_dir is not None:
        from lake_coverage.render import draw_route, route_title
        for result in results:
            if result.route is not None:
                draw_route(result.lake_map, result.route.cells,
                           arguments.png_dir / f'{result.lake}_{result.planner}.png',
                           f'{result.lake}: ' + route_title(result.route))
    return 0


def _bench_lakes(lakes, names):
    """Return the suite's (name, builder) pairs named by ``--lakes``, all when none are."""
    if names is None:
        return lakes
    known = [name for name, _ in lakes]
    unknown = [name for name in names if name not in known]
    if unknown:
        raise LakeCoverageError(f'unknown lake {unknown[0]!r} for --lakes; the lakes are '
                                f'{", ".join(known)}')
    return [(name, build) for name, build in lakes if name in names]


def _bench_obstacles(arguments, benchmark, lakes, planner, boat, model):
    """
    Sail the lakes among unseen obstacles (``bench --obstacles``) and print the tables.

    With ``--steer`` the kinematic boat sails the sailed paths (``steer_among_obstacles``).
    """
    def progress(line):
        print(line, file=sys.stderr, flush=True)

    if arguments.steer:
        sails = benchmark.steer_among_obstacles(lakes, arguments.seeds, planner, boat, model,
                                                arguments.shore_pass, progress=progress)
        how = ('.  The kinematic boat steers the sailed paths (lake_coverage.steered_sail, as '
               'sail --steer): the figures are of its track.')
        if (boat or BoatGeometry()).safety_margin_m == 0:
            how += ('  The boat has no safety margin: its paths run exactly half the hull from '
                    'land, so any tracking error there is contact; where pursuit would cut '
                    'inside it, the boat sails the path itself or turns on the spot to it, '
                    'and stops where neither keeps its hull off (give it --safety-margin).')
        checks, table = (benchmark.steered_obstacle_targets(sails),
                         benchmark.steered_obstacle_table(sails))
    else:
        sails = benchmark.sail_among_obstacles(lakes, arguments.seeds, planner, boat, model,
                                               progress=progress)
        how = ('; "omniscient" is the route planned on the truth from the same start.  '
               'Latency: from the observation to the new route.')
        checks, table = (benchmark.obstacle_sail_targets(sails),
                         benchmark.obstacle_sail_table(sails))
    counts = ', '.join(str(count) for count in benchmark.OBSTACLE_COUNTS)
    text = '\n\n'.join([
        f'Machine: {benchmark.machine()}.  {planner} sails each lake {arguments.seeds} '
        f'times, seed s with ({counts})[s % 3] obstacles of {benchmark.OBSTACLE_SIZE_M:g} m '
        'that its map does not show, with a sensor of '
        f'{benchmark.SENSOR_RANGE_M:g} m or {benchmark.SENSOR_RANGE_CELLS} cells, whichever '
        'is longer, and lanes along x' + how,
        '## Targets\n\n' + benchmark.targets_table(checks),
        '## Every sail\n\n' + table]) + '\n'
    print(text, end='')
    if arguments.markdown:
        _write(arguments.markdown, text)
    return 0


def _radius(metres):
    return 'half the tool width' if metres is None else f'{metres:g} m'


def _width(metres):
    return "the map's resolution" if metres is None else f'{metres:g} m'


def _ensure_folder(path):
    folder = Path(path).parent
    if not folder.is_dir():
        raise LakeCoverageError(f'{path}: folder {folder} does not exist')


def check_map_output(path):
    """
    Refuse a map to write (``import -o``, ``obstacles -o``) not named by its YAML.

    Its image is named beside the YAML: a name ending in .pgm was the image's too, and the
    YAML overwrote it.
    """
    if Path(path).suffix != '.yaml':
        raise LakeCoverageError(f'{path}: the map to write must end in .yaml')


def check_outputs(json_path=None, png_path=None, others=()):
    """
    Refuse, before any work is done, an output file the command could not write as named.

    Each must be in a folder that exists and must not be a folder itself; the picture's name
    must end in ``.png``, the format it is written in (matplotlib would otherwise write another
    format, or add ``.png`` to a name without a suffix).
    """
    if png_path is not None and Path(png_path).suffix.lower() != '.png':
        raise LakeCoverageError(f'{png_path}: --png writes a PNG picture; give a name ending '
                                'in .png')
    for path in (json_path, png_path, *others):
        if path is None:
            continue
        _ensure_folder(path)
        if Path(path).is_dir():
            raise LakeCoverageError(f'{path}: is a folder, not a file to write')


def _write(path, text):
    _ensure_folder(path)
    try:
        Path(path).write_text(text, encoding='utf-8')
    except OSError as error:
        raise LakeCoverageError(f'{path}: cannot write ({error.strerror})') from None


def add_route_arguments(parser):
    """Add --planner, --start, --connectivity and --lane-angle to a command's parser."""
    parser.add_argument('--planner', default=DEFAULT_PLANNER, choices=sorted(PLANNERS),
                        help=f'planner to use (default {DEFAULT_PLANNER})')
    parser.add_argument('--start', nargs=2, type=int, metavar=('X', 'Y'),
                        help='start cell: x = column from the left, y = row from the bottom; '
                             'default: the top-left cell of the largest body of water')
    parser.add_argument('--connectivity', type=int, choices=(4, 8),
                        help="neighbours per step (default: the planner's own)")
    parser.add_argument('--lane-angle', default='auto', metavar='auto|DEG',
                        help='angle of the lanes from the map x axis, degrees; 0 and 90 give '
                             'lanes along x and y; auto (the default): the angle of the least '
                             "estimated time.  It turns the lanes' grid: the planner may sweep "
                             'along either of its axes, and plan says when it does')


def add_max_map_cells_argument(parser, what='map image'):
    """Add --max-map-cells, the largest ``what`` a command reads or makes, to its parser."""
    parser.add_argument('--max-map-cells', type=int, default=DEFAULT_MAX_MAP_CELLS, metavar='N',
                        help=f'largest {what} accepted, width * height '
                             f'(default {DEFAULT_MAX_MAP_CELLS})')


def add_boat_arguments(parser):
    """Add --tool-width, --hull-width and --safety-margin (metres) to a command's parser."""
    parser.add_argument('--tool-width', type=float, metavar='M',
                        help='width the boat sweeps, metres: the lane spacing and the coverage '
                             "grid's cell (default: the map's resolution)")
    parser.add_argument('--hull-width', type=float, metavar='M',
                        help="the boat's hull width, metres (default: the map's resolution)")
    parser.add_argument('--safety-margin', type=float, default=0.0, metavar='M',
                        help='clearance from land beyond half the hull width, metres '
                             '(default 0)')


def add_boat_model_arguments(parser):
    """Add --speed, --turn-radius, --yaw-rate and --no-pivot (the boat model) to a parser."""
    parser.add_argument('--speed', type=float, default=DEFAULT_SPEED_MPS, metavar='M/S',
                        help=f'cruise speed, m/s (default {DEFAULT_SPEED_MPS:g})')
    parser.add_argument('--turn-radius', type=float, metavar='M',
                        help='minimum turning radius, metres; 0: the boat pivots on the spot '
                             '(default: half the tool width)')
    parser.add_argument('--yaw-rate', type=float, default=DEFAULT_YAW_RATE_DPS, metavar='DEG/S',
                        help=f'highest turn rate, degrees per second '
                             f'(default {DEFAULT_YAW_RATE_DPS:g})')
    parser.add_argument('--no-pivot', action='store_false', dest='can_pivot',
                        help='the boat cannot turn on the spot: where no turn from a corner '
                             'fits, the path cuts the lane end short on a curve, and pivots '
                             'only where no curve fits at all')


def add_shore_pass_argument(parser):
    """Add --shore-pass (the sailed path goes right round every shore) to a command's parser."""
    parser.add_argument('--shore-pass', action='store_true',
                        help='sail right round every shore of the covered water too, one cell '
                             'off land, where the route first meets it, pivoting on its convex '
                             'corners unless --no-pivot: the tool sweeps the water lane ends '
                             'leave along the shore, for more time (the sailed path only: '
                             '--json "path", exports)')


def build_parser():
    """Return the argument parser of ``lake-coverage``."""
    parser = argparse.ArgumentParser(
        prog=PROGRAM, description='Plan full-coverage routes for lake-cleaning boats.')
    commands = parser.add_subparsers(dest='command', required=True, metavar='COMMAND')

    plan = commands.add_parser('plan', help='plan a coverage route over a Nav2 map')
    plan.add_argument('map', type=Path, help='Nav2 map YAML (image beside it)')
    add_route_arguments(plan)
    add_boat_arguments(plan)
    add_boat_model_arguments(plan)
    add_shore_pass_argument(plan)
    plan.add_argument('--steer', action='store_true',
                      help='also sail the path with the kinematic boat (lake_coverage.steering) '
                           'and print what it did')
    plan.add_argument('--current', nargs=2, type=float, default=(0.0, 0.0),
                      metavar=('CX', 'CY'),
                      help='steady water current over the ground, m/s: the path turns wide '
                           'enough for the boat to hold it in that current at its speed, yaw '
                           'rate and radius (BoatModel.path_turn_radius_m), and --steer sails '
                           'in it')
    add_max_map_cells_argument(plan)
    plan.add_argument('--json', type=Path, metavar='OUT.json',
                      help='write planner, start, route cells and metrics as JSON')
    plan.add_argument('--png', type=Path, metavar='OUT.png',
                      help='draw the route coloured by visit count, as the paper does, and '
                           'the sailed path over it with its pivots circled')
    plan.add_argument('--export', type=Path, action='append', default=[], metavar='FILE',
                      help='write the route in latitude and longitude; the format comes from '
                           'the extension: .geojson, .gpx, .waypoints (QGC WPL 110), .plan '
                           '(QGroundControl), .png (a picture in longitude and latitude); '
                           'repeatable; needs a map made by import')
    plan.add_argument('--max-deviation', type=float, metavar='M',
                      help='mission waypoints: the farthest the legs may pass from the sailed '
                           'path, metres (default: a quarter of the tool width)')
    plan.add_argument('--acceptance-radius', type=float, metavar='M',
                      help='mission waypoints: acceptance radius written into each item '
                           '(default: the --max-deviation used)')
    plan.add_argument('--max-items', type=int, metavar='N',
                      help='refuse a .waypoints or .plan mission of more items than this '
                           '(home included)')
    plan.add_argument('--bag', type=Path, metavar='DIR',
                      help='write the run as a rosbag2 recording (MCAP) into this new '
                           'directory: the map, grid and path the nodes publish, and the boat '
                           'sailing the path at --speed (with --steer, the kinematic boat '
                           'steering it, with its odometry and cross-track error)')
    plan.set_defaults(handler=command_plan)

    obstacles = commands.add_parser(
        'obstacles', help='write a truth map: a map with seeded obstacles it does not show')
    obstacles.add_argument('map', type=Path, help='Nav2 map YAML')
    obstacles.add_argument('-o', '--output', type=Path, required=True, metavar='TRUTH.yaml',
                           help='the truth map to write (YAML and PGM); never overwritten')
    obstacles.add_argument('--count', type=int, required=True, metavar='N',
                           help='obstacles: moored boats, buoys and reed patches in turn')
    obstacles.add_argument('--size', type=float, required=True, metavar='M',
                           help="a moored boat's length, metres; buoys and reeds scale with it")
    obstacles.add_argument('--seed', type=int, default=0, metavar='S', help='random seed')
    obstacles.add_argument('--start', nargs=2, type=int, metavar=('X', 'Y'),
                           help='a map cell kept clear, so that the boat can set off')
    add_max_map_cells_argument(obstacles)
    obstacles.set_defaults(handler=command_obstacles)

    sail = commands.add_parser(
        'sail', help='sail a map whose real lake is a truth map: sense, replan, report')
    sail.add_argument('map', type=Path, help='the Nav2 map the boat is given')
    sail.add_argument('--truth', type=Path, required=True, metavar='TRUTH.yaml',
                      help='the real lake, on the same grid (lake-coverage obstacles)')
    add_route_arguments(sail)
    add_boat_arguments(sail)
    add_boat_model_arguments(sail)
    add_shore_pass_argument(sail)
    sail.add_argument('--steer', action='store_true',
                      help="sail the route's sailed path with the kinematic boat "
                           '(lake_coverage.steered_sail), as the planner and boat nodes do '
                           "with path_mode sailed and steer true: its hull off the truth's "
                           'land, each rest joined from where it is')
    sail.add_argument('--current', nargs=2, type=float, default=(0.0, 0.0),
                      metavar=('CX', 'CY'),
                      help='with --steer: steady water current over the ground, m/s')
    sail.add_argument('--replan-lag', type=float, default=0.0, metavar='S',
                      help='with --steer: boat seconds the boat sails on after each '
                           'observation before it takes the rest planned for it, as the boat '
                           'node does while the planner plans (default 0: it waits for each)')
    sail.add_argument('--sensor-range', type=float, metavar='M',
                      help="how far the boat sees, metres (default: 10 of the map's cells)")
    sail.add_argument('--sensor-fov', type=float, default=360.0, metavar='DEG',
                      help='field of view about the heading, degrees (default 360)')
    add_max_map_cells_argument(sail)
    sail.add_argument('--json', type=Path, metavar='OUT.json',
                      help='write the track, the replans, the visit counts and the figures')
    sail.add_argument('--png', type=Path, metavar='OUT.png',
                      help='draw the truth, the map, what was found, the track and the visits')
    sail.add_argument('--bag', type=Path, metavar='DIR',
                      help='write the sail as a rosbag2 recording (MCAP) into this new '
                           'directory: the map, the track as the path, the boat along it, its '
                           'visit counts and what it observed (with --steer: recorded as it '
                           'sails, each rest as the path, with the odometry)')
    sail.set_defaults(handler=command_sail)

    replay = commands.add_parser(
        'replay', help='redraw the picture of a run from its rosbag2 recording')
    replay.add_argument('recording', type=Path, metavar='DIR',
                        help="a rosbag2 directory (the boat's record_path, or plan --bag)")
    replay.add_argument('--png', type=Path, required=True, metavar='OUT.png',
                        help='the picture to write')
    replay.set_defaults(handler=command_replay)

    shoreline = commands.add_parser(
        'import', help='rasterise a shoreline (GeoJSON, KML, Shapefile, GeoPackage) into a '
                       'Nav2 map with its geographic reference')
    shoreline.add_argument('shoreline', type=Path, help='the lake: polygons, holes are islands')
    shoreline.add_argument('--resolution', type=float, required=True, metavar='M',
                           help='cell edge, metres')
    shoreline.add_argument('-o', '--output', type=Path, required=True, metavar='OUT.yaml',
                           help='the Nav2 map YAML to write; OUT.pgm, OUT.geo.yaml and '
                                'OUT.shore.geojson are written beside it')
    shoreline.add_argument('--crs', metavar='EPSG:N',
                           help='projected CRS in metres (default: the UTM zone of the lake)')
    shoreline.add_argument('--source-crs', metavar='CRS',
                           help='the CRS to read the files in, over what they declare: for a '
                                'file that declares none, or a wrong one (a GeoJSON file is '
                                'WGS 84 unless it says otherwise)')
    shoreline.add_argument('--no-go', type=Path, action='append', default=[], metavar='FILE',
                           help='polygons the boat must not enter (repeatable)')
    shoreline.add_argument('--no-go-where', metavar='KEY=VALUE',
                           help='features of the shoreline file whose property KEY is VALUE are '
                                'no-go zones')
    add_max_map_cells_argument(shoreline, 'grid')
    shoreline.set_defaults(handler=command_import)

    planners = commands.add_parser('planners', help='list the registered planners')
    planners.set_defaults(handler=command_planners)

    bench = commands.add_parser('bench', help='run every planner on the seeded lake suite')
    bench.add_argument('--quick', action='store_true',
                       help='only the small lakes and one scaling lake (what CI runs)')
    bench.add_argument('--planners', nargs='+', metavar='NAME',
                       help='planners to run (default: all; with --obstacles, the one to sail, '
                            f'default {DEFAULT_PLANNER})')
    bench.add_argument('--lakes', nargs='+', metavar='NAME',
                       help='only these lakes of the suite (default: all, or those of --quick)')
    bench.add_argument('--lane-angle', default='0', metavar='auto|DEG',
                       help="the lanes' angle from the map x axis, degrees, or auto (the angle "
                            'of the least estimated time on each lake); default 0, lanes along '
                            'x (--obstacles sails lanes along x)')
    add_shore_pass_argument(bench)
    bench.add_argument('--obstacles', action='store_true',
                       help='sail the lakes among obstacles their maps do not show, replanning, '
                            'against omniscient plans, instead of comparing the planners')
    bench.add_argument('--steer', action='store_true',
                       help='with --obstacles: sail the sailed paths with the kinematic boat, '
                            'as sail --steer (--shore-pass and --no-pivot then shape them)')
    bench.add_argument('--seeds', type=int, metavar='N',
                       help='with --obstacles: sails per lake, seed 0 to N-1 (default 3)')
    bench.add_argument('--repeat', type=int, metavar='N',
                       help='timed runs per planner and lake; medians are printed (default 3)')
    bench.add_argument('--baseline-repeat', type=int, metavar='N',
                       help="timed runs per lake of the paper's planners, which are slow "
                            '(default 1)')
    add_boat_arguments(bench)
    add_boat_model_arguments(bench)
    bench.add_argument('--current-speed', type=float, metavar='M/S',
                       help='strongest steady current, m/s, the sailed paths must be held in: '
                            'their turns are as wide as the boat holds in it '
                            "(BoatModel.path_turn_radius_m), as the planner node's current_mps "
                            '(default 0; not with --obstacles)')
    bench.add_argument('--markdown', type=Path, metavar='OUT.md',
                       help='also write the tables to this file')
    bench.add_argument('--png-dir', type=Path, metavar='DIR',
                       help='draw three representative lakes, planned by each planner')
    bench.add_argument('--paper-map', type=Path, metavar='MAP.yaml',
                       help='the paper lake (default: the packaged one)')
    bench.set_defaults(handler=command_bench)
    return parser


def main(argv=None):
    """Run the command line; bad input ends with one line on stderr and exit status 2."""
    arguments = build_parser().parse_args(argv)
    try:
        if getattr(arguments, 'max_map_cells', 1) < 1:
            raise LakeCoverageError(f'--max-map-cells must be a whole number of at least 1, '
                                    f'got {arguments.max_map_cells}')
        return arguments.handler(arguments)
    except LakeCoverageError as error:
        print(f'{PROGRAM}: error: {error}', file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # The reader stopped reading (``| head``): end quietly, as other commands do.  The
        # interpreter flushes stdout on exit, so that flush goes to /dev/null instead.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE


if __name__ == '__main__':
    sys.exit(main())
