"""
The boat's motion limits, and the one time model every printed time uses.

A path is a polyline of poses (x, y, yaw) in metres and radians.  Between two consecutive
poses the boat covers the distance ``L`` between them while its heading changes by ``dpsi``
(the wrapped difference of their yaws, at most pi).  Along the path its speed is at most
``speed_mps`` and at most the yaw rate times the radius of curvature ``L / dpsi``, so that piece
takes

    max(L / speed_mps, dpsi / yaw_rate)

seconds.  A pivot (two poses at one point) takes its angle divided by the yaw rate, which is the
same formula with ``L = 0``.  A straight run of length L takes L / speed_mps.

In a steady current of speed ``c`` a turn of radius ``R`` over the ground asks more of the boat
than in still water.  Through the water the boat moves at ``u = g t - c`` (``g`` its speed over
the ground along the path's tangent ``t``); where it runs downstream its speed through the
water is ``s = g - c`` and its heading turns at ``(s + c)**2 / (R s)``.  The boat holds the
turn when that is at most its yaw rate ``w`` and its turning radius through the water,
``R s**2 / (s + c)**2``, is at least its own radius ``r``:

    R >= (s + c)**2 / (s min(w, s / r)).

Over ``s`` from 0 to the cruise speed ``v`` the right side is least at
``s = min(v, max(w r, c))``, and that least ``R`` is the path's turning radius
(``BoatModel.path_turn_radius_m``).  Where ``w r >= v`` (a boat whose yaw rate lets it turn at
its radius at cruise speed) it is ``r (1 + c / v)**2``.  A boat slow to turn is not: the
default boat, 1.5 m/s, 30 deg/s and 1 m, turns at its radius at 0.52 m/s at most, and needs
2.47 m in 0.3 m/s, not the 1.44 m of that formula; on the demo lake among obstacles such a
boat was carried 1.77 m outside a loop of 1.47 m with the current behind it.  The estimated
time is that of still water.
"""

from dataclasses import asdict, dataclass
import math

from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import wrap_angle
import numpy as np

#: Defaults of the boat model (issue 11): cruise speed, m/s, and highest turn rate, deg/s.
DEFAULT_SPEED_MPS = 1.5
DEFAULT_YAW_RATE_DPS = 30.0


@dataclass(frozen=True)
class BoatModel:
    """
    The boat's motion limits.

    :ivar speed_mps: cruise speed, m/s.
    :ivar turn_radius_m: minimum turning radius, m; 0 means the boat pivots on the spot; None
        means half the tool width (``resolved``).
    :ivar yaw_rate_dps: highest turn rate, degrees per second.
    :ivar current_mps: the strongest steady current the path must be sailable in, m/s over the
        ground; 0 is still water.  The path turns no tighter than ``path_turn_radius_m``.
    :ivar can_pivot: whether a boat with a turning radius may still turn on the spot where no
        curve fits.  False: the path turns such corners on a curve that begins or ends short of
        them (``sailing``), and pivots only where none does.  A radius of 0 needs True.
    """

    speed_mps: float = DEFAULT_SPEED_MPS
    turn_radius_m: object = None
    yaw_rate_dps: float = DEFAULT_YAW_RATE_DPS
    current_mps: float = 0.0
    can_pivot: bool = True

    def resolved(self, tool_width_m):
        """
        Return a BoatModel with the turning radius a number (half ``tool_width_m`` by default).

        :raises PlanningInputError: naming the parameter, for a speed or yaw rate that is not a
            positive finite number, a radius that is negative or not finite, or a current that
            is negative, not finite or not slower than the speed, or a boat that cannot pivot
            with a radius of 0.
        """
        for name, unit in (('speed_mps', 'm/s'), ('yaw_rate_dps', 'deg/s')):
            value = getattr(self, name)
            if not _is_number(value) or not value > 0:
                raise PlanningInputError(
                    f'{_LABELS[name]} must be a positive number of {unit}, got {value!r}')
        radius = self.turn_radius_m
        if radius is None:
            radius = tool_width_m / 2.0
        if not _is_number(radius) or not radius >= 0:
            raise PlanningInputError(f'{_LABELS["turn_radius_m"]} must be a number of metres, '
                                     f'0 or more, got {radius!r}')
        current = self.current_mps
        if not _is_number(current) or not 0 <= current < self.speed_mps:
            raise PlanningInputError(
                f'{_LABELS["current_mps"]} must be a number of m/s from 0 up to, not including, '
                f'the speed ({self.speed_mps:g} m/s): a boat no faster than the current cannot '
                f'hold its line upstream; got {current!r}')
        if not isinstance(self.can_pivot, bool):
            raise PlanningInputError(f'{_LABELS["can_pivot"]} must be true or false, '
                                     f'got {self.can_pivot!r}')
        if not self.can_pivot and radius == 0:
            raise PlanningInputError(
                f'{_LABELS["can_pivot"]} is false, but the {_LABELS["turn_radius_m"]} is 0: a '
                f'boat with no turning radius turns only on the spot')
        return BoatModel(float(self.speed_mps), float(radius), float(self.yaw_rate_dps),
                         float(current), self.can_pivot)

    @property
    def path_turn_radius_m(self):
        """
        Return the tightest radius the path may turn at, m: the turning radius in still water.

        In a current it is the least ``R = (s + c)**2 / (s min(w, s / r))`` over the speeds
        ``s`` through the water up to cruise speed, at ``s = min(v, max(w r, c))`` (the
        module's docstring says why); where ``w r >= v`` that is ``r (1 + c / v)**2``.  A boat
        that pivots (radius 0) turns on the spot, in a current too.  Call on a ``resolved``
        model.
        """
        radius, current, speed = self.turn_radius_m, self.current_mps, self.speed_mps
        if radius <= 0 or current <= 0:
            return radius
        yaw_rate = self.yaw_rate_rps
        water = min(speed, max(yaw_rate * radius, current))
        return (water + current) ** 2 / (water * min(yaw_rate, water / radius))

    @property
    def yaw_rate_rps(self):
        """Highest turn rate, radians per second."""
        return math.radians(self.yaw_rate_dps)

    def as_dict(self):
        """Return the model as a plain dictionary (for JSON)."""
        return asdict(self)


_LABELS = {'speed_mps': 'speed (speed_mps)', 'turn_radius_m': 'turning radius (turn_radius_m)',
           'yaw_rate_dps': 'yaw rate (yaw_rate_dps)', 'current_mps': 'current (current_mps)',
           'can_pivot': 'pivoting (can_pivot)'}


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and \
        math.isfinite(value)


def piece_lengths_and_turns(poses):
    """
    Return the length (m) and the heading change (rad, 0..pi) of each piece of a pose path.

    :param poses: float array (N, 3) of x, y, yaw.
    :returns: two arrays of N - 1 values.
    """
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    steps = np.diff(poses, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    turns = np.abs(wrap_angle(steps[:, 2]))
    return lengths, turns


#: A piece whose heading turns by less than this, radians, is straight.
STRAIGHT_TURN_RAD = 1e-9


def turn_radii_m(poses):
    """
    Return the radius of curvature (m) of each curved piece of a pose path, in path order.

    A piece of length ``L > 0`` whose heading turns by ``dpsi`` is the arc of radius
    ``L / (2 sin(dpsi / 2))`` through its two poses.  Straight pieces and pivots have none.

    :param poses: float array (N, 3) of x, y, yaw.
    """
    lengths, turns = piece_lengths_and_turns(poses)
    curved = (lengths > 0) & (turns > STRAIGHT_TURN_RAD)
    return lengths[curved] / (2.0 * np.sin(turns[curved] / 2.0))


def pivot_pieces(poses):
    """
    Return the indices of the pieces of a pose path that turn on the spot: its pivots.

    A pivot is two poses at one point whose headings differ (``turn_radii_m``'s curved pieces
    are the turning pieces with a length).

    :param poses: float array (N, 3) of x, y, yaw.
    """
    lengths, turns = piece_lengths_and_turns(poses)
    return np.flatnonzero((lengths == 0) & (turns > STRAIGHT_TURN_RAD))


def path_turn_radius_in_m(model, current_mps):
    """
    Return the tightest turn (m) the boat of a resolved ``model`` holds in a current, or inf.

    That is ``BoatModel.path_turn_radius_m`` in that current (the module's docstring); a
    current as fast as the boat or faster leaves it no turn it holds downstream.
    """
    if not current_mps < model.speed_mps:
        return math.inf
    return BoatModel(model.speed_mps, model.turn_radius_m, model.yaw_rate_dps,
                     float(current_mps), model.can_pivot).path_turn_radius_m


def piece_times(poses, model):
    """Return the seconds each piece of a pose path takes under the time model."""
    lengths, turns = piece_lengths_and_turns(poses)
    return np.maximum(lengths / model.speed_mps, turns / model.yaw_rate_rps)


def estimated_time_s(poses, model):
    """Return the time (s) the boat of ``model`` takes to sail a pose path; see the module."""
    return float(piece_times(poses, model).sum())


def time_floor_s(sweepable_m2, tool_width_m, model):
    """
    Return the physical floor on a coverage mission's time, seconds.

    No route sweeps faster than the tool's width times the cruise speed, in m² per second.
    """
    return float(sweepable_m2) / (float(tool_width_m) * model.speed_mps)


def lane_worth_cells(model, tool_width_m):
    """
    Return what one more lane costs ``model``'s boat, in cells of the tool's width sailed.

    A lane ends in a come-about onto the next: half a turn, which takes at least pi / yaw rate
    and at least a half circle of the path's turning radius at cruise speed.  Over a cell's
    time at cruise speed (tool width / speed), less the one cell the come-about crosses to the
    next lane (a route's length counts it already), that is the price of a lane in revisits:
    8 for the default boat (6 s over 0.67 s, less one).  Call on a ``resolved`` model.
    """
    come_about_s = max(math.pi / model.yaw_rate_rps,
                       math.pi * model.path_turn_radius_m / model.speed_mps)
    return max(0.0, come_about_s * model.speed_mps / float(tool_width_m) - 1.0)
