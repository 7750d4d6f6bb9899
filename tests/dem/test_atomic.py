"""dem.atomic: the atomic counter hands every chunk to exactly one thread, and the
compare-and-swap lock lets one thread at a time in (the sweep's scheduling relies on
both, :func:`dem.simulation._disc_pass`)."""

import numba
import numpy as np
import pytest
from numba import njit, prange

from dem import atomic


@njit(parallel=True)
def _claim(workers, items, counter, claimed_by):
    """Each worker claims the next item until none is left, as the sweep's workers
    claim chunks; ``claimed_by[item]`` += its worker's number + 1."""
    for worker in prange(workers):
        while True:
            item = atomic.fetch_add(counter, 0, 1)
            if item >= items:
                break
            claimed_by[item] += worker + 1


@njit(parallel=True)
def _count_under_lock(workers, times, lock, count):
    """Each worker adds 1 to ``count[0]`` ``times`` times, each addition a plain read and
    write, inside the lock (compare-and-swap 0 -> 1, store 0)."""
    for worker in prange(workers):
        for _ in range(times):
            while not atomic.compare_swap(lock, 0, 0, 1):
                pass
            count[0] = atomic.load(count, 0) + 1  # read and write apart: lost without the lock
            atomic.store(lock, 0, 0)


@pytest.fixture
def threads():
    before = numba.get_num_threads()
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    yield numba.get_num_threads()
    numba.set_num_threads(before)


def test_every_item_is_claimed_by_exactly_one_worker(threads):
    # 2e6 items, two workers taking them as fast as they can: each item once (with a
    # plain counter, read then written, both workers claimed every item, measured).
    items = 2_000_000
    counter = np.zeros(1, dtype=np.int64)
    claimed_by = np.zeros(items, dtype=np.int64)
    _claim(threads, items, counter, claimed_by)
    assert set(np.unique(claimed_by)) <= set(range(1, threads + 1))
    assert counter[0] == items + threads  # each worker's last claim found none left


def test_the_lock_lets_one_worker_in_at_a_time(threads):
    # Without the lock, two workers adding 3e6 each counted 3e6 in all (measured).
    times = 1_000_000
    lock, count = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64)
    _count_under_lock(threads, times, lock, count)
    assert count[0] == threads * times and lock[0] == 0


def test_compare_swap_swaps_only_what_it_expects():
    @njit
    def swap(a, expected, new):
        return atomic.compare_swap(a, 1, expected, new)

    a = np.array([5, 7, 9], dtype=np.int64)
    assert not swap(a, 8, 0) and np.array_equal(a, [5, 7, 9])
    assert swap(a, 7, 0) and np.array_equal(a, [5, 0, 9])


def test_atomics_refuse_other_arrays():
    @njit
    def add(a):
        return atomic.fetch_add(a, 0, 1)

    with pytest.raises(TypeError, match="1-D int64"):
        add(np.zeros(2))
