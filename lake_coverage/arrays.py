"""Array idioms the vectorised code shares (numpy only)."""

import numpy as np


def ragged_ranges(counts):
    """
    Return (owner, offset): the runs of ``counts`` laid end to end, and each place in its run.

    Run ``i`` has ``counts[i]`` places; ``owner`` names the run of every place and ``offset``
    counts from 0 within it.  For counts [2, 0, 3]: owner [0, 0, 2, 2, 2], offset
    [0, 1, 0, 1, 2].

    :param counts: int array (N,), each 0 or more.
    :returns: two int arrays of ``counts.sum()`` each.
    """
    counts = np.asarray(counts, dtype=np.int64)
    owner = np.repeat(np.arange(len(counts)), counts)
    offset = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
    return owner, offset
