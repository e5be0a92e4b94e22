"""Progress of a run: a bar redrawn in place on a terminal, plain log lines otherwise."""
import sys
import time


def _clock(seconds):
    s = int(round(max(seconds, 0.0)))
    return f"{s // 3600:d}:{s // 60 % 60:02d}:{s % 60:02d}"


class Progress:
    """Reports simulated time, steps/s, particle count and ETA.

    On a tty the bar is redrawn at most every `interval` seconds (default 0.5 s); elsewhere
    (a Snakemake log, a pipe) one line is written every `interval` seconds (default 10 s).
    """

    def __init__(self, end_time, stream=None, interval=None, tty=None, width=24):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.interval = interval if interval is not None else (0.5 if self.tty else 10.0)
        self.end = end_time
        self.width = width
        self.t_wall0 = time.perf_counter()
        self.last = -float("inf")
        self.t_sim0 = None
        self.steps0 = 0
        self.drawn = False

    def line(self, t, steps, n, now):
        if self.t_sim0 is None:
            self.t_sim0, self.steps0 = t, steps
        wall = now - self.t_wall0
        rate = (steps - self.steps0) / wall if wall > 0 else 0.0
        done = t - self.t_sim0
        eta = (self.end - t) * wall / done if done > 0 else float("nan")
        frac = min(max(t / self.end, 0.0), 1.0) if self.end > 0 else 1.0
        text = (f"t={t:.4f}/{self.end:g} s  {rate:.1f} steps/s  steps={steps}  n={n}  "
                f"ETA {_clock(eta) if eta == eta else '?'}")
        if self.tty:
            k = int(frac * self.width)
            return f"[{'#' * k}{'.' * (self.width - k)}] {100 * frac:5.1f}%  " + text
        return text

    def update(self, t, steps, n, force=False):
        now = time.perf_counter()
        if self.t_sim0 is None:                  # the baseline for rates (a resume's start)
            self.line(t, steps, n, now)
            self.last = now
            if not force:
                return
        if not force and now - self.last < self.interval:
            return
        self.last = now
        text = self.line(t, steps, n, now)
        if self.tty:
            self.stream.write("\r\x1b[2K" + text)
            self.drawn = True
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self, message=""):
        if self.tty and self.drawn:
            self.stream.write("\n")
        if message:
            self.stream.write(message + "\n")
        self.stream.flush()
