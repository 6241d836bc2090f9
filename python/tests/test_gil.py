"""Long calls release the GIL: another Python thread keeps running."""

import threading
import time

import hmauv

from conftest import REPO


def test_run_releases_the_gil():
    # One call of a few hundred ms: the 80 s spiral run for 400 s.
    sc = hmauv.load_scenario(REPO / "scenarios" / "spiral.toml").with_settings(duration_s=400.0)
    stamps = []
    span = {}
    started = threading.Event()

    def work():
        started.set()
        t0 = time.perf_counter()
        hmauv.run(sc)
        span["call"] = (t0, time.perf_counter())

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    while t.is_alive():
        stamps.append(time.perf_counter())
    t.join()
    t0, t1 = span["call"]
    inside = [s for s in stamps if t0 <= s <= t1]
    gaps = [b - a for a, b in zip([t0] + inside, inside + [t1])]
    # Holding the GIL through the call would stop this thread for all of it;
    # released, this thread runs on beside it.
    assert t1 - t0 > 0.1
    assert max(gaps) < 0.25 * (t1 - t0), (max(gaps), t1 - t0)
