"""The time model on cases computed by hand, and the boat model's checks."""

import math

from lake_coverage.boat_model import (
    BoatModel, estimated_time_s, lane_worth_cells, piece_times, pivot_pieces, time_floor_s)
from lake_coverage.errors import PlanningInputError
import numpy as np
import pytest

# 1.5 m/s, and 30 deg/s = pi / 6 rad/s.
MODEL = BoatModel(1.5, 1.0, 30.0)


def half_circle(radius, pieces):
    """Poses along a left half circle of ``radius`` from (0, 0) heading +x."""
    yaws = np.linspace(0.0, math.pi, pieces + 1)
    return np.column_stack([radius * np.sin(yaws), radius * (1.0 - np.cos(yaws)), yaws])


def test_a_straight_run_takes_its_length_over_the_speed():
    assert estimated_time_s([[0, 0, 0], [30, 0, 0]], MODEL) == pytest.approx(20.0)


def test_a_pivot_takes_its_angle_over_the_yaw_rate():
    # 90 degrees at 30 deg/s, on the spot.
    assert estimated_time_s([[4, 2, 0], [4, 2, math.pi / 2]], MODEL) == pytest.approx(3.0)
    # The wrapped angle: from +170 to -170 degrees is a 20 degree turn.
    poses = [[0, 0, math.radians(170)], [0, 0, math.radians(-170)]]
    assert estimated_time_s(poses, MODEL) == pytest.approx(20.0 / 30.0)


def test_a_half_circle_is_limited_by_the_yaw_rate_when_the_radius_is_small():
    # Radius 1 m: yaw rate x radius = 0.52 m/s < 1.5 m/s, so 180 deg at 30 deg/s = 6 s.
    assert estimated_time_s(half_circle(1.0, 64), MODEL) == pytest.approx(6.0)


def test_a_half_circle_is_limited_by_the_speed_when_the_radius_is_large():
    # Radius 10 m: 5.24 m/s allowed by the yaw rate, so the speed limits it: the polyline's
    # 64 chords of 2 r sin(pi / 128) each, at 1.5 m/s.
    chords = 64 * 2 * 10.0 * math.sin(math.pi / 128)
    assert estimated_time_s(half_circle(10.0, 64), MODEL) == pytest.approx(chords / 1.5)
    assert chords / 1.5 == pytest.approx(10.0 * math.pi / 1.5, rel=1e-3)


def test_pivots_are_the_pieces_that_turn_without_moving():
    # Straight, a pivot of 90 degrees, a curved piece, a standstill with no turn, a pivot back.
    poses = [[0, 0, 0], [1, 0, 0], [1, 0, math.pi / 2], [2, 1, 0.0], [2, 1, 0.0],
             [2, 1, math.pi]]
    assert pivot_pieces(poses).tolist() == [1, 4]


def test_piece_times_take_the_slower_limit_piece_by_piece():
    poses = [[0, 0, 0], [3, 0, 0], [3, 0, math.pi], [0, 0, math.pi]]
    assert piece_times(poses, MODEL).tolist() == pytest.approx([2.0, 6.0, 2.0])


def test_the_floor_is_the_area_over_tool_width_times_speed():
    assert time_floor_s(3000.0, 2.0, MODEL) == pytest.approx(1000.0)


def test_a_lane_is_worth_its_come_about_in_cells_sailed_less_the_cell_it_crosses():
    # The default boat on 1 m lanes: pi / (pi / 6) = 6 s over 1 m / 1.5 m/s, less one.
    assert lane_worth_cells(BoatModel().resolved(1.0), 1.0) == pytest.approx(8.0, abs=1e-12)
    # A radius of 3 m at 1.5 m/s: the half circle's 2 pi s is longer than the 6 s of the yaw
    # rate; over 3 m / 1.5 m/s, less one.
    assert lane_worth_cells(BoatModel(turn_radius_m=3.0).resolved(3.0), 3.0) == \
        pytest.approx(math.pi - 1.0, abs=1e-12)
    # In 0.3 m/s the path turns at 8.64 m, not 6 m: 8.64 pi / 1.5 s over 6 m / 1.5 m/s, less one.
    assert lane_worth_cells(BoatModel(1.5, 6.0, 30.0, 0.3).resolved(6.0), 6.0) == \
        pytest.approx(8.64 * math.pi / 6.0 - 1.0, abs=1e-12)
    # A come-about quicker than crossing the cell costs nothing more: 0.25 s against 2 s.
    assert lane_worth_cells(BoatModel(5.0, 0.0, 720.0).resolved(10.0), 10.0) == 0.0


def test_in_a_current_the_path_turns_wider_by_the_square_of_one_plus_current_over_speed():
    # 6 m in 0.3 m/s at 1.5 m/s: 6 x 1.2^2 = 8.64 m; still water keeps the boat's radius.
    assert BoatModel(1.5, 6.0, 30.0, 0.3).resolved(6.0).path_turn_radius_m == \
        pytest.approx(8.64)
    assert BoatModel(1.5, 6.0, 30.0).resolved(6.0).path_turn_radius_m == 6.0
    assert BoatModel(2.0, 0.0, 30.0, 1.0).resolved(6.0).path_turn_radius_m == 0.0


def test_a_boat_slow_to_turn_turns_wider_still_in_a_current():
    # 1 m at 30 deg/s (pi / 6 rad/s) turns at its radius at pi / 6 m/s at most, under its
    # 1.5 m/s: the turn is widest downstream at that speed, 1 x (1 + 0.3 / (pi / 6))^2 m.
    assert BoatModel(1.5, 1.0, 30.0, 0.3).resolved(2.0).path_turn_radius_m == \
        pytest.approx((1.0 + 0.3 * 6.0 / math.pi) ** 2)
    assert (1.0 + 0.3 * 6.0 / math.pi) ** 2 == pytest.approx(2.4742, abs=1e-4)
    # 0.5 m turns at its radius at pi / 12 m/s, slower than the 0.3 m/s current: it turns
    # at its yaw rate, least wide through the water at the current's speed, 4 x 0.3 / (pi / 6).
    assert BoatModel(1.5, 0.5, 30.0, 0.3).resolved(1.0).path_turn_radius_m == \
        pytest.approx(4.0 * 0.3 * 6.0 / math.pi)


def test_the_turning_radius_defaults_to_half_the_tool_width():
    assert BoatModel().resolved(3.0) == BoatModel(1.5, 1.5, 30.0)
    assert BoatModel(turn_radius_m=0).resolved(3.0).turn_radius_m == 0.0
    # Whether it may pivot is kept as given.
    assert BoatModel(can_pivot=False).resolved(3.0) == BoatModel(1.5, 1.5, 30.0, 0.0, False)


@pytest.mark.parametrize('model, message', [
    (BoatModel(speed_mps=0.0), 'speed (speed_mps) must be a positive number of m/s, got 0.0'),
    (BoatModel(speed_mps=math.nan), 'speed (speed_mps) must be a positive number of m/s'),
    (BoatModel(yaw_rate_dps=-3.0), 'yaw rate (yaw_rate_dps) must be a positive number of deg/s'),
    (BoatModel(turn_radius_m=-1.0),
     'turning radius (turn_radius_m) must be a number of metres, 0 or more, got -1.0'),
    (BoatModel(turn_radius_m=math.inf), 'turning radius (turn_radius_m) must be a number'),
    (BoatModel(speed_mps='fast'),
     "speed (speed_mps) must be a positive number of m/s, got 'fast'"),
    (BoatModel(current_mps=-0.1), 'current (current_mps) must be a number of m/s from 0 up to'),
    (BoatModel(current_mps=1.5), 'current (current_mps) must be a number of m/s from 0 up to, '
                                 'not including, the speed (1.5 m/s)'),
    (BoatModel(current_mps=math.nan), 'current (current_mps) must be a number of m/s'),
    (BoatModel(can_pivot='no'), "pivoting (can_pivot) must be true or false, got 'no'"),
    (BoatModel(turn_radius_m=0.0, can_pivot=False),
     'pivoting (can_pivot) is false, but the turning radius (turn_radius_m) is 0: a boat with '
     'no turning radius turns only on the spot'),
])
def test_bad_models_name_the_parameter(model, message):
    with pytest.raises(PlanningInputError) as raised:
        model.resolved(1.0)
    assert str(raised.value).startswith(message)
