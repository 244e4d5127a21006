"""Start and stop a private Xvfb server for the real-window tests and the window benchmark.

`Xvfb -displayfd` picks a free display number itself and writes it to a pipe once the
server accepts connections, so there is no guessing of numbers and no sleep-and-hope.
"""

from __future__ import annotations

import os
import select
import shutil
import subprocess
import time
from types import TracebackType


class XvfbError(RuntimeError):
    """Xvfb is missing or did not come up."""


class Xvfb:
    """A private X server: `with Xvfb() as display: env["DISPLAY"] = display`."""

    def __init__(self, screen: str = "1920x1080x24", timeout: float = 10.0) -> None:
        self.screen = screen
        self.timeout = timeout
        self.proc: subprocess.Popen[bytes] | None = None
        self.display: str | None = None

    def start(self) -> str:
        """Start the server; returns its DISPLAY string (":N")."""
        exe = shutil.which("Xvfb")
        if exe is None:
            raise XvfbError("Xvfb is not installed (apt-get install xvfb)")
        read_fd, write_fd = os.pipe()
        try:
            self.proc = subprocess.Popen(
                [exe, "-displayfd", str(write_fd), "-screen", "0", self.screen,
                 "-nolisten", "tcp", "-noreset"],
                pass_fds=(write_fd,),
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            os.close(write_fd)
            write_fd = -1
            number = self._read_number(read_fd)
        finally:
            if write_fd >= 0:
                os.close(write_fd)
            os.close(read_fd)
        self.display = f":{number}"
        return self.display

    def _read_number(self, fd: int) -> int:
        deadline = time.monotonic() + self.timeout
        data = b""
        while not data.endswith(b"\n"):
            left = deadline - time.monotonic()
            ready, _, _ = select.select([fd], [], [], max(left, 0.0))
            chunk = os.read(fd, 64) if ready else b""
            if not chunk:
                self.stop()
                raise XvfbError(f"Xvfb did not report a display within {self.timeout:g} s")
            data += chunk
        return int(data.strip())

    def stop(self) -> None:
        """Stop the server (terminate, then kill if it lingers)."""
        proc, self.proc = self.proc, None
        if proc is None:
            return
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()

    def __enter__(self) -> str:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()
