"""The viewer: a viser server with the scene and the operator panel of one session.

:class:`Viewer` binds ``127.0.0.1`` unless told otherwise, refreshes the scene and the panel
from the session's snapshot at :data:`REFRESH_HZ` in a background thread, and stops
everything it started on :meth:`Viewer.close` (also as a context manager).

Security: the page can command the robot (service calls, teleoperation) and viser has no
authentication, so the default is loopback only. viser's "share" button (a public tunnel
through an external server) is hidden and refused on the server side.
"""

from __future__ import annotations

import ipaddress
import logging
import socket
import threading
import time
from typing import Self

import viser

from redundancy._closing import Closing

from .panel import OperatorPanel
from .scene import RobotScene
from .session import ViewerSession

__all__ = [
    "DEFAULT_HOST",
    "DEFAULT_PORT",
    "REFRESH_HZ",
    "Viewer",
    "check_bindable",
    "is_loopback",
]

logger = logging.getLogger("redundancy.viewer")

DEFAULT_HOST = "127.0.0.1"
"""The interface the viewer binds by default: loopback only."""
DEFAULT_PORT = 8080
REFRESH_HZ = 30.0
"""Scene refresh rate [Hz]."""
PANEL_EVERY = 3
"""The panel (readouts, gizmos, sliders) is refreshed every this many scene refreshes."""
CAMERA_POSITION = (1.55, -0.85, 1.35)
CAMERA_LOOK_AT = (0.1, 0.0, 0.78)


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or ``localhost``) is a loopback address."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_bindable(host: str) -> None:
    """Raise ``OSError`` unless a TCP socket can be bound to ``host`` (viser, given an address
    that is not this machine's, retries a thousand ports and then waits forever)."""
    infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as probe:
        probe.bind(address)


class _PrivateViserServer(viser.ViserServer):
    """A viser server that never opens a public share tunnel."""

    def request_share_url(self, verbose: bool = True) -> str | None:
        logger.warning("viewer: a share URL was requested and refused (public tunnels are off)")
        return None


class Viewer(Closing):
    """Serves ``session`` on ``http://host:port`` (see the module documentation).

    ``port`` 0 lets the system choose a free port (:attr:`port` tells which); viser moves
    to the next free port when the one asked for is taken."""

    def __init__(
        self,
        session: ViewerSession,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        refresh_hz: float = REFRESH_HZ,
    ) -> None:
        self.session = session
        self.host = host
        check_bindable(host)
        self.server = _PrivateViserServer(host=host, port=port, label=session.title, verbose=False)
        gui = self.server.gui
        gui.configure_theme(show_share_button=False, control_width="large", dark_mode=False)
        gui.set_panel_label(session.title)
        camera = self.server.initial_camera
        camera.position = CAMERA_POSITION
        camera.look_at = CAMERA_LOOK_AT
        camera.up = (0.0, 0.0, 1.0)
        self.scene = RobotScene(self.server, session.robot)
        self.panel = OperatorPanel(self.server, session)
        self.panel.show_shapes.on_update(
            lambda _: self.scene.show_collision(self.panel.show_shapes.value)
        )
        self._period = 1.0 / refresh_hz
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="viewer-refresh", daemon=True)
        self.refresh_failure: str | None = None
        self._closed = False

    @property
    def port(self) -> int:
        """The port actually bound."""
        return self.server.get_port()

    @property
    def url(self) -> str:
        host = self.host if self.host not in ("0.0.0.0", "::") else "127.0.0.1"
        host = f"[{host}]" if ":" in host else host
        return f"http://{host}:{self.port}/"

    def start(self) -> Self:
        """Start the session and the refresh thread."""
        self.session.start()
        self.refresh()
        self._thread.start()
        return self

    def refresh(self, panel: bool = True) -> None:
        """Draw the session's latest snapshot once (the refresh thread does it continuously);
        ``panel``: refresh the panel too."""
        snap = self.session.snapshot()
        with self.server.atomic():
            self.scene.update(snap)
            self.panel.update(snap, readouts=panel)
            if panel:
                self.panel.show_closest(self.scene.closest)

    def _run(self) -> None:
        tick = 0
        while not self._stop.wait(self._period):
            tick += 1
            try:
                self.refresh(panel=tick % PANEL_EVERY == 0)
            except Exception as error:  # keep serving; show the failure once
                if self.refresh_failure is None:
                    logger.exception("viewer: refresh failed")
                self.refresh_failure = f"{type(error).__name__}: {error}"
                time.sleep(0.5)

    def close(self) -> None:
        """Stop the refresh thread, the session and the server."""
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        try:
            self.session.close()
        finally:
            self._stop_server()

    def _stop_server(self, wait_s: float = 1.0) -> None:
        """Stop viser. With a browser still connected, viser's ``stop`` waits several seconds
        for the connection to close; wait at most ``wait_s`` and let it finish in the
        background (a daemon thread: it never delays the exit)."""
        stopper = threading.Thread(target=self.server.stop, name="viewer-stop", daemon=True)
        stopper.start()
        stopper.join(timeout=wait_s)

    def __enter__(self) -> Self:
        return self.start()  # ``with Viewer(...)`` serves; leaving it closes (Closing)
