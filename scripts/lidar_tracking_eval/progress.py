"""A dependency-free progress bar on stderr for long conversions (quiet when not a terminal
unless forced, so logs stay readable)."""
import sys
import time


class Progress:
    def __init__(self, total, label, stream=None, enabled=None):
        self.total = max(1, int(total))
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.start = time.monotonic()
        self.done = 0
        self._last = -1.0

    def update(self, n=1):
        self.done += n
        now = time.monotonic()
        if self.enabled and (now - self._last > 0.1 or self.done >= self.total):
            self._last = now
            frac = min(1.0, self.done / self.total)
            bar = "#" * int(30 * frac)
            elapsed = now - self.start
            eta = elapsed / frac - elapsed if frac > 0 else 0.0
            self.stream.write("\r%s [%-30s] %d/%d  %.0f s left " % (
                self.label, bar, self.done, self.total, eta))
            self.stream.flush()

    def close(self):
        if self.enabled:
            self.stream.write("\n")
        else:
            self.stream.write("%s: %d/%d in %.1f s\n" % (
                self.label, self.done, self.total, time.monotonic() - self.start))
        self.stream.flush()
