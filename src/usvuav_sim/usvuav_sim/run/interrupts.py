"""Ctrl-C the way users expect of run.sh: the first stops the run, a second skips its report.

The first SIGINT (or SIGTERM) stops the nodes, the recorder closes the bag and metrics.json is written,
then the report follows (none with ``run.sh --no-report``); a second skips the report (sent while the
report is written, it stops it at once). Nothing recorded is lost either way: the nodes are always stopped in order (the recorder last,
after it took what the others sent) and metrics.json is always written.
"""

from __future__ import annotations

import signal
import sys


class SkipReport(BaseException):
    """Ctrl-C while the report is being written (a BaseException, as KeyboardInterrupt: no ``except
    Exception`` on the way swallows it)."""


class Interrupts:
    """run.sh's SIGINT and SIGTERM handler for the whole of its run (`install`, `restore`)."""

    def __init__(self, report: bool = True):
        self.first = None  # the signal that stopped the run
        self.count = 0
        self.in_report = False
        self.report = report  # (run.sh --no-report: none follows)
        self.old = {}

    def __call__(self, signum, frame) -> None:
        self.count += 1
        if self.in_report:
            raise SkipReport()
        if self.count == 1:
            self.first = signum
            print(
                f"\nrun.sh: {signal.Signals(signum).name}: stopping the nodes, closing the bag and writing "
                "metrics.json" + ("; the report follows (Ctrl-C again to skip it)" if self.report else ""),
                file=sys.stderr,
                flush=True,
            )
        elif self.count == 2 and self.report:
            print(
                "run.sh: the report will be skipped (the bag and metrics.json are still written)",
                file=sys.stderr,
                flush=True,
            )

    @property
    def skip_report(self) -> bool:
        return self.count >= 2

    def install(self) -> Interrupts:
        self.old = {s: signal.signal(s, self) for s in (signal.SIGINT, signal.SIGTERM)}
        return self

    def restore(self) -> None:
        for s, h in self.old.items():
            signal.signal(s, h)
        self.old = {}
