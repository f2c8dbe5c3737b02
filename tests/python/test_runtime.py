"""hmpc.plan() as a long-running call: it releases the interpreter lock, stops on Ctrl-C and on
an exception from on_step, and does not leak over repeated plans."""

import concurrent.futures
import gc
import os
import signal
import subprocess
import sys
import textwrap
import threading

import pytest

import hmpc
from conftest import scenario_path, without_times


def test_other_threads_run_while_a_plan_runs(u_shape):
    counter = [0]
    started = threading.Event()
    stop = threading.Event()

    def count():
        started.set()
        while not stop.is_set():
            counter[0] += 1

    thread = threading.Thread(target=count)
    thread.start()
    started.wait()
    try:
        before = counter[0]
        result = hmpc.plan(u_shape)
        after = counter[0]
    finally:
        stop.set()
        thread.join()
    assert result.reached
    # Without the lock released, the counting thread could not run during the plan.
    assert after > before


def test_plans_in_threads_give_the_answers_of_plans_in_turn():
    paths = [scenario_path("u_shape"), scenario_path("two_boxes_gap")]
    in_turn = [without_times(hmpc.plan(path).json) for path in paths]
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        together = list(pool.map(lambda path: without_times(hmpc.plan(path).json), paths * 2))
    assert together == in_turn * 2


def test_an_exception_in_on_step_stops_the_plan(u_shape):
    seen = []

    def on_step(step):
        seen.append(step["k"])
        if step["k"] == 2:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        hmpc.plan(u_shape, on_step=on_step)
    assert seen == [0, 1, 2]


def test_a_signal_during_a_plan_raises_keyboard_interrupt(u_shape):
    seen = []

    def on_step(step):
        seen.append(step["k"])
        if step["k"] == 1:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        hmpc.plan(u_shape, on_step=on_step)
    assert seen == [0, 1]
    assert hmpc.plan(u_shape).reached  # and the next plan is unaffected


# A plan of some 5 s on a quiet machine: 37 steps among 80 pillars at horizon 16.
LONG_PLAN = "generated/forest_80"
LONG_PLAN_OVERRIDES = {"horizon": 16}


def test_ctrl_c_stops_a_long_plan_in_another_process():
    # The child reports its first step, the parent sends SIGINT, and the child must end with
    # KeyboardInterrupt before the plan returns.
    script = textwrap.dedent(f"""
        import sys
        import hmpc
        def on_step(step):
            if step["k"] == 0:
                print("step 0", flush=True)
        try:
            hmpc.plan({scenario_path(LONG_PLAN)!r}, on_step=on_step, **{LONG_PLAN_OVERRIDES!r})
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
    """)
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                             env=dict(os.environ))
    assert child.stdout.readline() == "step 0\n"
    child.send_signal(signal.SIGINT)
    rest = child.stdout.read()
    assert child.wait(timeout=300) == 3
    assert rest == "interrupted\n"


def rss_kib():
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs /proc")
def test_repeated_plans_do_not_grow_the_process():
    path = scenario_path("two_boxes_gap")
    for _ in range(5):  # allocator pools and caches settle
        hmpc.plan(path).trajectory
    gc.collect()
    before = rss_kib()
    for _ in range(40):
        result = hmpc.plan(path)
        result.trajectory, result.states, result.inputs, result.predicted_positions
    del result
    gc.collect()
    grown = rss_kib() - before
    # One plan's result is some 150 KiB of Python objects: kept 40 times, RSS grows 5.8 MiB.
    assert grown < 2048, f"RSS grew by {grown} KiB over 40 plans"
