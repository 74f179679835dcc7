"""The registry of coverage planners: one module each, registered here by name."""

from lake_coverage.planners.cell_boustrophedon import CellBoustrophedonPlanner
from lake_coverage.planners.zigzag import ZigzagPlanner
from lake_coverage.planners.zigzag_turn import ZigzagTurnPlanner

PLANNERS = {planner.name: planner for planner in (
    ZigzagPlanner, ZigzagTurnPlanner, CellBoustrophedonPlanner)}

#: The planner used when the user names none.
DEFAULT_PLANNER = 'cell_boustrophedon'


def get_planner(name):
    """Return a new planner registered as ``name``; ValueError lists the known names."""
    try:
        return PLANNERS[name]()
    except KeyError:
        raise ValueError(f'unknown planner {name!r}; known planners: '
                         f'{", ".join(sorted(PLANNERS))}') from None
