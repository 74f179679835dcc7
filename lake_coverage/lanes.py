"""
Lanes at any angle: the map resampled on a grid turned by the lane angle, and the angle chosen.

The stage between the map and the coverage grid.  The planners sweep lanes along their grid's x
axis; ``aligned_map`` returns the lake on a grid turned by ``angle`` (its origin's yaw), so the
same planners sweep lanes at that angle in the map frame, and coverage and repetition are
counted on a coverage grid aligned with the lanes.  A turned grid's cell is water when its
centre lies on a water cell of the map; its ``shore`` is the map's own water (the union of the
water cells' squares, or the map's surveyed shoreline), so the clearance is still kept from the
map's land, measured exactly (``shore.shore_safe``, ``sailing.LandClearance``).

``choose_angle`` estimates the mission time of the lanes at every candidate angle from the
map's safe water sampled at the tool width, and keeps the fastest.
"""

from dataclasses import dataclass
import math

from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry, build_coverage_grid, inflate_obstacles
from lake_coverage.errors import PlanningCancelled, PlanningInputError
from lake_coverage.geometry import grid_to_map, map_to_grid, points_to_cells
from lake_coverage.maps import FREE, LakeMap, OCCUPIED
import numpy as np
import shapely

#: The angles ``choose_angle`` tries, degrees: every 5 degrees of a half turn.
CANDIDATE_ANGLES_DEG = tuple(range(0, 180, 5))
#: The first round samples at most this many points per angle: on a large map, rows further
#: apart than the tool width, and the lanes counted scaled up to the tool width.
SAMPLES_PER_ANGLE = 250_000
#: The second round measures each shortlisted turned angle on its own coverage grid on maps of
#: at most this many cells; on larger maps their first round stands.  There a turned angle
#: took 2.65 s to measure on 4,000,000 cells, about as long as planning the lake, and what it
#: sees shrinks with the lake: on the benchmark's maps of more than 1,000,000 cells the two
#: rounds' time per square metre of a turned angle differed by at most 0.71 %, against the
#: TURN_GAIN a turned angle must win by (up to 6.8 % on the small lakes).
MEASURED_MAX_CELLS = 1_000_000
#: A turned grid loses and gains cells along the shore: turn only for a clear gain, this
#: share of the best axis-aligned estimate.
TURN_GAIN = 0.03
#: ... and only when it keeps this share of the best axis-aligned angle's sweepable area: the
#: turned grid's cells must keep the clearance from the map's stair-stepped land.
AREA_KEPT = 0.97


def _turn_deg(angle_deg):
    """
    Return the angle less whole turns, exactly (``math.fmod``): the same turn, in (-360, 360).

    A float of 1e20 degrees is a whole number, so it passed for a whole number of quarter
    turns, and its radians are rounded by more than a turn: reduced first, it is 280 degrees.
    """
    return math.fmod(angle_deg, 360.0)


def _axis_quarter_turns(angle_deg):
    """Return k when the angle is k quarter turns (0, 90, 180, 270 degrees), else None."""
    quarters = _turn_deg(angle_deg) / 90.0
    return int(round(quarters)) % 4 if abs(quarters - round(quarters)) < 1e-9 else None


def _turned_axes(shape, resolution, angle_deg):
    """
    Return (u, v, along, across): the turned grid's axes, and the map's corners on them.

    ``u`` and ``v`` are the unit x and y axes of a grid turned by ``angle_deg``, in the map's
    grid metres; ``along`` and ``across`` the coordinates on them of the four corners of a map
    of ``shape`` [height, width] cells.
    """
    height, width = shape
    theta = math.radians(_turn_deg(angle_deg))
    u = np.array([math.cos(theta), math.sin(theta)])
    v = np.array([-math.sin(theta), math.cos(theta)])
    corners = np.array([[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]]) * resolution
    return u, v, corners @ u, corners @ v


def _turned_grid(lake_map, angle_deg, shift_cells):
    """
    Return ``(u, v, along, across, shift, corner)`` of ``aligned_map``'s turned grid.

    ``_turned_axes``, on whole cells for a quarter turn (its corner a corner of the map); the
    shift in cells (0 for a quarter turn); and the turned grid's corner in the map's grid metres.
    """
    resolution = lake_map.resolution
    u, v, along, across = _turned_axes(lake_map.occupancy.shape, resolution, angle_deg)
    quarter_turns = _axis_quarter_turns(angle_deg)
    if quarter_turns is not None:
        # Whole cells: the turned grid's corner is a corner of the map, its size the map's.
        along, across = np.round(along / resolution) * resolution, \
            np.round(across / resolution) * resolution
    shift = 0 if quarter_turns is not None else int(shift_cells)
    corner = along.min() * u + (across.min() - shift * resolution) * v
    return u, v, along, across, shift, corner


def _aligned_origin(lake_map, angle_deg, shift_cells):
    """Return the origin (x, y, yaw) of ``aligned_map(lake_map, angle_deg, shift_cells)``."""
    if _axis_quarter_turns(angle_deg) == 0:
        return tuple(float(value) for value in lake_map.origin)
    *_, corner = _turned_grid(lake_map, angle_deg, shift_cells)
    origin_x, origin_y = grid_to_map(corner[None, :], lake_map.origin)[0]
    return (float(origin_x), float(origin_y),
            float(lake_map.origin[2] + math.radians(_turn_deg(angle_deg))))


def aligned_map(lake_map, angle_deg, shift_cells=0):
    """
    Return the LakeMap of ``lake_map`` on a grid whose x axis runs at ``angle_deg`` in the map.

    Angle 0 is the map itself.  A quarter turn maps cells onto cells exactly; any other angle
    samples the map at the turned cells' centres and keeps the map's water (its water squares,
    within its ``shore`` if it has one) as the turned map's ``shore``.  ``shift_cells`` moves a
    turned grid that many cells across the lanes, so that the coverage grid laid from its
    origin puts its lanes elsewhere (``choose_angle`` tries each).
    """
    if not math.isfinite(angle_deg):
        raise PlanningInputError(f'the lane angle must be a finite number of degrees, '
                                 f'got {angle_deg!r}')
    quarter_turns = _axis_quarter_turns(angle_deg)
    if quarter_turns == 0:
        return lake_map
    resolution = lake_map.resolution
    height, width = lake_map.occupancy.shape
    u, v, along, across, shift, corner = _turned_grid(lake_map, angle_deg, shift_cells)
    new_width = int(math.ceil((along.max() - along.min()) / resolution - 1e-9))
    new_height = int(math.ceil((across.max() - across.min()) / resolution - 1e-9)) + shift
    if quarter_turns is not None:
        # The turned grid's cells are the map's, turned: sampling them would find the same.
        occupancy = np.ascontiguousarray(np.rot90(lake_map.occupancy, quarter_turns))
    else:
        # Each turned cell's centre, corner + (column + 1/2) res u + (row + 1/2) res v, one
        # coordinate at a time over the grid (broadcast from its row and column).
        along_m = ((np.arange(new_width) + 0.5) * resolution)[None, :]
        across_m = ((np.arange(new_height) + 0.5) * resolution)[:, None]
        xs = np.floor((corner[0] + along_m * u[0] + across_m * v[0]) / resolution)
        ys = np.floor((corner[1] + along_m * u[1] + across_m * v[1]) / resolution)
        inside = (xs >= 0) & (xs < width) & (ys >= 0) & (ys < height)
        occupancy = np.full((new_height, new_width), OCCUPIED, dtype=np.int8)
        occupancy[inside] = lake_map.occupancy[ys[inside].astype(np.int64),
                                               xs[inside].astype(np.int64)]
    origin = _aligned_origin(lake_map, angle_deg, shift_cells)
    if quarter_turns is not None and lake_map.shore is None:
        return LakeMap(occupancy, resolution, origin)
    water = map_water(lake_map)
    # The map's water, from the map's grid metres to the turned grid's.
    turned = shapely.transform(water, lambda xy: map_to_grid(
        grid_to_map(xy, lake_map.origin), origin))
    return LakeMap(np.where(occupancy == FREE, FREE, OCCUPIED).astype(np.int8), resolution,
                   origin, turned)


def lane_grid_of(lake_map, origin):
    """
    Return ``(angle_deg, shift_cells)``: what ``aligned_map`` of ``lake_map`` has ``origin``.

    ``origin`` (x, y, yaw) is that of a grid laid over ``lake_map`` on lanes: a coverage grid
    the planner published, say.  The angle is the yaw between the two, in degrees; the shift is
    the whole number of cells that puts ``aligned_map``'s origin there.  None when no shift of
    at most the map's size does, to a micrometre.
    """
    angle_deg = math.degrees(float(origin[2]) - float(lake_map.origin[2]))
    resolution = lake_map.resolution
    shape = lake_map.occupancy.shape
    (corner_x, corner_y), = map_to_grid([origin[:2]], lake_map.origin)
    shift = 0
    if _axis_quarter_turns(angle_deg) is None:
        _, v, _, across = _turned_axes(shape, resolution, angle_deg)
        shift = int(round((across.min() - (corner_x * v[0] + corner_y * v[1])) / resolution))
    if not 0 <= shift <= max(shape):
        return None
    aligned = _aligned_origin(lake_map, angle_deg, shift)
    if math.hypot(aligned[0] - origin[0], aligned[1] - origin[1]) > 1e-6:
        return None
    return angle_deg, shift


def navigable_on_grid_of(grid_map, lake_map, other_map, boat):
    """
    Return bool [y, x] over ``grid_map``: the cells navigable on ``other_map`` for ``boat``.

    ``grid_map`` is a coverage grid laid over ``lake_map`` on lanes for ``boat`` (a
    BoatGeometry), as the planner publishes it; ``other_map`` is a map on ``lake_map``'s grid
    (the real lake, say).  The result is the navigable cells of ``other_map``'s coverage grid
    on the same lanes.  None when ``lake_map``'s own coverage grid for ``boat`` on those lanes
    is not ``grid_map`` (another boat, a map with a shoreline ``grid_map`` was not laid over,
    lanes ``lane_grid_of`` cannot recover): then the answer is not known.
    """
    lanes = lane_grid_of(lake_map, grid_map.origin)
    if lanes is None or other_map.occupancy.shape != lake_map.occupancy.shape:
        return None
    try:
        planned = build_coverage_grid(aligned_map(lake_map, *lanes), boat)
        if planned.navigable.shape != grid_map.occupancy.shape or \
                not np.array_equal(planned.navigable, grid_map.water):
            return None
        return build_coverage_grid(aligned_map(other_map, *lanes), boat).navigable
    except PlanningInputError:
        return None


def water_polygon(water, resolution):
    """Return the union of the squares of the water cells, in grid metres, as a polygon."""
    water = np.asarray(water, dtype=bool)
    # One box per run of water cells along a row: far fewer boxes than cells.
    padded = np.pad(water, ((0, 0), (1, 1)), constant_values=False).astype(np.int8)
    changes = np.diff(padded, axis=1)
    rows, starts = np.nonzero(changes == 1)
    _, ends = np.nonzero(changes == -1)
    boxes = shapely.box(starts * resolution, rows * resolution, ends * resolution,
                        (rows + 1) * resolution)
    return shapely.union_all(boxes)


def map_water(lake_map):
    """
    Return a LakeMap's water as a shapely geometry in grid metres.

    That is the union of its water squares, within its surveyed shoreline when it has one:
    land is then both the land cells and everything outside the shoreline.
    """
    water = water_polygon(lake_map.water, lake_map.resolution)
    if lake_map.shore is not None:
        water = shapely.intersection(water, lake_map.shore)
    return water


def aligned_start(lake_map, aligned, cell):
    """
    Return the cell of ``aligned`` that holds the centre of ``lake_map``'s cell, or None.

    :raises PlanningInputError: when that cell of the turned grid is not water (the map cell
        is water, but the turned cell over its centre takes its water from a land cell).
    """
    if cell is None or aligned is lake_map:
        return cell
    centre = grid_to_map((np.array([cell], dtype=np.float64) + 0.5) * lake_map.resolution,
                         lake_map.origin)
    (x, y), = points_to_cells(centre, aligned).tolist()
    if not (0 <= x < aligned.width and 0 <= y < aligned.height and aligned.water[y, x]):
        raise PlanningInputError(f'start {tuple(cell)} falls on cell ({x}, {y}) of the grid '
                                 'turned to the lane angle, which is not water; move the start '
                                 'or choose another --lane-angle')
    return x, y


@dataclass(frozen=True)
class AngleEstimate:
    """
    The estimated sweep of one lane angle.

    :ivar lanes: runs of sweepable cells along the lanes, one turn each.
    :ivar length_m: the lanes' length.
    :ivar area_m2: the sweepable area, the tool width times ``length_m``.
    :ivar time_s: the lanes' length at the cruise speed plus one turn per lane.
    :ivar on_grid: True when measured on the turned coverage grid itself, False when on the
        map's safe water sampled at the tool width (the first, cheap round).
    :ivar shift_cells: the grid's shift across the lanes (``aligned_map``).
    """

    angle_deg: float
    lanes: int
    length_m: float
    area_m2: float
    time_s: float
    on_grid: bool
    shift_cells: int = 0

    @property
    def seconds_per_m2(self):
        """Return the time per square metre swept (infinite when nothing is sweepable)."""
        return self.time_s / self.area_m2 if self.area_m2 > 0 else math.inf


def route_lanes(cells):
    """
    Return (the grid axis a route's lanes run along, 0 for x or 90 for y; how many runs).

    Measured from the route's cells: the axis of more single steps along it is the lanes'
    (the other axis's steps are the lane changes), and each maximal run of steps along it
    counts one lane.  A planner may sweep along either axis of the lanes' grid: the planners
    choose by their own cost (``cell_boustrophedon`` counts revisits and lanes), not by the
    angle's estimate.  (0, 0) for a route of fewer than two cells.

    :param cells: int array (N, 2) of (x, y) cells in route order.
    """
    steps = np.diff(np.asarray(cells, dtype=np.int64).reshape(-1, 2), axis=0)
    along_x = (steps[:, 1] == 0) & (steps[:, 0] != 0)
    along_y = (steps[:, 0] == 0) & (steps[:, 1] != 0)
    along, axis = (along_y, 90) if along_y.sum() > along_x.sum() else (along_x, 0)
    if not along.any():
        return 0, 0
    starts = along & ~np.concatenate([[False], along[:-1]])
    return axis, int(starts.sum())


def _lanes_of(rows_of_cells):
    """Return the number of runs of True along the rows of a bool grid."""
    padded = np.pad(rows_of_cells, ((0, 0), (1, 0)), constant_values=False).astype(np.int8)
    return int((np.diff(padded, axis=1) == 1).sum())


def _estimate(angle_deg, sweepable, tool_width_m, turn_time_s, speed_mps, on_grid, shift=0):
    lanes = _lanes_of(sweepable)
    length = float(sweepable.sum()) * tool_width_m
    return AngleEstimate(float(angle_deg), lanes, length, length * tool_width_m,
                         length / speed_mps + lanes * turn_time_s, on_grid, shift)


def sampled_estimate(safe, resolution, tool_width_m, angle_deg, turn_time_s, speed_mps):
    """
    Return the cheap AngleEstimate of ``angle_deg``: the map's safe water, sampled.

    The safe water (map cells whose centre keeps the clearance) is sampled at the centres of a
    grid of tool-width cells turned by the angle (coarser on a large map: ``SAMPLES_PER_ANGLE``);
    each run of safe samples along a row is one lane.
    """
    height, width = safe.shape
    u, v, along, across = _turned_axes(safe.shape, resolution, angle_deg)
    spacing = max(tool_width_m, math.sqrt((along.max() - along.min())
                                          * (across.max() - across.min()) / SAMPLES_PER_ANGLE))
    columns = np.arange(along.min() + spacing / 2.0, along.max(), spacing)
    rows = np.arange(across.min() + spacing / 2.0, across.max(), spacing)
    points = columns[None, :, None] * u + rows[:, None, None] * v
    cells = np.floor(points / resolution).astype(np.int64)
    inside = (cells[..., 0] >= 0) & (cells[..., 0] < width) & (cells[..., 1] >= 0) \
        & (cells[..., 1] < height)
    sampled = np.zeros(inside.shape, dtype=bool)
    sampled[inside] = safe[cells[..., 1][inside], cells[..., 0][inside]]
    # Rows ``spacing`` apart stand for spacing / tool width lanes each, of spacing-long cells.
    scale = spacing / tool_width_m
    lanes = int(round(_lanes_of(sampled) * scale))
    length = float(sampled.sum()) * spacing * scale
    return AngleEstimate(float(angle_deg), lanes, length, length * tool_width_m,
                         length / speed_mps + lanes * turn_time_s, False)


def choose_angle(lake_map, boat=None, model=None, candidates=CANDIDATE_ANGLES_DEG,
                 shortlist=3, should_stop=None):
    """
    Return (the chosen AngleEstimate, [every AngleEstimate]) of the fastest lanes.

    Two rounds.  Every candidate is first estimated on the map's safe water sampled at the
    tool width (``sampled_estimate``); 0 and 90 degrees and, on maps of at most
    ``MEASURED_MAX_CELLS``, the ``shortlist`` fastest turned angles are then measured on their
    own coverage grids (``build_coverage_grid`` of ``aligned_map``), which see what turning
    loses along the shore.  (A larger map with a surveyed shoreline keeps the first round for
    0 and 90 degrees too: their grids measure the clearance from it, which takes seconds.)
    Of those, the least time per square metre swept wins, but a turned angle only when it
    sweeps at least ``AREA_KEPT`` of the best axis angle's area and beats its time per square
    metre by ``TURN_GAIN``.  A lane turn is taken as a half circle at the
    path's turning radius, or two quarter pivots at the yaw rate, whichever is slower.  The
    turned angles are not measured when the best axis angle's turns add less than
    ``TURN_GAIN`` to its sweep's time: then no turned angle can win, whatever its lanes.
    """
    boat = (boat or BoatGeometry()).resolved(lake_map.resolution)
    model = (model or BoatModel()).resolved(boat.tool_width_m)
    if boat.tool_width_m > min(lake_map.width, lake_map.height) * lake_map.resolution:
        # A tool cell, a square the tool's width, fits in the map at no angle, so no grid has
        # water to measure.  The grids turned by an angle would not even be made: each is
        # tried shifted by up to three quarters of a tool cell, and so grows by that.
        nothing = _estimate(0.0, np.zeros((1, 1), dtype=bool), boat.tool_width_m, 0.0,
                            model.speed_mps, False)
        return nothing, [nothing]
    safe = inflate_obstacles(lake_map.water, boat.clearance_m / lake_map.resolution)
    turn_time = max(math.pi * model.path_turn_radius_m / model.speed_mps,
                    math.pi / model.yaw_rate_rps)

    def check():
        if should_stop is not None and should_stop():
            raise PlanningCancelled('lane angle abandoned')
    sampled = []
    for angle in candidates:
        check()
        sampled.append(sampled_estimate(safe, lake_map.resolution, boat.tool_width_m, angle,
                                        turn_time, model.speed_mps))
    turned = sorted((estimate for estimate in sampled
                     if _axis_quarter_turns(estimate.angle_deg) is None),
                    key=lambda estimate: (estimate.seconds_per_m2, estimate.angle_deg))
    measured = {}
    ratio = max(1, int(round(boat.tool_width_m / lake_map.resolution)))

    def measure(angle):
        # A turned grid is tried at up to four shifts across the lanes: where the outermost
        # lanes fall against the shore decides what they sweep.
        shifts = [0] if _axis_quarter_turns(angle) is not None else \
            sorted({ratio * k // 4 for k in range(4)})
        for shift in shifts:
            check()
            try:
                grid = build_coverage_grid(aligned_map(lake_map, angle, shift), boat)
            except PlanningInputError:
                continue
            estimate = _estimate(angle, grid.navigable, boat.tool_width_m, turn_time,
                                 model.speed_mps, True, shift)
            if angle not in measured or (estimate.seconds_per_m2, -estimate.area_m2) < \
                    (measured[angle].seconds_per_m2, -measured[angle].area_m2):
                measured[angle] = estimate
    large = lake_map.width * lake_map.height > MEASURED_MAX_CELLS
    if large and lake_map.shore is not None:
        # Each grid measures its cells' clearance from the surveyed shoreline exactly, which
        # takes seconds on a large lake (2 s a grid on the 9.4M cells of make geo-bench).
        measured.update((estimate.angle_deg, estimate) for estimate in sampled
                        if estimate.angle_deg in (0.0, 90.0))
    else:
        # Else the axis angles' grids are the map's own cells, turned: cheap on any map.
        measure(0.0)
        measure(90.0)
    axis = [measured[angle] for angle in (0.0, 90.0) if angle in measured]
    # No estimate's time per square metre is below the sweep's own, 1 / (speed x tool width):
    # its lanes' turns only add to it.  When the best axis angle is within TURN_GAIN of that,
    # no turned angle can win, so none is measured (on the largest lakes each takes seconds).
    floor = 1.0 / (model.speed_mps * boat.tool_width_m)
    if axis and min(estimate.seconds_per_m2 for estimate in axis) * (1.0 - TURN_GAIN) > floor:
        if large:
            measured.update((estimate.angle_deg, estimate) for estimate in turned[:shortlist])
        else:
            for estimate in turned[:shortlist]:
                measure(estimate.angle_deg)
    if not axis:
        return _estimate(0.0, np.zeros((1, 1), dtype=bool), boat.tool_width_m, turn_time,
                         model.speed_mps, False), sampled
    best_axis = min(axis, key=lambda estimate: (estimate.seconds_per_m2, estimate.angle_deg))
    best = best_axis
    for estimate in measured.values():
        if estimate.area_m2 >= AREA_KEPT * best_axis.area_m2 and estimate.seconds_per_m2 < \
                min(best.seconds_per_m2, best_axis.seconds_per_m2 * (1.0 - TURN_GAIN)):
            best = estimate
    return best, sampled + list(measured.values())


def is_quarter_turn(angle_deg):
    """Tell whether lanes at ``angle_deg`` run along the map's x or y axis (k x 90 degrees)."""
    return _axis_quarter_turns(angle_deg) is not None


def axis_sweepable_m2(lake_map, boat=None):
    """
    Return the water, square metres, that lanes along x can sweep: the yardstick of a turn.

    That is the navigable cells of the map's own coverage grid (``build_coverage_grid``), every
    piece of water counted (``SweepAreas.navigable_m2``): the measure ``choose_angle`` compares a
    turned angle's grid by (``AREA_KEPT``).  0 when no coverage grid can be built for the boat.
    """
    try:
        return build_coverage_grid(lake_map, boat).areas.navigable_m2
    except PlanningInputError:
        return 0.0


def parse_lane_angle(text):
    """
    Return the lane angle of ``--lane-angle``: None for ``auto``, else degrees.

    :raises PlanningInputError: for text that is neither ``auto`` nor a finite number.
    """
    if str(text).strip().lower() == 'auto':
        return None
    try:
        angle = float(text)
    except ValueError:
        angle = math.nan
    if not math.isfinite(angle):
        raise PlanningInputError(f'--lane-angle must be auto or a number of degrees, got '
                                 f'{text!r}')
    return angle


def align_lanes(lake_map, lane_angle_deg, boat=None, model=None, should_stop=None):
    """
    Return (the map on the lanes' grid, the lane angle in degrees, its AngleEstimate or None).

    :param lane_angle_deg: degrees, or None to choose it (``choose_angle``).
    :param should_stop: passed to ``choose_angle``.
    """
    if lane_angle_deg is None:
        chosen, _ = choose_angle(lake_map, boat, model, should_stop=should_stop)
        return aligned_map(lake_map, chosen.angle_deg, chosen.shift_cells), \
            chosen.angle_deg, chosen
    return aligned_map(lake_map, lane_angle_deg), float(lane_angle_deg), None
