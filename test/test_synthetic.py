"""The seeded lake generator and the packaged demo lake it made."""

from conftest import REPOSITORY
from lake_coverage.maps import load_map
from lake_coverage.preparation import reachable_from
from lake_coverage.synthetic import DEMO_LAKE, generate_lake
import numpy as np
from scipy import ndimage


def test_the_packaged_demo_lake_is_the_generator_output():
    packaged = load_map(REPOSITORY / 'config' / 'maps' / 'demo_lake.yaml')
    generated = generate_lake(**DEMO_LAKE)
    assert np.array_equal(packaged.occupancy, generated.occupancy)
    assert packaged.resolution == DEMO_LAKE['resolution']


def test_demo_lake_is_a_realistic_shape():
    lake = generate_lake(**DEMO_LAKE)
    water = lake.water
    assert lake.width >= 200 and lake.height >= 200
    # Islands: land bodies not touching the map border.
    land_labels, land_count = ndimage.label(~water)
    border = set(np.unique(np.concatenate([land_labels[0], land_labels[-1],
                                           land_labels[:, 0], land_labels[:, -1]])))
    assert land_count - len(border - {0}) >= DEMO_LAKE['islands']
    # One body of water, and not a rectangle: many rows have a different extent.
    start = tuple(np.argwhere(water)[0][::-1])
    assert reachable_from(water, start).sum() == water.sum()
    extents = {int(row.sum()) for row in water if row.any()}
    assert len(extents) > 50


def test_same_seed_same_lake_other_seed_other_lake():
    first = generate_lake(80, 60, seed=3)
    assert np.array_equal(first.occupancy, generate_lake(80, 60, seed=3).occupancy)
    assert not np.array_equal(first.occupancy, generate_lake(80, 60, seed=4).occupancy)
