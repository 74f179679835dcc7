"""The array idioms the vectorised code shares."""

from lake_coverage.arrays import ragged_ranges


def test_ragged_ranges_name_each_places_run_and_its_place_in_it():
    owner, offset = ragged_ranges([2, 0, 3])
    assert owner.tolist() == [0, 0, 2, 2, 2]
    assert offset.tolist() == [0, 1, 0, 1, 2]
    owner, offset = ragged_ranges([])
    assert (owner.tolist(), offset.tolist()) == ([], [])
