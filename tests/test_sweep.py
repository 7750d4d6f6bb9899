"""Sweeps: identical results on any number of workers, failures reported, resume."""

import json
import os
import shlex
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

import fracrock.sweep as sweep_module
from fracrock.sweep import (BATCH_SECONDS, MIN_TASK_SECONDS, Record, Run, ShortSweepWarning, _batch_size,
                            _claimed, _close_claims, _decode, _longest_first, _open_claims, _run_share, _work_seconds,
                            seed_for, sweep)
from tests.sweep_functions import (blas_threads, busy, dask_setting, dies_once, environment_variable,
                                   fails_for_negative, frozen_objects, logged_square, noisy_mean,
                                   slow_square, square_or_die, tagged_square)

PARAMS = [dict(n=n, scale=s) for n in (10, 200, 3000) for s in (0.5, 2.0)]


def test_seed_from_parameters_not_from_order():
    assert seed_for(dict(n=1, scale=2.0)) == seed_for(dict(scale=2.0, n=1))
    assert seed_for(dict(n=1, scale=2.0)) != seed_for(dict(n=2, scale=2.0))


def test_serial_and_two_process_cluster_agree_bit_for_bit():
    serial = sweep(noisy_mean, PARAMS, workers=1)
    assert serial.engine == "serial" and not serial.failed
    cluster = sweep(noisy_mean, list(reversed(PARAMS)), workers=2)
    assert cluster.engine == "dask.distributed" and cluster.workers == 2
    # Same parameter sets in the other order: same results, each in its set's place.
    assert cluster.results[::-1] == serial.results
    # The statistics are those of the distribution (the runs really ran).
    big = serial.results[-1]
    assert abs(big["std"] / 2.0 - 1) < 0.05 and abs(big["mean"]) < 0.2


def test_short_runs_travel_in_batches_with_the_same_results():
    # 120 runs of well under a millisecond: after the first few, tasks carry several runs
    # (each run's seconds are its own, so the batch size follows them); a failing run in
    # a batch fails alone.
    params = [dict(n=n, scale=1.0 + k) for k in range(40) for n in (5, 7, 9)]
    params.append(dict(n=5, scale=-1.0))
    serial = sweep(fails_for_negative, params, workers=1)
    cluster = sweep(fails_for_negative, params, workers=2)
    assert cluster.results == serial.results
    assert [run.ok for run in cluster.runs] == [run.ok for run in serial.runs]
    assert sum(not run.ok for run in cluster.runs) == 1


def test_batch_size_fills_the_target_time_and_keeps_every_worker_busy():
    ones = lambda n: [1.0] * n  # noqa: E731 - runs of equal cost (no cost function)
    assert _batch_size([], ones(100), n_workers=2) == 1               # nothing measured yet
    assert _batch_size([0.01] * 5, ones(1000), n_workers=2) == round(BATCH_SECONDS / 0.01)
    assert _batch_size([0.01] * 5, ones(20), n_workers=2) == 5        # 20 left over 2 x 2 workers
    assert _batch_size([10.0] * 5, ones(1000), n_workers=2) == 1      # long runs go one by one
    # The last runs: a share of the work left would be a single run of 10 ms, but a task
    # of less than MIN_TASK_SECONDS costs the engine more than it shares out.
    assert _batch_size([0.01] * 5, ones(3), n_workers=2) == 3
    assert _batch_size([0.01] * 5, ones(40), n_workers=2) == max(10, round(MIN_TASK_SECONDS / 0.01))
    assert _batch_size([0.04] * 5, ones(3), n_workers=2) == 1         # 40 ms runs: one by one
    # With costs: 1e-3 s per unit; the first two runs (0.1 s each) fill 0.2 of the 0.25 s,
    # the third would overflow it.
    assert _batch_size([1e-3] * 3, [100.0, 100.0, 100.0] + [1.0] * 1000, n_workers=2) == 2
    # Cheap runs after the costly ones: 250 of them fill BATCH_SECONDS ...
    assert _batch_size([1e-3] * 3, [1.0] * 4000, n_workers=2) == round(BATCH_SECONDS / 1e-3)
    # ... but never more than the cost left over twice the workers.
    assert _batch_size([1e-3] * 3, [1.0] * 400, n_workers=2) == 100


def test_costly_runs_start_first_and_cost_never_changes_results():
    todo = [("a", {}), ("b", {}), ("c", {}), ("d", {})]
    runs, costs = _longest_first(todo, [1.0, 5.0, 1.0, 3.0])
    assert [key for key, _ in runs] == ["b", "d", "a", "c"] and costs == [5.0, 3.0, 1.0, 1.0]
    serial = sweep(noisy_mean, PARAMS, workers=1).results
    assert sweep(noisy_mean, PARAMS, workers=2, cost=lambda p: p["n"]).results == serial
    with pytest.raises(ValueError, match="cost must return a positive number"):
        sweep(noisy_mean, PARAMS, workers=2, cost=lambda p: p["n"] - 10)


def test_a_failed_run_is_reported_and_the_others_go_on():
    result = sweep(fails_for_negative, [dict(n=10, scale=1.0), dict(n=10, scale=-1.0), dict(n=20, scale=1.0)],
                   workers=1)
    assert [run.ok for run in result.runs] == [True, False, True]
    assert "ValueError: scale must be >= 0, got -1.0" in result.failed[0].error
    with pytest.raises(RuntimeError, match='"scale": -1.0'):
        result.raise_failures()


def test_bad_arguments():
    with pytest.raises(ValueError, match="workers must be a positive integer"):
        sweep(noisy_mean, PARAMS, workers=0)
    with pytest.raises(ValueError, match="either workers"):
        sweep(noisy_mean, PARAMS, workers=2, scheduler="tcp://127.0.0.1:1")
    with pytest.raises(TypeError, match="JSON-like"):
        from fracrock.sweep import _jsonable

        _jsonable(object())


def test_record_resumes_and_matches_a_fresh_sweep(tmp_path):
    record = tmp_path / "runs.jsonl"
    first = sweep(noisy_mean, PARAMS[:3], record=record, workers=1)
    again = sweep(noisy_mean, PARAMS, record=record, workers=1)
    assert again.resumed == 3 and len(Record(record)) == len(PARAMS)
    assert again.results == sweep(noisy_mean, PARAMS, workers=1).results
    assert again.results[:3] == first.results


def _kill_a_sweep_midway(params, record, options, lines, timeout):
    """Run ``sweep(slow_square, params, record=record, **options)`` in a fresh process and
    kill it (SIGKILL) once the record holds ``lines`` runs; returns its stderr."""
    code = ("import sys; sys.path.insert(0, %r); from fracrock.sweep import sweep; "
            "from tests.sweep_functions import slow_square; "
            "sweep(slow_square, %r, record=%r, **%r)") % (str(Path(__file__).parents[1]), params, str(record), options)
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    deadline = time.time() + timeout
    while time.time() < deadline:
        if record.exists() and len(record.read_text().splitlines()) >= lines:
            break
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    return proc.communicate()[1]


def test_a_killed_sweep_resumes_where_it_stopped(tmp_path):
    """Kill a sweep process after some runs are recorded; the resumed sweep runs only the
    rest, and its results equal an uninterrupted sweep's."""
    record = tmp_path / "runs.jsonl"
    params = [dict(x=x, delay=0.3) for x in range(12)]
    _kill_a_sweep_midway(params, record, dict(workers=1), lines=3, timeout=60)
    done = len(Record(record))
    assert 3 <= done < len(params), "the sweep was not stopped midway"
    resumed = sweep(slow_square, params, record=record, workers=1)
    assert resumed.resumed == done
    assert [r["square"] for r in resumed.results] == [x * x for x in range(12)]
    lines = [json.loads(line) for line in record.read_text().splitlines()]
    assert len({line["key"] for line in lines}) == len(params) == len(lines)


def _json_from_a_shell(code: str, **variables) -> dict:
    """Run ``code`` in a fresh Python whose environment is this one without glibc's
    ``MALLOC_*`` settings and ``PYTHONHASHSEED``, plus ``variables`` (as a user's shell
    would set them), and return the JSON object its last line prints."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_") and k != "PYTHONHASHSEED"}
    env.update(variables)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_workers_start_with_one_blas_thread_and_a_kept_heap_and_leave_this_environment_alone():
    # A shell's OPENBLAS_NUM_THREADS=2 must not reach the workers' BLAS (it is read once,
    # when a worker imports numpy, before dask sets the variables it was given); the
    # workers keep their freed heap (WORKER_MALLOC: fewer page faults), and none of
    # what they start with is left in this process's environment (dask's nanny writes
    # it there).
    code = ("import sys, os, json; sys.path.insert(0, %r); from fracrock.sweep import sweep; "
            "from tests.sweep_functions import blas_threads, environment_variable; "
            "names = ['MALLOC_TRIM_THRESHOLD_', 'MALLOC_MMAP_THRESHOLD_']; "
            "before = dict(os.environ); "
            "r = sweep(environment_variable, [dict(name=n) for n in names], workers=2); "
            "b = sweep(blas_threads, [{}], workers=2).results[0]; "
            "changed = sorted(k for k in set(before) | set(os.environ) if before.get(k) != os.environ.get(k)); "
            "print(json.dumps(dict(malloc=[x['value'] for x in r.results], blas=b, changed=changed)))"
            ) % str(Path(__file__).parents[1])
    found = _json_from_a_shell(code, OPENBLAS_NUM_THREADS="2", OMP_NUM_THREADS="2")
    malloc = sweep_module.WORKER_MALLOC
    assert found["malloc"] == [malloc["MALLOC_TRIM_THRESHOLD_"], malloc["MALLOC_MMAP_THRESHOLD_"]]
    assert found["blas"]["variables"] == dict(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    assert found["blas"]["threads"] in (1, None)  # None: numpy on a BLAS other than OpenBLAS
    # dask's own marker of its child processes is the only change.
    assert set(found["changed"]) <= {"__DASK_PARENT_PID"}


def test_a_restarted_worker_starts_as_the_first_and_leaves_this_environment_alone():
    # dask's nanny writes its workers' variables into this process's environment at every
    # start of a worker, restarts too (a crash, a memory-limit kill, client.restart()):
    # after the restart they must be gone again, and the new worker must start as the
    # first did (one BLAS thread, the kept heap).
    code = ("import sys, os, json; sys.path.insert(0, %r); import fracrock.sweep as s; "
            "from tests.sweep_functions import blas_threads, environment_variable; "
            "before = dict(os.environ); "
            "client = s._local_client(1)['client']; "
            "client.restart(); "
            "changed = sorted(k for k in set(before) | set(os.environ) if before.get(k) != os.environ.get(k)); "
            "trim = client.submit(environment_variable, 'MALLOC_TRIM_THRESHOLD_', pure=False).result(); "
            "blas = client.submit(blas_threads, pure=False).result(); "
            "print(json.dumps(dict(trim=trim['value'], blas=blas, changed=changed)))"
            ) % str(Path(__file__).parents[1])
    found = _json_from_a_shell(code, OPENBLAS_NUM_THREADS="2")
    assert set(found["changed"]) <= {"__DASK_PARENT_PID"}
    assert found["trim"] == sweep_module.WORKER_MALLOC["MALLOC_TRIM_THRESHOLD_"]
    assert found["blas"]["variables"]["OPENBLAS_NUM_THREADS"] == "1" and found["blas"]["threads"] in (1, None)


def test_runs_say_where_their_time_went(tmp_path):
    record = tmp_path / "runs.jsonl"
    t0 = time.time()
    params = [dict(n=n) for n in (200_000, 400_000)]
    for workers in (1, 2):
        runs = sweep(busy, params, workers=workers).runs
        for run in runs:
            # CPU of the run's own thread: positive, and no more than its wall seconds
            # (plus the clocks' resolution).
            assert 0 < run.cpu_seconds <= run.seconds + 1e-3
            assert t0 <= run.started <= time.time() and run.worker > 0
        assert (runs[0].worker == os.getpid()) == (workers == 1)
    first = sweep(busy, params, record=record, workers=1).runs
    assert sweep(busy, params, record=record, workers=1).runs == first  # the record keeps them


def test_claims_give_each_run_to_one_taker_in_order(tmp_path):
    """Two takers sharing one claims counter, in turns and out of turn, take every run
    exactly once, each in the runs' order (longest first, as given); once the counter
    is closed, a taker stops after its run in progress, and one that starts then takes
    nothing."""
    runs = [(f"key{i}", dict(x=i)) for i in range(7)]
    counter = str(tmp_path / "claims")
    _open_claims(counter)
    first, second = _claimed(runs, counter), _claimed(runs, counter)
    taken = {"first": [next(first)], "second": [next(second), next(second)]}
    taken["first"] += [next(first), next(first)]
    taken["second"].append(next(second))
    assert taken == {"first": [runs[0], runs[3], runs[4]], "second": [runs[1], runs[2], runs[5]]}
    _close_claims(counter)
    assert not os.path.exists(counter)
    assert list(first) == [] and list(second) == []  # run 6 left untaken: the sweep was over
    assert list(_claimed(runs, counter)) == []
    # A fresh counter: one taker alone takes every run, in order, and stops after the last.
    _open_claims(counter)
    assert list(_claimed(runs, counter)) == runs


def _take_all(runs, counter, start, taken):
    start.wait()  # every taker at the counter before any takes
    taken.put([key for key, _ in _claimed(runs, counter)])


def test_claims_of_processes_at_once_give_each_run_to_one_taker(tmp_path):
    """Four processes take from one claims counter at the same time, as fast as they
    can: every run is taken exactly once.  Without the lock (flock patched out) two
    processes read the same index and take the same run (hundreds of 8000 here)."""
    import multiprocessing

    runs = [(i, {}) for i in range(8000)]
    counter = str(tmp_path / "claims")
    _open_claims(counter)
    context = multiprocessing.get_context("fork")  # a start of milliseconds: the takers only take
    start, taken = context.Barrier(4), context.Queue()
    takers = [context.Process(target=_take_all, args=(runs, counter, start, taken)) for _ in range(4)]
    for taker in takers:
        taker.start()
    shares = [taken.get(timeout=60) for _ in takers]
    for taker in takers:
        taker.join(10)
    assert all(share for share in shares), "a taker took nothing: they did not take at once"
    assert sorted(key for share in shares for key in share) == list(range(len(runs)))


def test_batches_are_sized_by_cpu_seconds_unless_a_run_mostly_waited():
    # A run that waited for a core (loaded machine): its CPU seconds; a run that slept: its wall seconds.
    assert _work_seconds(Run({}, {}, None, seconds=1.0, cpu_seconds=0.2)) == 0.2
    assert _work_seconds(Run({}, {}, None, seconds=1.0, cpu_seconds=0.01)) == 1.0


def test_a_short_sweep_is_shared_once_with_the_same_results(tmp_path):
    params = PARAMS + [dict(n=10, scale=-1.0)]  # one run fails, among the others of its worker
    serial = sweep(fails_for_negative, params, workers=1)
    sweep(noisy_mean, [], workers=2)  # the cluster runs: no warning about its start
    record = tmp_path / "runs.jsonl"
    shared = sweep(fails_for_negative, params, record=record, workers=2, cost=lambda p: p["n"],
                   seconds_per_cost=1e-6)
    assert shared.engine == "dask.distributed" and shared.tasks == 2
    assert shared.predicted == pytest.approx(1e-6 * sum(p["n"] for p in params))
    assert shared.results == serial.results
    assert [run.error for run in shared.runs] == [run.error for run in serial.runs]
    assert "scale must be >= 0" in shared.failed[0].error and shared.failed[0].params == params[-1]
    assert [run.params for run in shared.runs] == [run.params for run in serial.runs]
    assert len(record.read_text().splitlines()) == len(params)
    for bad in (0.0, float("nan"), "1e-3", True):
        with pytest.raises(ValueError, match="seconds_per_cost must be a positive number"):
            sweep(noisy_mean, PARAMS, workers=2, seconds_per_cost=bad)


def test_a_sweep_shorter_than_a_cluster_start_runs_serially(monkeypatch):
    monkeypatch.setattr(sweep_module, "_running", lambda n_workers: False)  # as in a fresh process
    monkeypatch.setattr(sweep_module.os, "cpu_count", lambda: 4)
    result = sweep(noisy_mean, PARAMS, seconds_per_cost=1e-3)  # 6 ms predicted, workers left to choose
    assert result.engine == "serial" and result.workers == 1 and "ran serially" in result.note
    assert result.results == sweep(noisy_mean, PARAMS, workers=1).results
    # 4 workers pay their start back on runs of T when T (1 - 1/4) > the start.
    pays_back = sweep_module.CLUSTER_START_SECONDS * 4 / 3
    assert sweep_module._serial_is_sooner(0.99 * pays_back, 4) and not sweep_module._serial_is_sooner(1.01 * pays_back, 4)


def test_a_killed_shared_sweep_resumes_from_the_runs_it_sent(tmp_path):
    """A short sweep told to use 2 workers in a fresh process warns that it would finish
    sooner serially, then sends each run to the record as it finishes (not when its
    worker has no run left): killed midway, it has recorded fewer runs than a worker
    takes, and the resumed sweep runs only the rest."""
    record = tmp_path / "runs.jsonl"
    params = [dict(x=x, delay=0.3) for x in range(12)]  # 6 runs a worker, 1.8 s each
    err = _kill_a_sweep_midway(params, record, dict(workers=2, seconds_per_cost=1e-3), lines=2, timeout=120)
    assert "ShortSweepWarning" in err and "serially (one worker) it would finish sooner" in err
    done = len(Record(record))
    # Streamed: 2 or a few more.  Sent when a worker has no run left, they would come 6 at once.
    assert 2 <= done < 6, f"{done} runs recorded: not streamed as they finished"
    resumed = sweep(slow_square, params, record=record, workers=1)
    assert resumed.resumed == done
    assert [r["square"] for r in resumed.results] == [x * x for x in range(12)]


def test_a_share_sends_its_finished_runs_every_report_seconds():
    """A worker's runs: a finished run is sent once report_seconds have passed since it
    last sent, or with the next run to finish, whichever is later (a short run finished
    just before a long one waits for it), and the rest with its last run.  On a clock of
    our own (runs of 1/16 s and one of 1/2 s; binary fractions, exact sums)."""
    now = [0.0]

    def tick(x, seconds):
        now[0] += seconds
        return dict(x=x)

    durations = [0.0625] * 9 + [0.5, 0.0625]
    share = [(f"key{x}", dict(x=x, seconds=s)) for x, s in enumerate(durations)]
    sent = []
    lines = _run_share(tick, share, sent.append, 0.25, clock=lambda: now[0])
    # 4 runs fill 0.25 s, 4 more, then run 8 goes with the long run 9 (0.5625 s), and
    # the last run alone, when no run is left.
    assert [len(group) for group in sent] == [4, 4, 2, 1]
    assert [line for group in sent for line in group] == lines
    assert [_decode(line)[0] for line in lines] == [key for key, _ in share]
    assert [_decode(line)[1].result for line in lines] == [dict(x=x) for x in range(len(share))]
    # Runs longer than report_seconds: each sent as it finishes.
    sent.clear()
    _run_share(tick, [(f"k{x}", dict(x=x, seconds=0.5)) for x in range(3)], sent.append, 0.25,
               clock=lambda: now[0])
    assert [len(group) for group in sent] == [1, 1, 1]


def test_a_share_interrupted_by_a_run_sends_its_unsent_runs_first():
    """A run that raises past the run's own error handling (Ctrl-C: KeyboardInterrupt)
    stops the runs, but the runs finished before it and not yet sent are sent."""
    def run(x):
        if x == 2:
            raise KeyboardInterrupt
        return dict(x=x)

    sent = []
    share = [(f"key{x}", dict(x=x)) for x in range(4)]
    with pytest.raises(KeyboardInterrupt):
        _run_share(run, share, sent.append, 1e9, clock=lambda: 0.0)
    assert [[_decode(line)[0] for line in group] for group in sent] == [["key0", "key1"]]


def test_a_killed_shared_sweep_of_short_runs_resumes_from_the_groups_it_sent(tmp_path):
    """Runs of 0.05 s come back in groups (REPORT_SECONDS = 0.2 s): killed midway, the
    record holds the groups that came, and the resumed sweep runs only the rest."""
    record = tmp_path / "runs.jsonl"
    params = [dict(x=x, delay=0.05) for x in range(40)]  # 20 runs a worker, 1 s each
    _kill_a_sweep_midway(params, record, dict(workers=2, seconds_per_cost=1e-3), lines=1, timeout=120)
    done = len(Record(record))
    assert 1 <= done < len(params), f"{done} runs recorded: the sweep was not stopped midway"
    resumed = sweep(slow_square, params, record=record, workers=1)
    assert resumed.resumed == done
    assert [r["square"] for r in resumed.results] == [x * x for x in range(40)]


def test_a_worker_free_takes_the_runs_left_while_another_runs_a_slow_one():
    """One run much slower than its cost says (1.5 s of sleep, predicted twice a fast
    one): the other worker takes every remaining run as it gets free, so the slow run's
    worker runs that one alone.  Shares fixed in advance by the predicted costs
    (longest processing time first) would give it 3 of the 7 runs."""
    sweep(noisy_mean, [], workers=2)  # the cluster runs: no warning about its start
    params = [dict(x=x, delay=1.5 if x == 0 else 0.05) for x in range(7)]
    result = sweep(slow_square, params, workers=2, cost=lambda p: 2.0 if p["x"] == 0 else 1.0,
                   seconds_per_cost=1e-3)
    assert result.tasks == 2 and not result.failed
    assert [r["square"] for r in result.results] == [x * x for x in range(7)]
    slow = result.runs[0].worker
    assert [run.worker == slow for run in result.runs] == [True] + [False] * 6, result.runs
    # The fast worker's runs all ended before the slow one did: it never waited for it.
    end_of_slow = result.runs[0].started + result.runs[0].seconds
    assert all(run.started + run.seconds < end_of_slow for run in result.runs[1:])


def test_an_interrupted_sweep_leaves_no_runs_behind_on_the_workers(tmp_path, monkeypatch):
    """A sweep interrupted in this process (here: the first run that comes back raises,
    as a Ctrl-C would) stops its workers' takes: they end the runs in progress and take
    no other, so that the next sweep on the cluster does not wait behind them.  That
    next sweep, started at once with the same parameters while the old runs still
    finish and send their lines, returns its own runs: each reads a tag file as it
    starts, changed between the two sweeps.  Shares sent in advance would run all 10
    runs; a sweep that took the old sweep's lines would return "old" tags."""
    sweep(noisy_mean, [], workers=2)
    log, tag = tmp_path / "ran.txt", tmp_path / "tag.txt"
    tag.write_text("old")
    params = [dict(x=x, delay=0.3, log=str(log), tag_file=str(tag)) for x in range(10)]

    class Interrupted(Exception):
        pass

    def interrupted(line):
        raise Interrupted

    with monkeypatch.context() as patch:
        patch.setattr(sweep_module, "_decode", interrupted)
        with pytest.raises(Interrupted):
            sweep(tagged_square, params, workers=2, seconds_per_cost=1e-3)
    tag.write_text("new")
    again = sweep(tagged_square, params, workers=2, seconds_per_cost=1e-3)
    assert [r["square"] for r in again.results] == [x * x for x in range(10)]
    assert [r["tag"] for r in again.results] == ["new"] * 10
    # The old sweep ran the 2 runs that came back, the 2 in progress, and as many more
    # as the workers started before this process had closed the takes (a loaded
    # machine); the new sweep's tasks waited behind them, so they had all ended.
    ran = log.read_text().split("\n")
    old = [line for line in ran if line.startswith("old ")]
    assert 2 <= len(old) <= 6, ran
    assert sorted(int(line.split()[1]) for line in ran if line.startswith("new ")) == list(range(10))


def test_a_run_whose_worker_dies_is_run_again_and_the_sweep_ends(tmp_path):
    """A run that kills its worker process (a crash in compiled code) the first time it
    runs: dask restarts the worker and runs its task again, which finds that run
    claimed; the sweep runs it again after the others, and the results are the serial
    ones."""
    sweep(noisy_mean, [], workers=2)
    marker = tmp_path / "died"
    params = [dict(x=x, marker=str(marker)) for x in range(6)]
    result = sweep(dies_once, params, workers=2, seconds_per_cost=1e-3)
    assert marker.exists(), "no run died: the test tested nothing"
    assert not result.failed, result.failed
    assert [r["square"] for r in result.results] == [x * x for x in range(6)]
    assert result.tasks > 2  # a second round for the run lost with its worker


def test_a_run_that_always_kills_its_worker_fails_alone():
    """A slow run Z, a fast one Y and one X that kills its worker every time, on 2
    workers: in the first round Y's worker takes X after it and dies with Y unsent,
    so both go to the second round.  There each task takes one run, so that Y is not
    lost with X again: only X fails (LOST_RUN)."""
    sweep(noisy_mean, [], workers=2)
    cost = dict(Z=3.0, Y=2.0, X=1.0)
    params = [dict(x=0, delay=0.3), dict(x=1, delay=0.01), dict(x=2, die=True)]
    names = "ZYX"
    result = sweep(square_or_die, params, workers=2, cost=lambda p: cost[names[p["x"]]], seconds_per_cost=1e-3)
    assert [run.error for run in result.runs] == [None, None, sweep_module.LOST_RUN], result.runs
    assert result.results[:2] == [dict(square=0), dict(square=1)]


def test_a_task_that_dask_gives_up_on_loses_its_runs_and_the_sweep_returns():
    """A task whose retries die on worker after worker (many runs that kill their
    worker: a retry takes the next crashing run) is given up by dask (KilledWorker)
    after its allowed failures, 3 by default.  That task ends with no lines: its runs
    are lost like the runs of any dead worker, the sweep returns, exactly the crashing
    runs fail and the others are right.  The scheduler here allows no failure, so that
    the first death gives a KilledWorker (a worker's death costs a restart of 1-2 s:
    2 to 4 deaths instead of the 8 that 4 crashing runs take by default)."""
    sweep(noisy_mean, [], workers=2)
    client = sweep_module._LOCAL[2]["client"]

    def allow(failures, dask_scheduler=None):
        allowed, dask_scheduler.allowed_failures = dask_scheduler.allowed_failures, failures
        return allowed

    allowed = client.run_on_scheduler(allow, 0)
    try:
        params = [dict(x=x, die=x in (1, 2)) for x in range(4)]
        result = sweep(square_or_die, params, workers=2, seconds_per_cost=1e-3)
    finally:
        client.run_on_scheduler(allow, allowed)
    assert [run.ok for run in result.runs] == [True, False, False, True], result.runs
    assert {run.error for run in result.failed} == {sweep_module.LOST_RUN}
    assert [result.results[0], result.results[3]] == [dict(square=0), dict(square=9)]


def close_every_nanny_once_tasks_run(client, thread):
    """Close every nanny of the 2-worker local cluster once the sweep running in
    ``thread`` has tasks on its workers, then wait (60 s at most) for the sweep."""
    for _ in range(300):  # until its tasks run on the workers
        if any(client.processing().values()):
            break
        time.sleep(0.1)
    cluster = sweep_module._LOCAL[2]["cluster"]
    for nanny in list(cluster.workers.values()):
        cluster.sync(nanny.close)
    thread.join(60)


def test_local_workers_ignore_sigint_and_a_cluster_without_workers_is_replaced():
    """Ctrl-C in a terminal sends SIGINT to the whole process group, the local workers
    included: they ignore it (only this process sees the KeyboardInterrupt).  A cluster
    whose nannies have closed all the same (as a worker stopped by SIGINT closed its
    nanny; here closed by hand while a sweep runs) never gets its workers back: the
    sweep running then returns, its runs not run failed (CLUSTER_LOST), and the next sweep
    starts a fresh cluster, instead of either waiting for ever."""
    import threading

    sweep(noisy_mean, [], workers=2)
    client = sweep_module._LOCAL[2]["client"]
    client.wait_for_workers(2, timeout=60)  # a worker killed by a test before may still be starting
    pids = sorted(client.run(os.getpid).values())
    for pid in pids:
        os.kill(pid, signal.SIGINT)
    time.sleep(1.0)
    assert sorted(client.run(os.getpid).values()) == pids  # the same processes, alive

    def in_a_thread(delay):
        out = []

        def run():
            with warnings.catch_warnings():  # a fresh cluster for a short sweep: as told
                warnings.simplefilter("ignore", ShortSweepWarning)
                out.append(sweep(slow_square, [dict(x=x, delay=delay) for x in range(4)], workers=2,
                                 seconds_per_cost=1e-3))

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        return thread, out

    thread, lost = in_a_thread(delay=2.0)
    close_every_nanny_once_tasks_run(client, thread)
    assert lost, "the sweep hung on a cluster that lost its workers"
    # A closing worker ends its run in progress (at most one each): the others were lost.
    errors = [run.error for run in lost[0].runs]
    assert set(errors) <= {None, sweep_module.CLUSTER_LOST} and errors.count(sweep_module.CLUSTER_LOST) >= 2, errors
    assert all(run.result == dict(square=x * x) for x, run in enumerate(lost[0].runs) if run.ok)
    thread, done = in_a_thread(delay=0.01)
    thread.join(60)
    assert done, "the next sweep hung on a cluster without workers"
    assert [r["square"] for r in done[0].results] == [x * x for x in range(4)]
    assert sweep_module._LOCAL[2]["client"] is not client


def test_local_workers_preload_this_module_and_freeze_their_imports():
    """A local cluster's workers import fracrock.sweep as they start (preload) and take
    their imports' objects out of the garbage collector's reach (gc.freeze): without it
    a full collection walks them all in a run or in the event loop.  A fresh cluster
    (one cached by an earlier test may have been frozen by a warm-up), no warm-up, and
    two runs of a short sweep given once, one taken by each worker: both workers froze by
    themselves."""
    assert "fracrock.sweep" in sweep_module.LOCAL_CLUSTER_CONFIG["distributed.worker.preload"]
    sweep_module.close_local_clusters()
    try:
        with pytest.warns(ShortSweepWarning):
            # Runs of 0.5 s: each worker takes one before the other could take both.
            found = sweep(frozen_objects, [dict(i=0, delay=0.5), dict(i=1, delay=0.5)], workers=2,
                          cost=lambda params: 1.0, seconds_per_cost=1e-3)
    finally:
        sweep_module.close_local_clusters()
    assert found.tasks == 2, found
    assert len({r["pid"] for r in found.results}) == 2, found.results
    assert all(r["frozen"] > 10_000 for r in found.results), found.results


def test_a_users_preload_given_as_one_name_is_kept_before_this_module():
    """dask reads DASK_DISTRIBUTED__WORKER__PRELOAD=json as the string "json", not a
    list: a local cluster's workers then preload json, then fracrock.sweep (spread into
    its letters, "j", "s", ... the workers could not start), and a preload-argv of one
    list per module gets one for fracrock.sweep (one list for two modules: dask refuses
    to start the workers)."""
    import dask

    keys = ["distributed.worker.preload", "distributed.worker.preload-argv"]
    sweep_module.close_local_clusters()
    try:
        with dask.config.set({keys[0]: "json", keys[1]: [[]]}):
            found = sweep(dask_setting, [dict(key=key) for key in keys], workers=2).results
    finally:
        sweep_module.close_local_clusters()
    assert [r["value"] for r in found] == [["json", "fracrock.sweep"], [[], []]]


def test_worker_command_keeps_the_users_preloads():
    """The command's workers preload what this process's dask configuration says, then
    fracrock.sweep; a preload-argv of one list per module gets an empty one for ours."""
    import dask

    def variable(name):
        words = shlex.split(sweep_module.worker_command("tcp://h:1", n_workers=1))
        found = [word.split("=", 1)[1] for word in words if word.startswith(name + "=")]
        return json.loads(found[0]) if found else None

    assert variable("DASK_DISTRIBUTED__WORKER__PRELOAD") == ["fracrock.sweep"]
    assert variable("DASK_DISTRIBUTED__WORKER__PRELOAD_ARGV") is None
    with dask.config.set({"distributed.worker.preload": "json"}):
        assert variable("DASK_DISTRIBUTED__WORKER__PRELOAD") == ["json", "fracrock.sweep"]
    with dask.config.set({"distributed.worker.preload": ["json", "fracrock.sweep"]}):
        assert variable("DASK_DISTRIBUTED__WORKER__PRELOAD") == ["json", "fracrock.sweep"]
    with dask.config.set({"distributed.worker.preload": ["json", "csv"],
                          "distributed.worker.preload-argv": [["--a"], ["--b"]]}):
        assert variable("DASK_DISTRIBUTED__WORKER__PRELOAD") == ["json", "csv", "fracrock.sweep"]
        assert variable("DASK_DISTRIBUTED__WORKER__PRELOAD_ARGV") == [["--a"], ["--b"], []]


def test_a_cluster_that_fails_to_start_leaves_no_scratch_folder(monkeypatch, tmp_path):
    # The scratch folder is made before the cluster; a start that raises must take it away.
    import distributed
    import tempfile

    made = []

    def mkdtemp(prefix=""):
        path = tmp_path / f"{prefix}{len(made)}"
        path.mkdir()
        made.append(path)
        return str(path)

    class NoCluster:
        def __init__(self, *args, **kwargs):
            raise OSError("no free port")

    monkeypatch.setattr(tempfile, "mkdtemp", mkdtemp)
    monkeypatch.setattr(distributed, "LocalCluster", NoCluster)
    with pytest.raises(OSError, match="no free port"):
        sweep_module._local_client(7)
    assert len(made) == 1 and not made[0].exists()
    assert 7 not in sweep_module._LOCAL


def test_worker_command_starts_workers_as_a_local_cluster_starts_them(tmp_path):
    # The documented way to start workers for `scheduler=`: a scheduler and the command's
    # workers, then a sweep on them sees one BLAS thread, the kept heap and the quieter
    # housekeeping (the profiler off), even from a shell that says OPENBLAS_NUM_THREADS=2.
    with pytest.raises(ValueError, match="n_workers must be a positive integer"):
        sweep_module.worker_command("tcp://127.0.0.1:8786", n_workers=0)
    with pytest.raises(ValueError, match="scheduler must be an address"):
        sweep_module.worker_command("")
    # Without n_workers, dask counts the cores where the workers run, not where the
    # command was printed; a shell reads the address back as one word, whatever it holds.
    words = shlex.split(sweep_module.worker_command("tcp://[::1]:8786 ; echo x"))
    assert words[words.index("worker") + 1] == "tcp://[::1]:8786 ; echo x"
    assert words[words.index("--nworkers") + 1] == "-1"
    assert "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False" in words
    words = shlex.split(sweep_module.worker_command("tcp://h:1", n_workers=3))
    assert words[words.index("--nworkers") + 1] == "3"
    address_file = tmp_path / "scheduler.json"
    env = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}
    env.update(OPENBLAS_NUM_THREADS="2", PYTHONPATH=os.pathsep.join([str(Path(__file__).parents[1]),
                                                                      env.get("PYTHONPATH", "")]))
    scheduler = subprocess.Popen(["dask", "scheduler", "--port", "0", "--no-dashboard",
                                  "--scheduler-file", str(address_file)], env=env, stderr=subprocess.DEVNULL)
    workers = None
    try:
        deadline = time.time() + 60
        while not address_file.exists() and time.time() < deadline:
            time.sleep(0.1)
        address = json.loads(address_file.read_text())["address"]
        command = sweep_module.worker_command(address, n_workers=1)
        workers = subprocess.Popen(["bash", "-c", "exec env " + command + " --no-dashboard"], env=env,
                                   stderr=subprocess.DEVNULL)
        from distributed import Client

        with Client(address) as client:
            client.wait_for_workers(1, timeout=60)
        found = sweep(blas_threads, [{}], scheduler=address).results[0]
        assert found["threads"] in (1, None) and found["variables"]["OPENBLAS_NUM_THREADS"] == "1"
        names = ["MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_"]
        values = [r["value"] for r in sweep(environment_variable, [dict(name=n) for n in names],
                                            scheduler=address).results]
        assert values == [sweep_module.WORKER_MALLOC[n] for n in names]
        assert sweep(dask_setting, [dict(key="distributed.worker.profile.enabled")],
                     scheduler=address).results[0]["value"] is False
        # Preloaded: fracrock.sweep's dask_setup froze the worker's imports.
        assert sweep(frozen_objects, [{}], scheduler=address).results[0]["frozen"] > 10_000
    finally:
        for process in (workers, scheduler):
            if process is not None:
                process.terminate()
                process.wait(timeout=30)


def test_a_serial_sweep_does_not_import_distributed():
    """A sweep run in this process (one worker, or a short sweep predicted to finish
    before a cluster could start) never needs dask: importing distributed costs about
    1 s of CPU where Python writes no bytecode, more than paper 1's whole table.  In a
    fresh interpreter, both serial paths leave distributed unimported."""
    code = (
        "import sys\n"
        "from fracrock.sweep import sweep\n"
        "from tests.sweep_functions import slow_square\n"
        "params = [dict(x=x, delay=0.0) for x in range(3)]\n"
        "one = sweep(slow_square, params, workers=1, seconds_per_cost=1e-3)\n"
        "short = sweep(slow_square, params, seconds_per_cost=1e-3)\n"
        "assert one.engine == short.engine == 'serial', (one.engine, short.engine)\n"
        "assert [r['square'] for r in one.results] == [0, 1, 4], one.results\n"
        "print('distributed' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         cwd=Path(__file__).resolve().parents[1])
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("warm_name", ["tests.sweep_functions.logged_warm",
                                       "tests.sweep_functions.reexported_logged_warm"])
def test_workers_started_in_the_background_are_waited_for_warmed_once_and_used(tmp_path, monkeypatch, warm_name):
    """start_workers returns before the cluster exists (the workers start while the
    script goes on); the next sweep on that many workers waits for them, uses that
    cluster rather than running serially or warning (its runs predicted shorter than a
    cluster's start), and does not warm its workers again: the warm-up, given by name
    (its own, or a re-export's, as ``dem.lab.warm_kernels``), ran once in each worker.
    The results are the serial ones."""
    sweep_module.close_local_clusters()
    log = tmp_path / "warm.log"
    monkeypatch.setenv("FRACROCK_TEST_WARM_LOG", str(log))
    assert sweep_module.start_workers(2, warm=warm_name)
    assert 2 not in sweep_module._LOCAL  # still starting: spawning a worker takes a second or more
    from tests.sweep_functions import logged_warm

    serial = sweep(noisy_mean, PARAMS, workers=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ShortSweepWarning)
        result = sweep(noisy_mean, PARAMS, workers=2, warm=logged_warm, seconds_per_cost=1e-6)
    assert result.engine == "dask.distributed" and result.results == serial.results
    warmed = log.read_text().split()
    assert len(warmed) == 2 and len(set(warmed)) == 2, warmed  # each worker once, not again by the sweep
    workers = sweep_module._LOCAL[2]["client"].run(os.getpid)
    assert sorted(warmed) == sorted(str(pid) for pid in workers.values())
    assert {run.worker for run in result.runs} <= set(workers.values())


def test_a_background_start_that_fails_is_the_next_sweeps_error():
    """A warm-up named by a module that does not import fails in the workers, in the
    background: the next sweep raises that error (and the one after runs)."""
    sweep_module.close_local_clusters()
    assert sweep_module.start_workers(2, warm="tests.no_such_module.warm")
    with pytest.raises(ModuleNotFoundError, match="tests.no_such_module"):
        sweep(noisy_mean, PARAMS[:2], workers=2)
    assert sweep(noisy_mean, PARAMS[:2], workers=2).results == sweep(noisy_mean, PARAMS[:2], workers=1).results


def test_start_workers_bad_arguments():
    assert sweep_module.start_workers(1) is False  # a serial sweep needs no workers
    assert not sweep_module._STARTING
    with pytest.raises(ValueError, match="workers must be a positive integer"):
        sweep_module.start_workers(0)
    with pytest.raises(ValueError, match="warm must be a function or its dotted name"):
        sweep_module.start_workers(2, warm="warm_kernels")


def test_a_batched_sweep_on_a_cluster_that_lost_its_workers_returns():
    """A sweep scheduled as it runs (no prediction: batches) on a local cluster whose
    nannies all close while it runs: it returns, the runs not run failed
    (CLUSTER_LOST), instead of waiting for ever for the tasks in flight; the next sweep
    starts a fresh cluster."""
    import threading

    sweep(noisy_mean, [], workers=2)
    client = sweep_module._LOCAL[2]["client"]
    client.wait_for_workers(2, timeout=60)  # a worker killed by a test before may still be starting
    out = []
    params = [dict(x=x, delay=2.0) for x in range(6)]
    thread = threading.Thread(target=lambda: out.append(sweep(slow_square, params, workers=2)), daemon=True)
    thread.start()
    close_every_nanny_once_tasks_run(client, thread)
    assert out, "the batched sweep hung on a cluster that lost its workers"
    errors = [run.error for run in out[0].runs]
    # A closing worker ends its run in progress (at most one each): the others were lost.
    assert set(errors) <= {None, sweep_module.CLUSTER_LOST} and errors.count(sweep_module.CLUSTER_LOST) >= 4, errors
    assert all(run.result == dict(square=x * x) for x, run in enumerate(out[0].runs) if run.ok)
    again = sweep(slow_square, [dict(x=x, delay=0.0) for x in range(4)], workers=2)
    assert [r["square"] for r in again.results] == [x * x for x in range(4)]
    assert sweep_module._LOCAL[2]["client"] is not client


def test_a_batched_task_that_dask_gives_up_on_fails_its_runs_and_the_sweep_goes_on():
    """Scheduled as it runs (batches), a run that kills its worker every time: dask
    gives its task up (KilledWorker, here at the first death) and the sweep reports
    that task's runs failed (KILLED_TASK) and returns the others, instead of raising.
    With no failure allowed, a task that waited on the same worker when it died is
    given up too (dask had handed both tasks to that worker): such a run fails alike,
    never with a wrong result."""
    sweep(noisy_mean, [], workers=2)
    client = sweep_module._LOCAL[2]["client"]
    client.wait_for_workers(2, timeout=60)

    def allow(failures, dask_scheduler=None):
        allowed, dask_scheduler.allowed_failures = dask_scheduler.allowed_failures, failures
        return allowed

    allowed = client.run_on_scheduler(allow, 0)
    try:
        params = [dict(x=x, die=x == 1) for x in range(4)]
        result = sweep(square_or_die, params, workers=2)
    finally:
        client.run_on_scheduler(allow, allowed)
    assert result.tasks >= 2
    assert result.runs[1].error == sweep_module.KILLED_TASK
    assert all(run.error == sweep_module.KILLED_TASK for run in result.failed), result.failed
    assert all(run.result == dict(square=x * x) for x, run in enumerate(result.runs) if run.ok)
    assert sum(run.ok for run in result.runs) >= 2, result.runs  # the other worker's runs came back


def test_workers_do_not_run_the_main_script_and_its_file_stays_while_they_start(tmp_path):
    """A script with no ``if __name__ == "__main__":`` guard starts workers in the
    background and goes on: its spawned workers must not run it again (each would log
    its pid and start a cluster of its own), and the script's ``__file__`` must stay
    while they start (it was deleted during each spawn, and a script's
    ``Path(__file__)`` raised NameError in 1 of 4 runs)."""
    log = tmp_path / "ran.log"
    script = tmp_path / "unguarded.py"
    script.write_text(
        "import os, sys, json\n"
        f"sys.path.insert(0, {str(Path(__file__).parents[1])!r})\n"
        f"open({str(log)!r}, 'a').write(f'{{os.getpid()}}\\n')\n"
        "import fracrock.sweep as s\n"
        "from tests.sweep_functions import slow_square\n"
        "main = sys.modules['__main__']\n"
        "s.start_workers(2)\n"
        "looks = missing = 0\n"
        "while s._STARTING[2]['thread'].is_alive():  # the whole start, spawns included\n"
        "    looks += 1\n"
        "    missing += not hasattr(main, '__file__')\n"
        "r = s.sweep(slow_square, [dict(x=x, delay=0.0) for x in range(4)], workers=2)\n"
        "workers = sorted(s._LOCAL[2]['client'].run(os.getpid).values())\n"
        "print(json.dumps(dict(looks=looks, missing=missing, engine=r.engine, workers=workers,\n"
        "                      squares=[x['square'] for x in r.results])))\n")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    found = json.loads(out.stdout.strip().splitlines()[-1])
    assert found["engine"] == "dask.distributed" and found["squares"] == [0, 1, 4, 9]
    assert found["looks"] > 0 and found["missing"] == 0, found
    ran = log.read_text().split()
    assert len(ran) == 1 and not set(ran) & {str(pid) for pid in found["workers"]}, (ran, found["workers"])


def test_a_batched_sweep_keeps_the_runs_that_ended_as_it_found_the_cluster_lost(monkeypatch):
    """A batched sweep looks whether its cluster has a worker left each second that no
    task ends; a task that ends between that second's wait and the look is queued
    already, and its runs came back: they are recorded, and only the others fail
    (CLUSTER_LOST).  Here the look (``_has_workers``) says "none left" once a task has
    ended while it looked, so the race is certain: the runs take 1.5 s, the first wait
    1 s."""
    sweep(noisy_mean, [], workers=2)
    client = sweep_module._LOCAL[2]["client"]
    client.wait_for_workers(2, timeout=60)

    def lost_once_a_task_ended(entry):
        for _ in range(300):
            if any(state.status == "finished" for state in list(client.futures.values())):
                break
            time.sleep(0.1)
        time.sleep(1.0)  # for the client to queue the task that ended (its done callback, on a thread)
        return False

    monkeypatch.setattr(sweep_module, "_has_workers", lost_once_a_task_ended)
    params = [dict(x=x, delay=1.5) for x in range(6)]
    result = sweep(slow_square, params, workers=2)
    ok = [x for x, run in enumerate(result.runs) if run.ok]
    assert ok and all(result.runs[x].result == dict(square=x * x) for x in ok), result.runs
    assert all(run.error == sweep_module.CLUSTER_LOST for run in result.runs if not run.ok)
    assert len(ok) < len(params)  # the cluster was found lost with runs left


def _worker_processes() -> list:
    """This process's spawned worker processes (not multiprocessing's resource tracker)."""
    import psutil

    children = []
    for child in psutil.Process().children(recursive=True):
        try:
            if "spawn_main" in " ".join(child.cmdline()):
                children.append(child)
        except psutil.NoSuchProcess:  # ended as we looked
            pass
    return children


def test_closing_the_clusters_right_after_a_background_start_leaves_nothing_behind():
    """close_local_clusters() called while start_workers' start is in flight waits for
    it, then closes that cluster too: no cluster, no start, no worker process left (a
    closed cluster's workers end as it closes; a second at most, looked at for 10)."""
    sweep_module.close_local_clusters()
    assert sweep_module.start_workers(2)
    sweep_module.close_local_clusters()
    assert not sweep_module._LOCAL and not sweep_module._STARTING
    for _ in range(100):
        if not _worker_processes():
            break
        time.sleep(0.1)
    assert not _worker_processes()


def test_two_background_starts_of_one_size_make_one_cluster():
    """start_workers twice for the same worker count: the second start waits for the
    first and finds its cluster running, so the next sweep runs on that one cluster of
    two worker processes, and no start is left in flight."""
    sweep_module.close_local_clusters()
    assert sweep_module.start_workers(2) and sweep_module.start_workers(2)
    result = sweep(noisy_mean, PARAMS[:2], workers=2)
    assert result.engine == "dask.distributed" and result.results == sweep(noisy_mean, PARAMS[:2], workers=1).results
    assert not sweep_module._STARTING and list(sweep_module._LOCAL) == [2]
    workers = sweep_module._LOCAL[2]["client"].run(os.getpid)
    assert sorted(p.pid for p in _worker_processes()) == sorted(workers.values())
