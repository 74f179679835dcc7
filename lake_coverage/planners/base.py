"""The interface every coverage planner implements."""

from abc import ABC, abstractmethod


class CoveragePlanner(ABC):
    """
    One coverage strategy.

    A planner turns a CoverageProblem into a route: a list of (x, y) cells that starts at
    ``problem.start``, moves one allowed step at a time (see ``lake_coverage.search``), stays on
    reachable water and visits every reachable water cell.
    """

    #: Registry name, used by the CLI and the planner node.
    name = ''
    #: One line for ``lake-coverage planners``.
    summary = ''
    #: Connectivity used when the user does not choose one.
    default_connectivity = 4
    #: Whether the planner weighs its routes by a price per lane it reads from
    #: ``problem.lane_worth``; a planner that does not ignores that price.
    prices_lanes = False

    @abstractmethod
    def plan(self, problem):
        """Return the route for ``problem`` as a list of (x, y) cells."""
