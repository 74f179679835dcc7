"""
The benchmark: a suite of seeded lakes, every planner on each, and the tables that compare them.

Everything printed is measured on the routes of this run: metrics by ``route.measure_route``,
the forced minimum by ``bounds.forced_revisits``, planning time as the median of repeated runs
(``RouteMetrics.planning_time_s``: the planner alone, without loading or measuring), and peak
memory as the resident-set high-water mark of a forked process that runs one whole
``plan_coverage`` (interpreter, libraries and the lake map included, so it over-counts what
planning itself needs).  The default planner's routes are also sailed by the boat model
(``sailing.sail_route``), and the sailed paths get a table and targets of their own.
"""

from dataclasses import dataclass, field, replace
import multiprocessing
import os
import platform
import resource
import statistics
import time

from lake_coverage.boat_model import BoatModel, estimated_time_s
from lake_coverage.bounds import forced_revisits
from lake_coverage.coverage_grid import BoatGeometry, build_coverage_grid, require_sweepable
from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import cell_centres, points_to_cells
from lake_coverage.lanes import align_lanes
from lake_coverage.maps import load_map
from lake_coverage.obstacles import add_obstacles
from lake_coverage.planners import DEFAULT_PLANNER
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import default_start, prepare_problem
from lake_coverage.replanning import sail_with_replanning
from lake_coverage.sailed_plan import plan_and_sail, TODAYS_WAY
from lake_coverage.sailing import format_figure, sail_route, smooth_route
from lake_coverage.steered_sail import steer_with_replanning
from lake_coverage.synthetic import generate_rough_lake


@dataclass(frozen=True)
class LakeSpec:
    """One lake of the suite: a name, and the arguments of ``generate_rough_lake``."""

    name: str
    width: int
    height: int
    seed: int
    features: dict = field(default_factory=dict)

    def build(self):
        """Return the LakeMap (the same for the same spec, every time)."""
        return generate_rough_lake(self.width, self.height, self.seed, **self.features)


def _spec(name, width, height, seed, **features):
    return LakeSpec(name, width, height, seed, features)


#: The scaling lakes: one shape at four sizes.
SCALING = {'islands': 8, 'rocks': 12, 'arms': 2, 'channels': 2}

#: The full suite (the paper lake is added by ``suite``).  Seeds are fixed.
SUITE = (
    _spec('pond-50', 50, 50, 101, islands=0),
    _spec('rocky-pond-50', 50, 50, 102, islands=1, rocks=3),
    _spec('bay-64', 64, 64, 103, islands=1, arms=1),
    _spec('tall-pond-40x90', 40, 90, 124, islands=1, rocks=1),
    _spec('channel-80', 80, 80, 104, islands=1, channels=2),
    _spec('bays-90', 90, 90, 125, islands=0, arms=2, ragged=0.8),
    _spec('islands-100', 100, 100, 105, islands=4, rocks=4),
    _spec('smooth-120', 120, 120, 106, islands=2, ragged=0.1, roughness=0.2),
    _spec('ragged-128', 128, 128, 107, islands=2, ragged=1.0),
    _spec('rocky-150', 150, 150, 126, islands=2, rocks=20),
    _spec('reservoir-160', 160, 160, 108, islands=2, arms=3),
    _spec('channels-200', 200, 200, 110, islands=3, channels=3),
    _spec('islands-20-240', 240, 240, 111, islands=20, rocks=10),
    _spec('scale-250', 250, 250, 200, **SCALING),
    _spec('rocky-300x260', 300, 260, 112, islands=4, rocks=30),
    _spec('reservoir-320', 320, 320, 113, islands=3, arms=5, channels=1),
    _spec('long-thin-400x40', 400, 40, 109, islands=1, rocks=2),
    _spec('wide-480x240', 480, 240, 114, islands=6, arms=2),
    _spec('scale-500', 500, 500, 200, **SCALING),
    _spec('islands-20-600', 600, 600, 115, islands=20, rocks=20),
    _spec('ragged-640', 640, 640, 116, islands=5, ragged=1.0),
    _spec('reservoir-800', 800, 800, 118, islands=4, arms=6, channels=2),
    _spec('channels-900', 900, 900, 119, islands=6, channels=3),
    _spec('scale-1000', 1000, 1000, 200, **SCALING),
    _spec('smooth-1200', 1200, 1200, 120, islands=8, ragged=0.2),
    _spec('islands-20-1400', 1400, 1400, 121, islands=20, rocks=40),
    _spec('long-thin-1600x120', 1600, 120, 117, islands=4, rocks=10),
    _spec('million-1600', 1600, 1600, 127, islands=10, rocks=20, arms=2, channels=2),
    _spec('reservoir-1600', 1600, 1600, 122, islands=10, arms=6, channels=3),
    _spec('scale-2000', 2000, 2000, 200, **SCALING),
    _spec('ragged-2000', 2000, 2000, 123, islands=12, rocks=40, arms=3, channels=3,
          ragged=1.0),
)

#: The lakes of ``--quick`` (what CI runs): the small ones and one scaling lake.
QUICK_NAMES = ('paper', 'pond-50', 'rocky-pond-50', 'bay-64', 'channel-80', 'islands-100',
               'ragged-128', 'reservoir-160', 'channels-200', 'scale-250')

#: Lakes drawn by ``lake-coverage bench --png-dir``: three kinds of lake.
DRAWN_NAMES = ('islands-100', 'reservoir-160', 'rocky-300x260')

#: The lakes the scaling table reads, by side length.
SCALING_NAMES = ('scale-250', 'scale-500', 'scale-1000', 'scale-2000')

PAPER = 'paper'


def suite(quick=False, paper_map=None):
    """
    Return the suite as a list of (name, LakeMap builder) pairs: the paper lake, then SUITE.

    :param paper_map: path of the paper lake's YAML (the packaged one is used by the CLI).
    """
    lakes = []
    if paper_map is not None:
        lakes.append((PAPER, lambda: load_map(paper_map)))
    for spec in SUITE:
        lakes.append((spec.name, spec.build))
    if quick:
        lakes = [(name, build) for name, build in lakes if name in QUICK_NAMES]
    return lakes


@dataclass
class Result:
    """One planner on one lake."""

    lake: str
    width: int
    height: int
    planner: str
    reachable: int
    forced: int
    metrics: object
    times_s: list
    peak_bytes: int
    lake_map: object = None
    route: object = None
    #: SweepReport of the first run, and the map-preparation times of every run (seconds).
    sweep: object = None
    preparation_s: list = field(default_factory=list)
    #: The route sailed by the boat model (``sailing.SailedPath``, which times itself), and the
    #: same route sailed by a boat that pivots (radius 0); for the planners in ``run``'s
    #: ``sail``.
    sailed: object = None
    pivoting: object = None
    #: The lanes' angle from the map's x axis, degrees (``lanes.align_lanes``).
    lane_angle_deg: float = 0.0
    #: Seconds spent on the lanes' angle: the estimate (auto), the map resampled on the lanes'
    #: grid, and any second angle planned to compare (``SailedPlan.angle_time_s``).
    angle_time_s: float = 0.0
    #: Peak resident memory, bytes, of planning the lake and smoothing its route in one forked
    #: process (``peak_memory``); for the planners in ``run``'s ``sail``, else None.
    smoothing_peak_bytes: int = None
    #: Today's route of the same planner and boat, issue 11's baseline (``TodaysRoute``); for
    #: the planners in ``run``'s ``sail``, else None.
    today: object = None

    @property
    def time_s(self):
        """Median planning time, seconds."""
        return statistics.median(self.times_s)

    @property
    def excess(self):
        """Repetition above the forced minimum: (revisits - forced) / distinct cells."""
        distinct = self.metrics.distinct_cells
        return (self.metrics.revisits - self.forced) / distinct if distinct else 0.0


@dataclass(frozen=True)
class TodaysRoute:
    """
    The figures of today's route on a lake, issue 11's baseline (``--lane-angle 0``, pivoting).

    That is the planner's own route on the map's own grid (lanes along x or y, as the planner
    chooses them, at its own price of a lane), sailed by a boat that pivots.

    :ivar route_turning_deg: the route's total turning angle (``RouteMetrics``), degrees.
    :ivar pivoting_time_s: the estimated time of its path sailed with radius 0, seconds.
    """

    route_turning_deg: float
    pivoting_time_s: float


def pivoting_model(model):
    """Return ``model`` for a boat that pivots on the spot: radius 0."""
    return replace(model, turn_radius_m=0.0, can_pivot=True)


def todays_route(lake_map, planner, connectivity, boat, model, shore_pass):
    """
    Return the TodaysRoute of a lake: planned on the map itself and sailed pivoting.

    :param lake_map: the lake on its own grid (lane angle 0).
    :param model: the ``boat_model.BoatModel`` of the run; it is sailed with radius 0.
    """
    route = plan_coverage(lake_map, planner, None, connectivity, boat=boat)
    path = smooth_route(route, lake_map, pivoting_model(model), shore_pass)
    return TodaysRoute(route.metrics.turning_angle_deg, estimated_time_s(path.poses, path.model))


#: The paper's planners run only on grids of at most this many cells: at 2000 x 2000,
#: zigzag_turn had not finished after 15 minutes (see the README).
BASELINE_MAX_CELLS = 1_000_000
BASELINES = ('zigzag', 'zigzag_turn')


def run(lakes, planners, repeat=3, connectivity=8, progress=None, keep=(), baseline_repeat=1,
        boat=None, model=None, sail=(), lane_angle_deg=0.0, shore_pass=False):
    """
    Plan every lake with every planner and measure it.

    The paper's planners (``BASELINES``) are left out on coverage grids over
    ``BASELINE_MAX_CELLS`` cells.  With a ``boat`` (``coverage_grid.BoatGeometry``) every lake is
    planned on its coverage grid; a lake with no water sweepable by that boat is left out, and
    ``progress`` says so.

    :param lakes: (name, builder) pairs from ``suite``.
    :param planners: registry names.
    :param repeat: timed runs per lake of the other planners; the median is reported.
    :param baseline_repeat: timed runs per lake of the paper's planners (they are slow).
    :param progress: optional callable given one line of text per finished plan.
    :param keep: names of lakes whose maps and routes to keep on the results (for drawing).
    :param model: the ``boat_model.BoatModel`` to sail the routes of the planners in ``sail``
        with (``sailing.sail_route``); None for the default model.
    :param lane_angle_deg: the lanes' angle, degrees, or None for auto on each lake, as the
        first planner of ``sail`` keeps it (``sailed_plan.plan_and_sail``), with the price of a
        lane it kept (``SailedPlan.lane_worth``); 0 is lanes along x.
        Every planner plans the lake on the lanes' grid.
    :param shore_pass: sail the routes of ``sail`` with the shore pass (``sailing.sail_route``),
        both boats and today's route, and choose an auto angle with it.
    :returns: a list of Result; those of the planners in ``sail`` with today's route
        (``Result.today``), planned again unless the kept way is ``TODAYS_WAY``.
    """
    results = []
    for name, build in lakes:
        try:
            if lane_angle_deg is None:
                # The angle is that which auto keeps for the sailed planner: planned and
                # sailed at the estimate's angle and, if that is turned, along x too.  The kept
                # route is measured below with the others, so not here.
                own_map = build()
                chosen = plan_and_sail(own_map, None, sail[0] if sail else DEFAULT_PLANNER,
                                       lambda grid_map: None, connectivity, boat, model,
                                       measure=False, shore_pass=shore_pass)
                lake_map, angle = chosen.lanes_map, chosen.angle_deg
                along_lanes, lane_worth = chosen.along_lanes, chosen.lane_worth
                angle_s = chosen.angle_time_s
            else:
                along_lanes, lane_worth = False, None
                own_map = build()
                began = time.perf_counter()
                lake_map, angle, _ = align_lanes(own_map, lane_angle_deg, boat, model)
                angle_s = time.perf_counter() - began
            grid = build_coverage_grid(lake_map, boat)
            require_sweepable(grid, lake_map.water)
            navigable = grid.navigable
            problem = prepare_problem(navigable, None, connectivity)
        except PlanningInputError as error:
            if progress is not None:
                progress(f'{name}: left out: {error}')
            continue
        forced = forced_revisits(problem.reachable, connectivity)
        reachable = int(problem.reachable.sum())
        height, width = navigable.shape
        for planner in planners:
            baseline = planner in BASELINES
            if baseline and width * height > BASELINE_MAX_CELLS:
                continue
            smoothing = (model or BoatModel(), shore_pass) if planner in sail else None
            peak, smoothing_peak = peak_memory(lake_map, planner, connectivity, boat,
                                               along_lanes, smoothing, lane_worth)
            routes = [plan_coverage(lake_map, planner, None, connectivity, boat=boat,
                                    lanes_along_x=along_lanes, lane_worth=lane_worth)
                      for _ in range(baseline_repeat if baseline else repeat)]
            times = [route.metrics.planning_time_s for route in routes]
            route = routes[0]
            result = Result(name, width, height, planner, reachable, forced, route.metrics,
                            times, peak, sweep=route.sweep,
                            preparation_s=[route.preparation_time_s for route in routes],
                            lane_angle_deg=angle,
                            angle_time_s=angle_s if planner in sail else 0.0,
                            smoothing_peak_bytes=smoothing_peak)
            if planner in sail:
                # Only the figures are kept: the poses and cells of every lake would swell this
                # process, and with it the peak memory measured in the processes it forks.
                result.sailed, result.pivoting = (
                    replace(sail_route(route, lake_map, sailing_model, shore_pass), poses=None,
                            cells=None)
                    for sailing_model in (model or BoatModel(),
                                          pivoting_model(model or BoatModel())))
                result.today = (
                    TodaysRoute(route.metrics.turning_angle_deg,
                                result.pivoting.estimated_time_s)
                    if (angle, along_lanes, lane_worth) == TODAYS_WAY else
                    todays_route(own_map, planner, connectivity, boat, model or BoatModel(),
                                 shore_pass))
            if name in keep:
                result.lake_map, result.route = lake_map, route
            results.append(result)
            if progress is not None:
                progress(f'{name} {planner}: {result.metrics.repetition_rate:.2%} repetition, '
                         f'{result.time_s:.3f} s, {peak / 2 ** 20:,.0f} MiB')
    return results


def peak_memory(lake_map, planner, connectivity, boat=None, lanes_along_x=False,
                smoothing=None, lane_worth=None):
    """
    Return (planning, smoothing): peak resident memory, bytes, of a process that plans once.

    The child is forked, so it starts with this process's memory (the interpreter, the
    libraries, the map): the figures are upper bounds on what planning needs.

    :param smoothing: None, or (``boat_model.BoatModel``, shore_pass) for the child to make
        the route's sailed path as well (``sailing.smooth_route``) and report its peak after
        that; the second figure is None without it.
    """
    context = multiprocessing.get_context('fork')
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_plan_and_report, args=(
        send, lake_map, planner, connectivity, boat, lanes_along_x, smoothing, lane_worth))
    child.start()
    send.close()
    try:
        peaks = receive.recv()
    except EOFError:
        raise RuntimeError(f'planning {planner} in a child process failed '
                           f'(exit code {child.exitcode})') from None
    finally:
        child.join()
    return peaks


def _plan_and_report(send, lake_map, planner, connectivity, boat, lanes_along_x, smoothing,
                     lane_worth):
    route = plan_coverage(lake_map, planner, None, connectivity, boat=boat,
                          lanes_along_x=lanes_along_x, lane_worth=lane_worth)
    # ru_maxrss is in KiB on Linux.
    planning_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    smoothing_peak = None
    if smoothing is not None:
        smooth_route(route, lake_map, *smoothing)
        smoothing_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    send.send((planning_peak, smoothing_peak))
    send.close()


def _table(header, rows):
    """Return a Markdown table."""
    lines = ['| ' + ' | '.join(header) + ' |',
             '|' + '|'.join('---' for _ in header) + '|']
    lines.extend('| ' + ' | '.join(str(value) for value in row) + ' |' for row in rows)
    return '\n'.join(lines)


def results_table(results):
    """Per planner and lake: every figure of the route."""
    rows = []
    for result in results:
        metrics = result.metrics
        rows.append([
            result.lake, f'{result.width}x{result.height}', result.planner,
            f'{result.reachable:,}', f'{metrics.coverage:.2%}',
            f'{metrics.repetition_rate:.2%}', f'{result.forced:,}', f'{result.excess:.2%}',
            f'{metrics.path_length_m:,.0f}', f'{metrics.turns:,}',
            f'{metrics.turning_angle_deg:,.0f}', f'{result.time_s:.3f}',
            f'{result.peak_bytes / 2 ** 20:,.1f}'])
    return _table(['lake', 'grid', 'planner', 'reachable cells', 'coverage', 'repetition',
                   'forced revisits', 'excess repetition', 'length (m)', 'turns',
                   'turning (deg)', 'time (s)', 'peak RSS (MiB)'], rows)


def scaling_table(results):
    """Time and memory against reachable cells on the scaling lakes, per planner."""
    rows = []
    by_planner = {}
    for result in results:
        if result.lake in SCALING_NAMES:
            by_planner.setdefault(result.planner, []).append(result)
    for planner, planner_results in by_planner.items():
        smallest = min(planner_results, key=lambda result: result.reachable)
        base = smallest.time_s / smallest.reachable
        for result in sorted(planner_results, key=lambda result: result.reachable):
            per_cell = result.time_s / result.reachable
            rows.append([planner, result.lake, f'{result.reachable:,}', f'{result.time_s:.3f}',
                         f'{per_cell * 1e6:.2f}', f'{per_cell / base:.2f}',
                         f'{result.peak_bytes / 2 ** 20:,.1f}',
                         f'{result.peak_bytes / result.reachable:.0f}'])
    return _table(['planner', 'lake', 'reachable cells', 'time (s)', 'time per cell (us)',
                   'per cell / smallest', 'peak RSS (MiB)', 'peak bytes per cell'], rows)


def ratio_table(results, ours, baseline):
    """Ours against the baseline, lake by lake."""
    rows = []
    pairs = _pairs(results, ours, baseline)
    for mine, theirs in pairs:
        rows.append([
            mine.lake, f'{mine.excess:.2%}', f'{theirs.excess:.2%}',
            f'{mine.metrics.turns / max(theirs.metrics.turns, 1):.2f}',
            f'{mine.metrics.path_length_m / theirs.metrics.path_length_m:.3f}',
            f'{mine.time_s / theirs.time_s:.2f}' if theirs.time_s > 0 else '-'])
    return _table(['lake', f'{ours} excess', f'{baseline} excess', 'turns ratio',
                   'length ratio', 'time ratio'], rows)


def boat_table(results, planner):
    """Per lake, for one planner: the coverage grid, the water it leaves and what it sweeps."""
    rows = []
    for result in results:
        if result.planner != planner or result.sweep is None:
            continue
        sweep, areas = result.sweep, result.sweep.areas
        rows.append([
            result.lake, f'{result.width}x{result.height}', f'{sweep.boat.tool_width_m:g}',
            f'{areas.water_m2:,.0f}', f'{areas.clearance_m2:,.0f}', f'{areas.footprint_m2:,.0f}',
            f'{sweep.unreachable_m2:,.0f}', f'{sweep.sweepable_m2:,.0f}',
            f'{sweep.swept_m2:,.0f}', f'{sweep.footprint_coverage:.2%}',
            f'{statistics.median(result.preparation_s):.3f}'])
    return _table(['lake', 'coverage grid', 'cell (m)', 'water (m2)', 'within clearance (m2)',
                   'no whole tool cell (m2)', 'unreachable (m2)', 'sweepable (m2)',
                   'swept (m2)', 'swept share', 'preparation (s)'], rows)


def sailing_table(results):
    """Per lake, the sailed path of each sailed route: time, turning, clearance, sweep."""
    rows = []
    for result in results:
        sailed, pivoting = result.sailed, result.pivoting
        if sailed is None:
            continue
        rows.append([
            result.lake, result.planner, format_figure(sailed.estimated_time_s, 0),
            format_figure(pivoting.estimated_time_s, 0),
            format_figure(result.today.pivoting_time_s, 0), format_figure(sailed.time_floor_s, 0),
            format_figure(sailed.time_over_floor, 3), f'{sailed.turning_time_s:,.0f}',
            f'{result.metrics.turning_angle_deg:,.0f}', f'{sailed.turning_deg:,.0f}',
            f'{result.today.route_turning_deg:,.0f}',
            f'{sailed.fillets} / {sailed.dubins_turns} / {sailed.pivots}',
            f'{sailed.corners_cleared}', f'{sailed.repetition_rate:.2%}',
            f'{sailed.clearance_m:g}', f'{sailed.lowest_clearance_m:.3f}',
            f'{sailed.too_close_m:,.2f}', f'{sailed.swept_coverage:.2%}',
            f'{pivoting.swept_coverage:.2%}', f'{sailed.swept_coverage_bound:.2%}',
            f'{sailed.swept_twice_m2:,.0f}',
            f'{sailed.smoothing_time_s:.2f}', f'{sailed.measuring_time_s:.2f}',
            f'{result.lane_angle_deg:g}', f'{result.angle_time_s:.2f}'])
    return _table(['lake', 'planner', 'time (s)', 'time pivoting (s)', "today's time (s)",
                   'floor (s)', 'time / floor', 'of it turning (s)', 'route turning (deg)',
                   'sailed turning (deg)', "today's turning (deg)", 'fillets / Dubins / pivots',
                   'corners cleared',
                   'sailed repetition', 'clearance (m)', 'lowest clearance (m)',
                   'too close (m)', 'swept coverage', 'swept pivoting', 'tool reach',
                   'swept twice (m2)',
                   'smoothing (s)', 'measuring (s)', 'lane angle (deg)',
                   'lane angle (s)'],
                  rows)


def sailing_targets(results, million=1_000_000):
    """Check the targets of the sailed path (issue 11) that this stage can be held to."""
    sailed = [result for result in results if result.sailed is not None]
    if not sailed:
        return []
    checks = []
    too_close = [result for result in sailed if result.sailed.too_close_m > 0]
    worst_close = max(sailed, key=lambda result: result.sailed.too_close_m)
    checks.append(Target(
        '0 m of path closer to land than the clearance, on every lake',
        f'{len(too_close)} lakes with some; most {worst_close.sailed.too_close_m:,.2f} m '
        f'({worst_close.lake})', not too_close))
    coverage = [result.sailed.swept_coverage for result in sailed]
    lowest = min(sailed, key=lambda result: result.sailed.swept_coverage)
    # What the tool can reach at all bounds what any path sweeps: below 99 % no path meets it.
    unreachable = [result.lake for result in sailed
                   if result.sailed.swept_coverage_bound < 0.99]
    checks.append(Target(
        'swept coverage at least 99.0 % on every lake',
        f'lowest {lowest.sailed.swept_coverage:.2%} ({lowest.lake}; no path can sweep more '
        f'than {lowest.sailed.swept_coverage_bound:.2%} of it); the tool cannot reach 99 % on '
        f'{len(unreachable)} of {len(sailed)}'
        + (f' ({", ".join(unreachable[:3])})' if unreachable else ''),
        min(coverage) >= 0.99))
    bound = statistics.mean(result.sailed.swept_coverage_bound for result in sailed)
    checks.append(Target('swept coverage at least 99.5 % on average',
                         f'{statistics.mean(coverage):.2%}; the tool can reach {bound:.2%}',
                         statistics.mean(coverage) >= 0.995))
    todays_turning = sum(result.today.route_turning_deg for result in sailed)
    own_turning = sum(result.metrics.turning_angle_deg for result in sailed)
    sailed_turning = sum(result.sailed.turning_deg for result in sailed)
    checks.append(Target(
        "total turning at most 60 % of today's routes'",
        f"{sailed_turning:,.0f} deg against today's {todays_turning:,.0f} "
        f"({_share(sailed_turning, todays_turning)}; the routes' own "
        f'{own_turning:,.0f}, {_share(sailed_turning, own_turning)})',
        sailed_turning <= 0.6 * todays_turning))
    ratio = statistics.mean(result.sailed.time_over_floor for result in sailed)
    checks.append(Target('estimated time at most 1.05 x its floor on average',
                         format_figure(ratio, 3), ratio <= 1.05))
    # The issue compares today's routes for the same boat, and they assume one that pivots:
    # so both routes are sailed by it here.  The next row holds the curves to the same boat.
    checks.append(_no_lake_slower(
        "no lake slower than today's route, both sailed by a boat that pivots", sailed,
        lambda result: result.today.pivoting_time_s,
        lambda result: result.pivoting.estimated_time_s))
    checks.append(_no_lake_slower(
        'no lake slower than the same route sailed by a boat that pivots', sailed,
        lambda result: result.pivoting.estimated_time_s))
    big = [result for result in sailed if result.reachable >= million]
    if big:
        def smoothed_s(result):
            return result.time_s + result.sailed.smoothing_time_s + result.angle_time_s

        slowest = max(big, key=lambda result: smoothed_s(result) / result.reachable)
        per_million = smoothed_s(slowest) / slowest.reachable * million
        checks.append(Target(
            f'planning and smoothing at most 3 s per {million:,} reachable cells',
            f'{per_million:.2f} s per million ({slowest.lake}: {slowest.time_s:.2f} s planning '
            f'+ {slowest.sailed.smoothing_time_s:.2f} s smoothing'
            + f' + {slowest.angle_time_s:.2f} s on the lane angle'
            + f'; measuring the path took {slowest.sailed.measuring_time_s:.2f} s more)',
            per_million <= 3.0))
        heaviest = max(big, key=lambda result: result.smoothing_peak_bytes)
        checks.append(Target(
            f'planning and smoothing at most 1.5 GB peak memory on lakes of {million:,} '
            'reachable cells or more',
            f'{heaviest.smoothing_peak_bytes / 1e9:.2f} GB ({heaviest.lake}, '
            f'{heaviest.reachable:,} cells; planning alone {heaviest.peak_bytes / 1e9:.2f} GB)',
            heaviest.smoothing_peak_bytes <= 1.5e9))
    return checks


def _share(part, whole):
    """Return ``part`` over ``whole`` as a whole percentage, or '-' for a whole of 0."""
    return f'{part / whole:.0%}' if whole else '-'


def _no_lake_slower(name, sailed, baseline_time_s,
                    time_s=lambda result: result.sailed.estimated_time_s):
    """Return the Target that ``time_s`` of no lake is over its ``baseline_time_s``."""
    slower = [result for result in sailed if time_s(result) > baseline_time_s(result)]
    suite_s = sum(time_s(result) for result in sailed)
    baseline_s = sum(baseline_time_s(result) for result in sailed)
    return Target(
        name, f'{len(slower)} slower'
        + (' (' + ', '.join(f'{result.lake} by '
                            f'{time_s(result) / baseline_time_s(result) - 1:.2%}'
                            for result in slower[:3]) + ')' if slower else '')
        + f'; the suite x{suite_s / baseline_s:.4f}', not slower)


def _pairs(results, ours, baseline):
    mine = {result.lake: result for result in results if result.planner == ours}
    theirs = {result.lake: result for result in results if result.planner == baseline}
    return [(mine[lake], theirs[lake]) for lake in mine if lake in theirs]


@dataclass(frozen=True)
class Target:
    """One target of issue 4 and whether this run meets it."""

    name: str
    measured: str
    met: bool


def targets(results, ours, baseline, million=1_000_000):
    """Check the targets of the planner against this run's results."""
    checks = []
    mine = [result for result in results if result.planner == ours]
    if not mine:
        return checks
    coverage = min(result.metrics.coverage for result in mine)
    checks.append(Target('coverage 100 % of reachable water on every lake',
                         f'lowest {coverage:.2%}', coverage == 1.0))
    paper = [result for result in mine if result.lake == PAPER]
    if paper:
        checks.append(Target('paper lake: 0 revisits', f'{paper[0].metrics.revisits}',
                             paper[0].metrics.revisits == 0))
    mean_excess = statistics.mean(result.excess for result in mine)
    generated = [result.excess for result in mine if result.lake != PAPER]
    without_paper = (f'; {statistics.mean(generated):.2%} without the paper lake'
                     if paper and generated else '')
    worst = max(mine, key=lambda result: result.excess)
    checks.append(Target('excess repetition on average at most 1.5 %',
                         f'{mean_excess:.2%} over {len(mine)} lakes{without_paper}',
                         mean_excess <= 0.015))
    checks.append(Target('excess repetition at most 5 % on every lake',
                         f'{worst.excess:.2%} ({worst.lake})', worst.excess <= 0.05))
    pairs = _pairs(results, ours, baseline)
    if pairs:
        fewer = sum(mine.metrics.turns < theirs.metrics.turns for mine, theirs in pairs)
        total_mine = sum(mine.metrics.turns for mine, _ in pairs)
        total_theirs = sum(theirs.metrics.turns for _, theirs in pairs)
        checks.append(Target(f'fewer turns than {baseline} over the suite',
                             f'{total_mine:,} against {total_theirs:,}',
                             total_mine < total_theirs))
        checks.append(Target(f'fewer turns than {baseline} on at least 90 % of lakes',
                             f'{fewer} of {len(pairs)}', fewer >= 0.9 * len(pairs)))
        length_mine = sum(mine.metrics.path_length_m for mine, _ in pairs)
        length_theirs = sum(theirs.metrics.path_length_m for _, theirs in pairs)
        checks.append(Target(f'total path length no longer than {baseline}',
                             f'{length_mine:,.0f} m against {length_theirs:,.0f} m',
                             length_mine <= length_theirs))
    big = [result for result in mine if result.reachable >= million]
    if big:
        # The target is 3 s for a lake of a million reachable cells; larger lakes are held to
        # the same time per cell.
        slowest = max(big, key=lambda result: result.time_s / result.reachable)
        per_million = slowest.time_s / slowest.reachable * million
        heaviest = max(big, key=lambda result: result.peak_bytes)
        checks.append(Target(
            f'at most 3 s per {million:,} reachable cells on the largest lakes',
            f'{per_million:.2f} s per million ({slowest.lake}: {slowest.time_s:.2f} s for '
            f'{slowest.reachable:,} cells)', per_million <= 3.0))
        checks.append(Target(
            f'at most 1.5 GB peak memory on lakes of {million:,} reachable cells or more',
            f'{heaviest.peak_bytes / 1e9:.2f} GB ({heaviest.lake}, '
            f'{heaviest.reachable:,} cells)', heaviest.peak_bytes <= 1.5e9))
    scaling = sorted((result for result in mine if result.lake in SCALING_NAMES),
                     key=lambda result: result.reachable)
    if len(scaling) >= 2:
        first, last = scaling[0], scaling[-1]
        ratio = (last.time_s / last.reachable) / (first.time_s / first.reachable)
        checks.append(Target(f'time per cell at {last.lake} within 2x of {first.lake}',
                             f'{ratio:.2f}x', ratio <= 2.0))
    return checks


def targets_table(checks):
    """Return the targets, what was measured, and whether each is met, as a table."""
    return _table(['target', 'measured', 'met'],
                  [[check.name, check.measured, 'yes' if check.met else 'NO']
                   for check in checks])


def machine():
    """One line naming the machine and Python that produced the figures."""
    model = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as cpuinfo:
            for line in cpuinfo:
                if line.startswith('model name'):
                    model = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    return (f'{model}, {os.cpu_count()} cores, Python {platform.python_version()}, '
            f'{time.strftime("%Y-%m-%d")}')


#: ``sail_among_obstacles``: obstacles by seed (seed 0 gets 10, 1 gets 25, 2 gets 40, ...),
#: their size, and the sensor: 20 m or 10 cells, whichever is longer.
OBSTACLE_COUNTS = (10, 25, 40)
OBSTACLE_SIZE_M = 6.0
SENSOR_RANGE_M = 20.0
SENSOR_RANGE_CELLS = 10


@dataclass
class ObstacleSail:
    """
    One lake sailed among obstacles its map does not show, against an omniscient plan.

    :ivar cells: the lake map's water cells.
    :ivar report: ``SailResult.report()``.
    :ivar latencies_s: every replan's latency, seconds.
    :ivar omniscient_m: the length of the route planned on the truth from the same start.
    :ivar wall_s: the sail's wall time: the first plan, sensing, replans and sailing.
    """

    lake: str
    cells: int
    seed: int
    obstacles: int
    report: dict
    latencies_s: list
    omniscient_m: float
    wall_s: float

    @property
    def median_latency_s(self):
        """Median replan latency, seconds; None for a sail without replans."""
        return statistics.median(self.latencies_s) if self.latencies_s else None


def sail_among_obstacles(lakes, seeds=3, planner=None, boat=None, model=None, progress=None):
    """
    Sail every lake ``seeds`` times among unseen obstacles (``replanning.sail_with_replanning``).

    Seed ``s`` puts ``OBSTACLE_COUNTS[s % 3]`` obstacles of ``OBSTACLE_SIZE_M`` into a truth
    map (``obstacles.add_obstacles``), the start kept clear.  The boat sails the map with a
    sensor of ``SENSOR_RANGE_M`` or ``SENSOR_RANGE_CELLS`` cells, whichever is longer, and the
    omniscient plan is made on the truth itself from the same start.  Lanes run along x in both
    (lane angle 0), so that the two compare.

    :param lakes: (name, builder) pairs from ``suite``.
    :param boat, model: the ``coverage_grid.BoatGeometry`` and ``boat_model.BoatModel``, or
        None for the defaults.  A sail the boat cannot make (its start within the clearance of
        land) is left out, and ``progress`` says so.
    :param progress: optional callable given one line of text per sail.
    :returns: a list of ObstacleSail.
    """
    planner = planner or DEFAULT_PLANNER
    sails = []
    for name, lake_map, start, sensor_m, seed, truth, obstacles in _obstacle_truths(
            lakes, seeds, lambda lake_map: default_start(lake_map.water), progress):
        began = time.perf_counter()
        try:
            result = sail_with_replanning(lake_map, truth, sensor_m, planner, start=start,
                                          boat=boat, model=model, lane_angle_deg=0.0)
        except PlanningInputError as error:
            if progress is not None:
                progress(f'{name} seed {seed}: left out: {error}')
            continue
        wall_s = time.perf_counter() - began
        omniscient = plan_coverage(truth, planner, start, boat=boat)
        sail = ObstacleSail(name, int(lake_map.water.sum()), seed, len(obstacles),
                            result.report(), [r.latency_s for r in result.replans],
                            omniscient.metrics.path_length_m, wall_s)
        sails.append(sail)
        if progress is not None:
            progress(f'{name} seed {seed}: {sail.report["coverage"]:.2%} covered, '
                     f'{sail.report["replans"]} replans, {wall_s:.1f} s')
    return sails


def _obstacle_truths(lakes, seeds, start_of, progress, clear_radius_of=lambda lake_map: None):
    """
    Yield (name, lake map, start, sensor range, seed, truth, obstacles) of every sail to make.

    Seed ``s`` puts ``OBSTACLE_COUNTS[s % 3]`` obstacles of ``OBSTACLE_SIZE_M`` into the
    truth, a disc of ``clear_radius_of(lake_map)`` metres (None: the obstacles' size) round
    ``start_of(lake_map)`` (a map cell) kept clear; a lake whose start cannot be found
    (``PlanningInputError``) is left out, and ``progress`` says so.
    """
    for name, build in lakes:
        lake_map = build()
        try:
            start = start_of(lake_map)
        except PlanningInputError as error:
            if progress is not None:
                progress(f'{name}: left out: {error}')
            continue
        sensor_m = max(SENSOR_RANGE_M, SENSOR_RANGE_CELLS * lake_map.resolution)
        for seed in range(seeds):
            count = OBSTACLE_COUNTS[seed % len(OBSTACLE_COUNTS)]
            truth, obstacles = add_obstacles(lake_map, count, OBSTACLE_SIZE_M, seed, start,
                                             clear_radius_of(lake_map))
            yield name, lake_map, start, sensor_m, seed, truth, obstacles


def obstacle_sail_table(sails):
    """Return one row per sail among obstacles."""
    rows = []
    for sail in sails:
        report, latency = sail.report, sail.median_latency_s
        rows.append([
            sail.lake, f'{sail.cells:,}', sail.seed, sail.obstacles, f'{report["coverage"]:.2%}',
            f'{report["length_m"]:,.0f}', f'{sail.omniscient_m:,.0f}',
            f'{report["length_m"] / sail.omniscient_m:.3f}', report['replans'],
            '-' if latency is None else f'{latency:.4f}',
            '-' if not sail.latencies_s else f'{max(sail.latencies_s):.3f}',
            report['stops_at_unseen_obstacles'], report['truth_land_entries'],
            f'{report["unreachable_m2"]:,.0f}', f'{sail.wall_s:.1f}'])
    return _table(['lake', 'water cells', 'seed', 'obstacles', 'coverage', 'sailed (m)',
                   'omniscient (m)', 'ratio', 'replans', 'median latency (s)',
                   'longest replan (s)', 'stops', 'land entries', 'unreachable (m2)',
                   'wall (s)'], rows)


def obstacle_sail_targets(sails, million=1_000_000):
    """Check the targets of sailing among unseen obstacles (issue 13) on these sails."""
    if not sails:
        return []
    entries = max(sail.report['truth_land_entries'] for sail in sails)
    lowest = min(sails, key=lambda sail: sail.report['coverage'])
    sailed = sum(sail.report['length_m'] for sail in sails)
    omniscient = sum(sail.omniscient_m for sail in sails)
    checks = [
        Target("the boat enters the truth's land 0 times, on every sail",
               f'{entries} at most, over {len(sails)} sails', entries == 0),
        Target("coverage at least 99 % of the truth's reachable water, on every sail",
               f'lowest {lowest.report["coverage"]:.2%} ({lowest.lake} seed {lowest.seed})',
               lowest.report['coverage'] >= 0.99),
        Target('sailed length at most 110 % of the omniscient plans, over the suite',
               f'{sailed / omniscient:.1%} ({sailed:,.0f} m against {omniscient:,.0f} m)',
               sailed <= 1.10 * omniscient)]
    small = [sail for sail in sails if sail.cells <= million and sail.latencies_s]
    if small:
        slowest = max(small, key=lambda sail: sail.median_latency_s)
        checks.append(Target(
            f'median replan latency at most 1 s, on lakes up to {million:,} cells',
            f'at most {slowest.median_latency_s:.4f} s ({slowest.lake} seed {slowest.seed}, '
            f'{slowest.cells:,} cells); the longest replan '
            f'{max(max(sail.latencies_s) for sail in small):.3f} s',
            slowest.median_latency_s <= 1.0))
    return checks


@dataclass
class SteeredObstacleSail:
    """
    One lake sailed among unseen obstacles by the kinematic boat (``bench --obstacles --steer``).

    :ivar report: ``SteeredSailResult.report()``.
    :ivar wall_s: the sail's wall time: the first plan and path, sensing, replans and steering.
    """

    lake: str
    cells: int
    seed: int
    obstacles: int
    report: dict
    wall_s: float


def steer_among_obstacles(lakes, seeds=3, planner=None, boat=None, model=None, shore_pass=False,
                          progress=None):
    """
    Sail every lake ``seeds`` times among unseen obstacles with the kinematic boat.

    The truths and the sensor are those of ``sail_among_obstacles``; the sail is
    ``steered_sail.steer_with_replanning``, lanes along x.  The start is the map cell under the
    centre of the default start on the boat's coverage grid (the map's default start cell may
    be within a wider boat's clearance), and the disc kept clear of obstacles round it is
    wider by the boat's clearance and a tool width, so that obstacles do not wall a wide boat
    in where it starts.  A sail the boat cannot make is left out, and ``progress`` says so.

    :returns: a list of SteeredObstacleSail.
    """
    planner = planner or DEFAULT_PLANNER

    def start_of(lake_map):
        route = plan_coverage(lake_map, planner, boat=boat)
        (column, row), = points_to_cells(cell_centres([route.start], route.grid.lake_map),
                                         lake_map).tolist()
        return column, row

    def clear_radius_of(lake_map):
        # Room to set off: the obstacles' size, and the clearance and a tool cell beyond it.
        resolved = (boat or BoatGeometry()).resolved(lake_map.resolution)
        return OBSTACLE_SIZE_M + resolved.clearance_m + resolved.tool_width_m

    sails = []
    for name, lake_map, start, sensor_m, seed, truth, obstacles in _obstacle_truths(
            lakes, seeds, start_of, progress, clear_radius_of):
        began = time.perf_counter()
        try:
            result = steer_with_replanning(lake_map, truth, sensor_m, planner, start=start,
                                           boat=boat, model=model, lane_angle_deg=0.0,
                                           shore_pass=shore_pass)
        except PlanningInputError as error:
            if progress is not None:
                progress(f'{name} seed {seed}: left out: {error}')
            continue
        sail = SteeredObstacleSail(name, int(lake_map.water.sum()), seed, len(obstacles),
                                   result.report(), time.perf_counter() - began)
        sails.append(sail)
        if progress is not None:
            progress(f'{name} seed {seed}: {sail.report["swept_coverage"]:.2%} swept, '
                     f'{sail.report["replans"]} replans, {sail.wall_s:.1f} s')
    return sails


def steered_obstacle_table(sails):
    """Return one row per steered sail among obstacles."""
    rows = []
    for sail in sails:
        report = sail.report
        latency = report['median_replan_latency_s']
        rows.append([
            sail.lake, f'{sail.cells:,}', sail.seed, sail.obstacles, report['ended'],
            f'{report["swept_coverage"]:.2%}', f'{report["coverage"]:.2%}',
            f'{report["time_s"]:,.0f}', f'{report["estimated_time_s"]:,.0f}',
            f'{report["max_cross_track_m"]:.3f}', f'{report["lowest_clearance_m"]:.3f}',
            f'{report["half_hull_m"]:g}', report['replans'],
            '-' if latency is None else f'{latency:.4f}', len(report['stops']),
            len(report['jumps_m']), report['pivots_it_cannot_make'], f'{sail.wall_s:.1f}'])
    return _table(['lake', 'water cells', 'seed', 'obstacles', 'ended', 'swept', 'cells covered',
                   'boat time (s)', "first path's estimate (s)", 'max cross-track (m)',
                   'lowest clearance (m)', 'half hull (m)', 'replans', 'median latency (s)',
                   'stops', 'rests put on', 'pivots it cannot make', 'wall (s)'], rows)


def steered_obstacle_targets(sails):
    """Check a steered boat's safety and its cells' coverage (issues 11 and 13) on these sails."""
    if not sails:
        return []
    closest = min(sails, key=lambda sail: sail.report['lowest_clearance_m']
                  - sail.report['half_hull_m'])
    margin = closest.report['lowest_clearance_m'] - closest.report['half_hull_m']
    lowest = min(sails, key=lambda sail: sail.report['coverage'])
    unfinished = [sail for sail in sails if sail.report['ended'] != 'the path is done']
    return [
        Target("the hull keeps off the truth's land along every track",
               f'{margin:+.3f} m beyond half the hull at the least ({closest.lake} seed '
               f'{closest.seed})', margin >= -1e-9),
        Target("coverage at least 99 % of the truth's reachable cells, on every sail",
               f'lowest {lowest.report["coverage"]:.2%} ({lowest.lake} seed {lowest.seed})',
               lowest.report['coverage'] >= 0.99),
        Target('every sail ends with its path done',
               f'{len(sails) - len(unfinished)} of {len(sails)}'
               + (f'; {unfinished[0].lake} seed {unfinished[0].seed}: '
                  f'{unfinished[0].report["ended"]}' if unfinished else ''),
               not unfinished)]
