"""Messages as YAML, as ``ros2 topic echo`` prints them."""

import array

import numpy as np
import yaml


def _is_message(value):
    return hasattr(value, 'get_fields_and_field_types')


def _plain(value, truncate_length, no_arrays, no_strings):
    if _is_message(value):
        return message_to_dict(value, truncate_length, no_arrays, no_strings)
    if isinstance(value, (list, tuple, array.array, np.ndarray, bytes)):
        if no_arrays:
            return f'<sequence, length: {len(value)}>'
        items = list(value)
        suffix = []
        if truncate_length is not None and len(items) > truncate_length:
            items, suffix = items[:truncate_length], ['...']
        return [_plain(item, truncate_length, no_arrays, no_strings) for item in items] + suffix
    if isinstance(value, str):
        if no_strings:
            return f'<string length: {len(value)}>'
        if truncate_length is not None and len(value) > truncate_length:
            return value[:truncate_length] + '...'
        return value
    if isinstance(value, np.generic):
        return value.item()
    return value


def message_to_dict(message, truncate_length=None, no_arrays=False, no_strings=False):
    """Return a message as nested dictionaries in field order."""
    return {field: _plain(getattr(message, field), truncate_length, no_arrays, no_strings)
            for field in message.get_fields_and_field_types()}


def message_to_yaml(message, truncate_length=None, no_arrays=False, no_strings=False):
    """Return a message as block-style YAML, fields in declaration order."""
    return yaml.safe_dump(message_to_dict(message, truncate_length, no_arrays, no_strings),
                          default_flow_style=False, sort_keys=False, allow_unicode=True,
                          width=2 ** 31 - 1)
