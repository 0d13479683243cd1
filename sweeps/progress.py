"""A sweep's progress in environment steps, read from each run's heartbeat.json and DONE.

It reads only the run folders, so it works the same on a Dask cluster whose workers write to a
shared RESULTS.
"""
from __future__ import annotations

import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from mave import runlog


@dataclass
class Snapshot:
    steps: int  # environment steps done over all runs of the sweep
    total: int  # steps planned
    done: int  # runs complete
    running: int  # runs with a heartbeat newer than the sweep's start, not complete
    failed: int


class Progress:
    """Steps done out of steps planned, over the folders of `totals` (run folder -> its total_steps)."""

    def __init__(self, totals: dict[Path, int], started: float | None = None):
        self.totals = dict(totals)
        self.started = time.time() if started is None else started
        self.failed: set[Path] = set()

    def snapshot(self) -> Snapshot:
        steps = done = running = 0
        for folder, total in self.totals.items():
            if runlog.is_done(folder):
                steps += total
                done += 1
                continue
            beat = runlog.read_heartbeat(folder)
            if beat is not None:
                steps += min(int(beat["step"]), total)
                if folder not in self.failed and beat.get("updated", 0) >= self.started:
                    running += 1
        return Snapshot(steps, sum(self.totals.values()), done, running, len(self.failed))


class StepBar:
    """A tqdm bar over environment steps, refreshed from the heartbeats by a thread every `every` s."""

    def __init__(self, progress: Progress, every: float = 2.0):
        from tqdm import tqdm

        self.progress, self.every = progress, every
        first = progress.snapshot()
        self.bar = tqdm(total=first.total, initial=first.steps, unit="step", unit_scale=True,
                        file=sys.stderr, dynamic_ncols=True, smoothing=0.05)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.loop, daemon=True)

    def refresh(self) -> None:
        snap = self.progress.snapshot()
        self.bar.update(max(0, snap.steps - self.bar.n))
        self.bar.set_postfix_str(f"runs {snap.done} done, {snap.running} running, {snap.failed} failed "
                                 f"of {len(self.progress.totals)}", refresh=True)

    def loop(self) -> None:
        while not self.stop.wait(self.every):
            self.refresh()

    def __enter__(self) -> "StepBar":
        self.refresh()
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop.set()
        self.thread.join(timeout=self.every + 1)
        self.refresh()
        self.bar.close()
