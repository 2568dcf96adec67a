"""A headless Chromium page driven through the Chrome DevTools Protocol over a pipe.

Used to screenshot and test the map-session page ``semantic_map.html``
(:mod:`spcomapgan.viewer.page`) without any package beyond the standard library:
Chromium is started with ``--remote-debugging-pipe``, reads protocol commands from its file
descriptor 3 and writes replies and events to descriptor 4, each message one JSON object
followed by a NUL byte. Every wait is bounded by a timeout (``TimeoutError`` naming what it
waited for).

Typical use::

    with HeadlessPage(width=1280, height=900) as page:
        page.open("out/room1dk5/semantic_map.html")
        page.wait_for("window.spcoViewer && window.spcoViewer.ready")
        page.mouse_move(400, 300)
        png = page.screenshot()
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["CHROMIUM_NAMES", "HeadlessPage", "find_chromium"]

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome",
                  "headless_shell")
_CHROMIUM_ENV = "SPCOMAPGAN_CHROMIUM"
_EXEC_SHIM = ("import os, sys; r, w = int(sys.argv[1]), int(sys.argv[2]); os.dup2(r, 3); os.dup2(w, 4); "
              "os.close(r); os.close(w); os.execv(sys.argv[3], sys.argv[3:])")


def find_chromium() -> str | None:
    """The Chromium (or Chrome) executable: ``$SPCOMAPGAN_CHROMIUM`` when set, else the first of
    :data:`CHROMIUM_NAMES` on ``PATH``; ``None`` when there is none."""
    env = os.environ.get(_CHROMIUM_ENV)
    if env:
        return env if Path(env).is_file() else shutil.which(env)
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def _high_fd(fd: int) -> int:
    """A duplicate of ``fd`` numbered 10 or more (``fd`` is closed)."""
    high = fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
    os.close(fd)
    return high


class HeadlessPage:
    """One browser page of ``width x height`` CSS pixels at device scale 1 (so a screenshot is
    ``width x height`` image pixels). ``timeout_s``: the bound of every single wait (start,
    command reply, page load, condition)."""

    def __init__(self, width: int = 1280, height: int = 900, timeout_s: float = 30.0,
                 executable: str | None = None):
        self.width, self.height, self.timeout_s = int(width), int(height), float(timeout_s)
        self.executable = executable or find_chromium()
        if not self.executable:
            raise FileNotFoundError(f"no Chromium found: install one of {', '.join(CHROMIUM_NAMES)} "
                                    f"or set ${_CHROMIUM_ENV}")
        self._proc: subprocess.Popen | None = None
        self._profile: tempfile.TemporaryDirectory | None = None
        self._buffer = b""
        self._next_id = 0
        self._session: str | None = None
        self._events: list[dict[str, Any]] = []

    # ------------------------------------------------------------- life cycle
    def __enter__(self) -> HeadlessPage:  # noqa: PYI034 - Python 3.10 has no typing.Self
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self) -> None:
        """Start Chromium on ``about:blank`` and attach to its page."""
        self._profile = tempfile.TemporaryDirectory(prefix="spcomapgan-chromium-", ignore_cleanup_errors=True)
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()
        # move the child's ends above 9 so that placing them on 3 and 4 cannot overwrite one another
        to_browser_r, from_browser_w = (_high_fd(fd) for fd in (to_browser_r, from_browser_w))
        args = [self.executable, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions", "--hide-scrollbars", "--mute-audio",
                "--disable-background-networking", "--force-device-scale-factor=1",
                "--force-color-profile=srgb", f"--window-size={self.width},{self.height}",
                f"--user-data-dir={self._profile.name}", "--remote-debugging-pipe", "about:blank"]
        # the browser expects its pipe ends as descriptors 3 (commands in) and 4 (replies out): a
        # small Python shim puts them there and execs it (no preexec_fn, no shell fd-number limits)
        shim = [sys.executable, "-c", _EXEC_SHIM, str(to_browser_r), str(from_browser_w)]
        self._proc = subprocess.Popen(shim + args, pass_fds=(to_browser_r, from_browser_w),
                                      stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, start_new_session=True)
        os.close(to_browser_r)
        os.close(from_browser_w)
        targets = self._command("Target.getTargets")["targetInfos"]
        pages = [t for t in targets if t.get("type") == "page"]
        target = pages[0]["targetId"] if pages else self._command("Target.createTarget", url="about:blank")["targetId"]
        self._session = self._command("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.command("Page.enable")
        self.command("Runtime.enable")
        self.command("Emulation.setDeviceMetricsOverride", width=self.width, height=self.height,
                     deviceScaleFactor=1, mobile=False)

    def close(self) -> None:
        """Close the browser (politely, then by signal) and remove its temporary profile."""
        if self._proc is not None:
            try:
                if self._proc.poll() is None:
                    try:
                        self._send({"id": self._new_id(), "method": "Browser.close"})
                    except OSError:
                        pass
                    try:
                        self._proc.wait(timeout=5)
                    except subprocess.TimeoutExpired:
                        self._proc.kill()
                        self._proc.wait(timeout=5)
            finally:
                for fd in (self._to_browser, self._from_browser):
                    try:
                        os.close(fd)
                    except OSError:
                        pass
                self._proc = None
        if self._profile is not None:
            self._profile.cleanup()
            self._profile = None

    # ------------------------------------------------------------- protocol
    def _new_id(self) -> int:
        self._next_id += 1
        return self._next_id

    def _send(self, message: dict[str, Any]) -> None:
        data = json.dumps(message).encode() + b"\0"
        while data:
            data = data[os.write(self._to_browser, data):]

    def _receive(self, deadline: float, what: str) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"Chromium: no reply within {self.timeout_s:g} s while waiting for {what}")
            ready, _, _ = select.select([self._from_browser], [], [], left)
            if ready:
                chunk = os.read(self._from_browser, 1 << 20)
                if not chunk:
                    raise RuntimeError(f"Chromium closed its pipe while waiting for {what}")
                self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def _command(self, method: str, session: str | None = None, **params) -> dict[str, Any]:
        message: dict[str, Any] = {"id": self._new_id(), "method": method, "params": params}
        if session:
            message["sessionId"] = session
        self._send(message)
        deadline = time.monotonic() + self.timeout_s
        while True:
            reply = self._receive(deadline, method)
            if reply.get("id") == message["id"]:
                if "error" in reply:
                    raise RuntimeError(f"Chromium: {method} failed: {reply['error']}")
                return reply.get("result", {})
            if "method" in reply:
                self._events.append(reply)

    def command(self, method: str, **params) -> dict[str, Any]:
        """Send one protocol command to the page and return its result."""
        return self._command(method, self._session, **params)

    def wait_event(self, method: str) -> dict[str, Any]:
        """The next page event ``method`` (e.g. ``Page.loadEventFired``), within the timeout."""
        deadline = time.monotonic() + self.timeout_s
        while True:
            for k, ev in enumerate(self._events):
                if ev.get("method") == method and ev.get("sessionId") == self._session:
                    return self._events.pop(k)
            self._events.append(self._receive(deadline, method))

    # ------------------------------------------------------------- page actions
    def open(self, path: str | Path) -> None:
        """Load a local file and wait for its load event."""
        self._events.clear()
        self.command("Page.navigate", url=Path(path).resolve().as_uri())
        self.wait_event("Page.loadEventFired")

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (JSON-serialisable; promises awaited)."""
        result = self.command("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            detail = result["exceptionDetails"]
            text = detail.get("exception", {}).get("description") or detail.get("text")
            raise RuntimeError(f"JavaScript error in {expression!r}: {text}")
        return result.get("result", {}).get("value")

    def wait_for(self, expression: str, poll_s: float = 0.05) -> Any:
        """Poll ``expression`` until it is truthy (its value), within the timeout."""
        deadline = time.monotonic() + self.timeout_s
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise TimeoutError(f"the page did not satisfy {expression!r} within {self.timeout_s:g} s")
            time.sleep(poll_s)

    def mouse_move(self, x: float, y: float) -> None:
        """Move the mouse to CSS pixel ``(x, y)`` of the viewport."""
        self.command("Input.dispatchMouseEvent", type="mouseMoved", x=float(x), y=float(y))

    def click(self, x: float, y: float) -> None:
        """A left click at CSS pixel ``(x, y)`` of the viewport."""
        for kind in ("mousePressed", "mouseReleased"):
            self.command("Input.dispatchMouseEvent", type=kind, x=float(x), y=float(y), button="left", clickCount=1)

    def screenshot(self, clip: dict[str, float] | None = None) -> bytes:
        """PNG bytes of the viewport (``width x height`` pixels), or of ``clip`` (``x``, ``y``,
        ``width``, ``height`` CSS pixels) when given."""
        params: dict[str, Any] = {"format": "png"}
        if clip:
            params["clip"] = {k: float(clip[k]) for k in ("x", "y", "width", "height")} | {"scale": 1}
        return base64.b64decode(self.command("Page.captureScreenshot", **params)["data"])
