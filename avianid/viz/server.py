"""Live meshcat viewer whose server listens on the loopback interface only.

meshcat's own server (``meshcat.servers.zmqserver``) binds its ZeroMQ socket to the host
it is given (127.0.0.1 by default) but starts its web server with
``Application.listen(port)``, which binds *every* interface: anyone on the network could
open the viewer.  :func:`main` runs the same bridge with its web application's ``listen``
pinned to 127.0.0.1; :class:`LiveViewer` starts it as a child process
(``python -m avianid.viz.server``), connects a meshcat ``Visualizer`` to it and stops it
on :meth:`LiveViewer.close` (or at interpreter exit).

The server also exits when its parent dies, however it dies (SIGKILL, SIGTERM, SIGHUP, a
crash): the parent holds the write end of a pipe on the server's stdin and never writes;
the kernel closes it when the parent dies, and the server exits on end-of-file.  A pipe,
not ``PR_SET_PDEATHSIG``: that fires when the *thread* that started the child ends, and it
is Linux-only.

Usage (a script or a notebook)::

    with LiveViewer() as viewer:
        print(viewer.url)          # http://127.0.0.1:7000/static/
        viewer.show(replay)        # draws and plays; a browser tab keeps it
        viewer.open()              # or open the URL yourself / viewer.jupyter_cell()
        input("press Enter to stop")
"""

from __future__ import annotations

import contextlib
import io
import os
import queue
import subprocess
import sys
import threading
import weakref
from pathlib import Path

from ..errors import AvianidError

LOOPBACK = "127.0.0.1"
_REPLY_TIMEOUT_MS = 30_000


def _loopback_bridge():
    """meshcat's ZMQ <-> WebSocket bridge with every listening socket on 127.0.0.1."""
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LoopbackBridge(ZMQWebSocketBridge):
        def make_app(self):
            app = super().make_app()
            listen = app.listen

            # meshcat calls app.listen(port) -- all interfaces; pin the address instead of
            # copying meshcat's handler table (which differs between versions).
            def listen_loopback(port, address=None, **kwargs):
                return listen(port, address=LOOPBACK, **kwargs)

            app.listen = listen_loopback
            return app

    return LoopbackBridge(zmq_url=None, host=LOOPBACK)


_EXIT_WITH_STDIN = "--exit-at-stdin-eof"


def _exit_at_eof(stream) -> None:
    """Block until ``stream`` reaches end-of-file (the parent closed it or died), then exit."""
    while stream.read(65536):
        pass
    os._exit(0)  # the bridge's event loop would otherwise keep the process alive


def main(argv: list[str] | None = None) -> None:
    """Run the loopback meshcat server; prints ``zmq_url=...`` and ``web_url=...``.

    argv: ``["--exit-at-stdin-eof"]``: exit when stdin closes (how :class:`LiveViewer`
    ties the server's life to its own); default ``sys.argv[1:]``.
    """
    argv = sys.argv[1:] if argv is None else argv
    if _EXIT_WITH_STDIN in argv:
        threading.Thread(target=_exit_at_eof, args=(sys.stdin.buffer,), daemon=True).start()
    bridge = _loopback_bridge()
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


def _stop(proc: subprocess.Popen) -> None:
    with contextlib.suppress(OSError):
        proc.stdin.close()  # the server exits at end-of-file; terminate() in case it hangs
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)


class LiveViewer:
    """A meshcat server on 127.0.0.1 (a child process) and a Visualizer connected to it.

    ``url``: the page to open in a browser on this machine.  ``show(replay)`` draws a
    :class:`~avianid.jobs.replay.ReplayData` and plays it; ``close()`` stops the server.
    Use it as a context manager.  ``vis`` is the meshcat ``Visualizer`` for custom
    drawing.  ``startup_timeout_s``: how long to wait for the server to come up.
    """

    def __init__(self, *, startup_timeout_s: float = 30.0) -> None:
        import meshcat
        import zmq

        env = dict(os.environ)
        # The child must import this very avianid (and meshcat), wherever they come from.
        package_parent = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join(
            p for p in (package_parent, env.get("PYTHONPATH", "")) if p)
        self._proc = subprocess.Popen(
            [sys.executable, "-u", "-m", "avianid.viz.server", _EXIT_WITH_STDIN],
            stdin=subprocess.PIPE,  # never written: closed by the OS when we die
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
            env=env, start_new_session=True)  # a notebook interrupt must not kill it
        self._finalizer = weakref.finalize(self, _stop, self._proc)
        lines: queue.Queue = queue.Queue()

        def drain(stream):  # read the two URL lines, then keep the pipe from filling up
            for raw in stream:
                lines.put(raw.decode("utf-8", "replace").strip())
            lines.put(None)

        threading.Thread(target=drain, args=(self._proc.stdout,), daemon=True).start()
        urls = {}
        try:
            while len(urls) < 2:
                line = lines.get(timeout=startup_timeout_s)
                if line is None:
                    raise AvianidError("the meshcat server exited before it was ready "
                                       f"(exit status {self._proc.wait()})")
                key, _, value = line.partition("=")
                if key in ("zmq_url", "web_url"):
                    urls[key] = value
        except queue.Empty:
            self.close()
            raise AvianidError(f"the meshcat server did not start within "
                               f"{startup_timeout_s} s") from None
        except BaseException:
            self.close()
            raise
        self.zmq_url = urls["zmq_url"]
        self._url = urls["web_url"]
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL itself
            self.vis = meshcat.Visualizer(zmq_url=self.zmq_url)
        # A dead server must raise (zmq.Again) rather than block the caller forever.
        self.vis.window.zmq_socket.setsockopt(zmq.RCVTIMEO, _REPLY_TIMEOUT_MS)
        self.vis.window.zmq_socket.setsockopt(zmq.SNDTIMEO, _REPLY_TIMEOUT_MS)

    @property
    def url(self) -> str:
        """The viewer page, http://127.0.0.1:PORT/static/."""
        return self._url

    @property
    def pid(self) -> int:
        """Process id of the server."""
        return self._proc.pid

    @property
    def running(self) -> bool:
        return self._proc.poll() is None

    def show(self, replay, style=None) -> dict:
        """Draw and play a replay (replacing the previous one); returns the summary of
        :func:`avianid.viz.scene.draw_replay`."""
        from .scene import draw_replay

        if not self.running:
            raise AvianidError("the live viewer is closed")
        return draw_replay(self.vis, replay, style)

    def open(self) -> None:
        """Open the viewer in the default web browser."""
        import webbrowser

        webbrowser.open(self.url, new=2)

    def jupyter_cell(self, height: int = 400):
        """An IPython HTML object embedding the live viewer (notebook on this machine)."""
        return self.vis.jupyter_cell(height=height)

    def close(self) -> None:
        """Disconnect and stop the server (idempotent)."""
        vis = getattr(self, "vis", None)
        if vis is not None:
            vis.window.zmq_socket.close(linger=0)
            self.vis = None
        self._finalizer()

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


if __name__ == "__main__":
    main()
