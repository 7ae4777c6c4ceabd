"""Ctrl-C stops mgtcal.run at once, as it stops `mgtcal run`: the run ends cleanly (finished
points written, as after a kill) and KeyboardInterrupt is raised, rather than after the last trial."""
import os
import signal
import subprocess
import sys
import time

from conftest import SMALL_SCENARIO

# Ten million trials of the small scenario take hours on one thread: only an interrupt ends it soon.
SCRIPT = """
import sys
import mgtcal
try:
    mgtcal.run(sys.argv[1], trials=10_000_000, threads=1, out=sys.argv[2])
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(3)
"""


def test_ctrl_c_stops_a_run(tmp_path):
    out = tmp_path / "run"
    child = subprocess.Popen([sys.executable, "-c", SCRIPT, str(SMALL_SCENARIO), str(out)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not out.exists() and child.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(1.0)  # into the trials
    assert child.poll() is None, child.communicate()
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=60)
    assert child.returncode == 3, stderr
    assert stdout == "KeyboardInterrupt\n"
    assert time.monotonic() - sent < 10
    # The point's temporary files (trials in flight, its per-trial CSV) are removed on the way out.
    left = [name for _, _, names in os.walk(out) for name in names if ".tmp-" in name]
    assert not left, left
