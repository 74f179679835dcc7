"""The seed paper's section 7 planner: zigzag with make_turn before falling back to A*."""

from lake_coverage.planners.zigzag import ZigzagPlanner
from lake_coverage.search import step_is_allowed


class ZigzagTurnPlanner(ZigzagPlanner):
    """
    Zigzag lanes that turn around an obstacle along the neighbouring lane (make_turn).

    At an obstacle the boat first tries to slip around it: step into the lane above or below,
    run along it beside the obstacle and step back into its own lane just behind it.  With 8
    neighbours those side steps are diagonal, as in the paper's optimised route.  Of the two
    sides it prefers the one whose cells are still uncovered, then the side of the lanes still to
    sweep.  Only when neither side is open (a dead end) does it plan an A* detour as ``zigzag``
    does.  Unlike the paper's published route, it never slips between two obstacles that touch
    at a corner.
    """

    name = 'zigzag_turn'
    summary = 'paper section 7: zigzag with make_turn around obstacles, A* only at dead ends'
    default_connectivity = 8

    def _pass_obstacle(self, sweep):
        target = sweep.first_water_behind_obstacle()
        candidates = []
        for side in (sweep.dy, -sweep.dy):
            path = self._make_turn(sweep, target, side)
            if path is not None:
                fresh = sum(sweep.is_uncovered(x, y) for x, y in path[1:])
                candidates.append((-fresh, len(candidates), path))
        if not candidates:
            super()._pass_obstacle(sweep)
            return
        sweep.follow(min(candidates)[2])

    @staticmethod
    def _make_turn(sweep, target, side):
        """Return the path around the obstacle along lane ``y + side``, or None if it is shut."""
        x, y, dx = sweep.x, sweep.y, sweep.dx
        side_lane = y + side
        if not 0 <= side_lane < sweep.height:
            return None
        beside = list(range(x + dx, target[0], dx))
        if sweep.connectivity == 4:
            beside = [x] + beside + [target[0]]
        path = [(x, y)] + [(column, side_lane) for column in beside] + [target]
        for (x0, y0), (x1, y1) in zip(path, path[1:]):
            if not step_is_allowed(sweep.reachable, x0, y0, x1 - x0, y1 - y0):
                return None
        return path
