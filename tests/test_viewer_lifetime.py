"""The live viewer's meshcat server (a child process) dies with its parent, whatever kills
the parent: ``avianid replay DIR --open`` killed by SIGKILL, SIGTERM or SIGHUP leaves no
process listening on its ports; while it runs, it listens on 127.0.0.1 only."""

from __future__ import annotations

import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from avianid.jobs import PerchOptions, perch_job, write_result
from tests.test_viz_meshcat import _listening_sockets, _process_tree, _socket_inodes

ROOT = Path(__file__).resolve().parents[1]
STARTUP_TIMEOUT_S = 300.0
"""How long the replay may take to come up on a loaded machine (a bound, not asserted)."""
EXIT_TIMEOUT_S = 60.0
"""How long the orphaned server may take to notice (a bound, not asserted)."""

pytestmark = pytest.mark.skipif(not Path("/proc/net/tcp").exists(),
                                reason="needs Linux /proc to find the server and its sockets")


@pytest.fixture(scope="module")
def result_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay") / "perch"
    write_result(out, perch_job(PerchOptions()))
    return out


def _running(pid: int) -> bool:
    """``pid`` exists and is not a zombie (an orphan waits for init to reap it)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGHUP],
                         ids=lambda s: signal.Signals(s).name)
def test_server_exits_when_replay_open_is_killed(result_dir, sig):
    env = dict(os.environ, PYTHONUNBUFFERED="1", MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    parent = subprocess.Popen([sys.executable, "-m", "avianid", "replay", str(result_dir),
                               "--open", "--max-frames", "5"], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, env=env, cwd=ROOT)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(ln) for ln in parent.stdout] + [lines.put(None)],
                     daemon=True).start()
    seen = []
    try:
        while True:
            line = lines.get(timeout=STARTUP_TIMEOUT_S)
            assert line is not None, "".join(seen)
            seen.append(line)
            m = re.search(r"meshcat replay at http://127\.0\.0\.1:(\d+)/static/", line)
            if m:
                web_port = int(m.group(1))
                break
        server = _process_tree(parent.pid) - {parent.pid}
        assert server, "no server process"
        listening = _listening_sockets()
        inodes = _socket_inodes(server) & set(listening)
        mine = [listening[i] for i in inodes]
        assert web_port in {p for _, p in mine} and len(mine) >= 2, mine  # web + zmq
        assert all(ip == "127.0.0.1" for ip, _ in mine), mine
        parent.send_signal(sig)
        assert parent.wait(timeout=60) == -sig
        # the server's listening sockets are checked by inode: other users' viewers may
        # listen on the same default ports meanwhile
        deadline = time.monotonic() + EXIT_TIMEOUT_S
        while time.monotonic() < deadline and (
                any(_running(p) for p in server) or inodes & set(_listening_sockets())):
            time.sleep(0.2)
        alive = [p for p in server if _running(p)]
        assert not alive, f"server still running after the parent's {signal.Signals(sig).name}"
        assert not inodes & set(_listening_sockets())
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
