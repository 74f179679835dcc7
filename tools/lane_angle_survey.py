"""
What ``--lane-angle auto`` chooses on the benchmark suite, and what it saves against 0 degrees.

For every suite lake of at most 700,000 cells (default boat and model): the angle chosen, and
where it is not 0, the sailed path's estimated time, turning and swept area at 0 degrees and at
the chosen angle.

    .venv/bin/python tools/lane_angle_survey.py
"""

from pathlib import Path
import time

from lake_coverage import lanes
from lake_coverage.benchmark import suite
from lake_coverage.boat_model import BoatModel
from lake_coverage.planning import plan_coverage
from lake_coverage.sailing import sail_route

PAPER_MAP = Path(__file__).resolve().parents[1] / 'config' / 'maps' / 'paper_lake.yaml'
MAX_CELLS = 700_000


def main():
    """Print one line per lake."""
    for name, build in suite(quick=False, paper_map=PAPER_MAP):
        lake_map = build()
        if lake_map.width * lake_map.height > MAX_CELLS:
            continue
        began = time.perf_counter()
        chosen, _ = lanes.choose_angle(lake_map)
        line = f'{name:22s} auto {chosen.angle_deg:5.1f} ({time.perf_counter() - began:.1f} s)'
        if chosen.angle_deg != 0.0:
            figures = []
            for angle, shift in ((0.0, 0), (chosen.angle_deg, chosen.shift_cells)):
                aligned = lanes.aligned_map(lake_map, angle, shift)
                sailed = sail_route(plan_coverage(aligned), aligned, BoatModel())
                figures.append(f'{angle:g}: {sailed.estimated_time_s:,.0f} s, turning '
                               f'{sailed.turning_deg:,.0f}, swept {sailed.swept_m2:,.0f} m2')
            line += '  ' + ' | '.join(figures)
        print(line, flush=True)


if __name__ == '__main__':
    main()
