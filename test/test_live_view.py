"""The live view's parameter values as Foxglove's protocol carries them, without ROS."""

import foxglove
from lake_coverage.live_view import to_foxglove_parameter


def test_parameter_values_carry_the_type_the_wire_would_lose():
    kinds = {value_name: to_foxglove_parameter('/boat.x', value).type
             for value_name, value in (('bool', True), ('int', 3), ('float', 2.0),
                                       ('str', 'zigzag'), ('bytes', b'\x01'),
                                       ('floats', [0.5, 1.0]), ('ints', [1, 2]), ('empty', []))}
    assert kinds == {'bool': None, 'int': None, 'float': foxglove.ParameterType.Float64,
                     'str': None, 'bytes': foxglove.ParameterType.ByteArray,
                     'floats': foxglove.ParameterType.Float64Array, 'ints': None, 'empty': None}
    parameter = to_foxglove_parameter('/boat.time_scale', 2.0)
    assert (parameter.name, parameter.get_value()) == ('/boat.time_scale', 2.0)
