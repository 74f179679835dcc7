"""
Search every route that visits each cell of a small lake once, with no diagonal past land.

An exhaustive depth-first search from the start over the moves to the 8 neighbours, where a
diagonal step is allowed only when both cells beside it are water (so the segment between the
two centres keeps half a cell from every land square).  It prints whether such a route exists
and how many search nodes it took: on the seed paper's lake none exists, so a hull one cell
wide that keeps its clearance must sail some cell twice (docs/sailing.md).

    .venv/bin/python tools/strict_diagonal_search.py [MAP.yaml] [--start X Y]
"""

import argparse
from pathlib import Path
import sys
import time

from lake_coverage.maps import load_map
from lake_coverage.preparation import default_start, reachable_from

PAPER_LAKE = Path(__file__).resolve().parents[1] / 'config' / 'maps' / 'paper_lake.yaml'
#: Lakes larger than this are refused: the search is exponential.
MAX_CELLS = 60


def strict_moves(cells):
    """Return each cell's neighbours reachable by a step that passes no land corner."""
    moves = {}
    for x, y in cells:
        moves[(x, y)] = [(x + dx, y + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                         if (dx or dy) and (x + dx, y + dy) in cells
                         and (not (dx and dy) or ((x + dx, y) in cells and (x, y + dy) in cells))]
    return moves


def search(moves, start):
    """Return (a route through every cell once or None, search nodes), exhaustively."""
    visited, route, nodes = {start}, [start], [0]

    def extend(cell):
        nodes[0] += 1
        if len(route) == len(moves):
            return True
        for other in moves[cell]:
            if other not in visited:
                visited.add(other)
                route.append(other)
                if extend(other):
                    return True
                visited.discard(other)
                route.pop()
        return False

    return (list(route) if extend(start) else None), nodes[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('map', nargs='?', type=Path, default=PAPER_LAKE)
    parser.add_argument('--start', nargs=2, type=int, metavar=('X', 'Y'))
    arguments = parser.parse_args()
    lake_map = load_map(arguments.map)
    start = tuple(arguments.start) if arguments.start else default_start(lake_map.water)
    reachable = reachable_from(lake_map.water, start)
    cells = {(int(x), int(y)) for y, x in zip(*reachable.nonzero())}
    if len(cells) > MAX_CELLS:
        sys.exit(f'{arguments.map}: {len(cells)} reachable cells; the search takes at most '
                 f'{MAX_CELLS}')
    sys.setrecursionlimit(10 * len(cells) + 100)
    began = time.perf_counter()
    route, nodes = search(strict_moves(cells), start)
    elapsed = time.perf_counter() - began
    verdict = f'a route: {route}' if route else 'no route visits every cell once'
    print(f'{arguments.map.name}, start {start}, {len(cells)} cells: {verdict} '
          f'({nodes:,} search nodes, {elapsed:.2f} s)')


if __name__ == '__main__':
    main()
