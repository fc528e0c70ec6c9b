"""The work-sharing counter of the batch kernels (:mod:`beetleleg_gen.solvers.sharing`): every index is
handed to exactly one caller, whatever the threads do at the same time."""

import numba
import numpy as np
from numba import njit, prange

from beetleleg_gen.solvers.sharing import take


@njit(parallel=True, cache=False)
def _grab(n, workers, taken_by, counter):
    for w in prange(workers):
        i = take(counter)
        while i < n:
            taken_by[i] += w + 1
            i = take(counter)


def test_take_hands_every_index_to_exactly_one_thread():
    n, workers = 200_000, 4
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    for _ in range(5):
        taken_by, counter = np.zeros(n, dtype=np.int64), np.zeros(1, dtype=np.int64)
        _grab(n, workers, taken_by, counter)
        # each index taken once, by one worker: its mark is a single worker's number (1..workers)
        assert ((taken_by >= 1) & (taken_by <= workers)).all()
        assert counter[0] == n + workers          # each worker's last take found no index left


def test_take_counts_on_from_where_the_counter_stands():
    taken_by, counter = np.zeros(10, dtype=np.int64), np.array([7], dtype=np.int64)
    _grab(10, 1, taken_by, counter)
    assert taken_by.tolist() == [0] * 7 + [1] * 3
