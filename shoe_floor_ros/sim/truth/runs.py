"""Runs of a boolean series with short gaps merged: the truth side's own run finder (the slip
runs of :mod:`shoe_floor_ros.sim.truth.events`, the contact runs of the tests' reference step
detection on real data), kept apart from the detector's (``core.rcof.gait_events``) on purpose."""

from __future__ import annotations

from collections.abc import Callable, Sequence


def merged_runs(on: Sequence[bool], joins: Callable[[int, int], bool]) -> list[list[int]]:
    """``[first, last]`` (inclusive indices) of each run of True in ``on``; a run is merged into
    the previous one when ``joins(previous_last, first)`` holds (the gap between them is short)."""
    runs: list[list[int]] = []
    i, n = 0, len(on)
    while i < n:
        if on[i]:
            j = i
            while j + 1 < n and on[j + 1]:
                j += 1
            if runs and joins(runs[-1][1], i):
                runs[-1][1] = j
            else:
                runs.append([i, j])
            i = j + 1
        else:
            i += 1
    return runs


__all__ = ["merged_runs"]
