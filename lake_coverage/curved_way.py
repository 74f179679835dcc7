"""
A way of bounded curvature through the water, for a boat that cannot turn on the spot.

A boat that cannot pivot joins a new path by the shortest Dubins curve to its first pose.
Where land cuts that curve (a rest that starts behind the boat, in water too narrow to come
about in), ``curved_way`` searches for a way it can sail: a Hybrid A* search (Dolgov, Thrun,
Montemerlo and Diebel, 2008).  From the boat's pose it sails short pieces of one length,
``step_m``: an arc of the turning radius to the left or the right, or a straight.  A pose is
not expanded twice in one cell of the search's lattice (``step_m`` / 1.5 square, and
``HEADINGS`` headings).  The poses are taken in order of the length sailed plus the shortest
Dubins curve to the goal (a curve of that radius with no land in its way: no way there is
shorter), and from the first and every ``TRY_GOAL_EVERY``-th the Dubins curve to the goal is
tried; the first that keeps clear ends the way.

Everything is in map metres and radians.  No ROS.
"""

import heapq
import math

from lake_coverage.geometry import wrap_angle
import numpy as np
from ompl import base as ompl_base

#: Headings of the search's lattice: a pose is expanded once per cell and per 10 degrees.
HEADINGS = 36
#: The most poses expanded: 2,000 took 0.22 to 0.38 s for the default boat and a goal walled
#: in on a 60 x 44 m lake, and the slowest of 200 random searches on a small rocky lake up to
#: 0.50 s (``tools/curved_way_cost.py``, six runs); the boat node's callback waits for it.
MOST_EXPANDED = 2000
#: The Dubins curve to the goal is tried from the first pose expanded and every this many
#: after it: the trial is most of an expansion's time.
TRY_GOAL_EVERY = 4


def curved_way(begin, end, radius_m, step_m, spacing_m, clearance_m, land_distance_m,
               needed_m, limit_m, most_expanded=MOST_EXPANDED):
    """
    Return poses (K x 3) of a way from ``begin`` to ``end`` that turns no tighter than a radius.

    :param begin: (x, y, yaw) where the boat is; ``end`` the pose to reach.  The way's first
        and last poses are exactly these.
    :param radius_m: the tightest turn, metres; the way's arcs are of this radius.
    :param step_m: the length of each piece the search sails, metres.
    :param spacing_m: the most the poses are apart along an arc, metres.
    :param clearance_m: ``clearance_m(points, within_m)``: the distance (m) from the polyline
        through ``points`` (K x 2) to land, exact, or at least ``within_m`` when further.
    :param land_distance_m: ``land_distance_m(x, y)``: at most the distance from (x, y) to
        land.  A piece shorter than that less what it must keep is clear without measuring.
    :param needed_m: (straight, turning): what a straight piece and one that turns keep from
        land, metres.  The Dubins curves at the end keep the turning figure.
    :param limit_m: the longest way, metres.
    :param most_expanded: the most poses expanded.
    :return: the poses, at most ``spacing_m`` apart on arcs, or None: no clear way of at most
        ``limit_m`` was found among ``most_expanded`` poses.
    """
    from lake_coverage.sailing import dubins_poses
    straight_m, turning_m = needed_m
    space = ompl_base.DubinsStateSpace(float(radius_m))
    goal = space.allocState()
    goal.setXY(float(end[0]), float(end[1]))
    goal.setYaw(float(end[2]))
    state = space.allocState()

    def estimate(pose):
        state.setXY(float(pose[0]), float(pose[1]))
        state.setYaw(float(pose[2]))
        return space.distance(state, goal)

    pieces = [(turn, _piece(turn, radius_m, step_m, spacing_m)) for turn in (1, 0, -1)]
    cell_m = step_m / 1.5
    start = tuple(float(value) for value in begin)
    # Each pose reached: (pose, the index of the one before, the piece's poses to it, the
    # length sailed to it).
    found = [(start, None, None, 0.0)]
    queue = [(estimate(start), 0)]
    expanded = set()
    while queue and len(expanded) < most_expanded:
        total_m, index = heapq.heappop(queue)
        if total_m > limit_m:
            return None
        pose, _, _, sailed_m = found[index]
        key = (round(pose[0] / cell_m), round(pose[1] / cell_m),
               round(pose[2] / (2 * math.pi / HEADINGS)) % HEADINGS)
        if key in expanded:
            continue
        expanded.add(key)
        curve = dubins_poses(radius_m, pose, end, spacing_m, limit_m - sailed_m + 1e-9) \
            if (len(expanded) - 1) % TRY_GOAL_EVERY == 0 else None
        if curve is not None and clearance_m(curve[:, :2], turning_m) >= turning_m - 1e-9:
            return _way(found, index, curve)
        x, y, yaw = pose
        distance_m = land_distance_m(x, y)
        rotation = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
        for turn, piece in pieces:
            points = piece[:, :2] @ rotation.T + (x, y)
            kept_m = turning_m if turn else straight_m
            # No point of the piece is further than its length from where it starts.
            if distance_m < kept_m + step_m and clearance_m(
                    np.vstack([(x, y), points]), kept_m) < kept_m - 1e-9:
                continue
            poses = np.column_stack([points, wrap_angle(piece[:, 2] + yaw)])
            reached = tuple(float(value) for value in poses[-1])
            found.append((reached, index, poses, sailed_m + step_m))
            heapq.heappush(queue, (sailed_m + step_m + estimate(reached), len(found) - 1))
    return None


def _piece(turn, radius_m, step_m, spacing_m):
    """
    Return the poses (K x 3) of one piece from (0, 0, 0), its start left out.

    ``turn`` is 1 (an arc to the left of ``radius_m``), 0 (a straight: its end alone) or -1
    (to the right); the piece is ``step_m`` long, its arc's poses at most ``spacing_m`` apart.
    """
    if turn == 0:
        return np.array([[step_m, 0.0, 0.0]])
    along = np.linspace(0.0, step_m, max(1, math.ceil(step_m / spacing_m)) + 1)[1:]
    angles = along / radius_m
    return np.column_stack([radius_m * np.sin(angles), turn * radius_m * (1.0 - np.cos(angles)),
                            turn * angles])


def _way(found, index, curve):
    """Return the poses from the search's start through pose ``index`` and along ``curve``."""
    pieces = [curve[1:]]
    while found[index][1] is not None:
        pieces.append(found[index][2])
        index = found[index][1]
    pieces.append(np.array([found[index][0]]))
    return np.vstack(pieces[::-1])
