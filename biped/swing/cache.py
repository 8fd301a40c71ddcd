"""Swing solutions kept by their parameters, in memory and on disk."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections import OrderedDict
from pathlib import Path

import numpy as np

from biped.errors import GaitInfeasible
from biped.model import HumanModel
from biped.swing.model import SegmentParameters
from biped.swing.problem import (
    SwingSpec,
    build_swing_problem,
)
from biped.swing.solution import SwingSolution, solve_swing
from common.files import write_atomic

__all__ = ["CACHE_ENVIRONMENT", "FORMULATION_VERSION", "SwingCache", "default_cache_folder"]

CACHE_ENVIRONMENT = "PEDLAB_CACHE_DIR"
"""The environment variable that names where the commands keep solved swings."""


def default_cache_folder() -> Path:
    """Where the ``pedlab`` commands keep solved swings, shared by all their runs.

    ``$PEDLAB_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/pedlab/swings`` (by default
    ``~/.cache/pedlab/swings``). Each solution is one ``.npz`` named by the digest of what it
    solves, written atomically: any number of processes may share the folder, and deleting it
    only costs the solves again.
    """
    import os

    chosen = os.environ.get(CACHE_ENVIRONMENT)
    if chosen:
        return Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pedlab" / "swings"


FORMULATION_VERSION = 2
"""Bumped whenever the OCP's model, constraints or solver options change: cached solutions of
another formulation are not reused."""


_NOT_THE_PROBLEMS = frozenset(
    {"User_Requested_Stop", "NonIpopt_Exception_Thrown", "Insufficient_Memory", "Internal_Error",
     "Unrecoverable_Exception", "unknown"}
)  # fmt: skip
"""IPOPT's endings that say nothing of the spec (a stop, a crash): never kept as infeasible."""


class SwingCache:
    """Solved swings kept by (segment parameters, spec), in memory and optionally on disk.

    Args:
        folder: If given, solutions are also stored there (one ``.npz`` per key, written
            atomically) and found again by later processes; so are the specs IPOPT found no
            swing for (``.infeasible.json``, its status), which are as deterministic: a walker
            that falls back to another swing does not pay the failed solve again.
        max_entries: In-memory entries kept, least recently used dropped first.

    Attributes:
        hits: Lookups answered from the cache.
        misses: Lookups that had to solve.
    """

    def __init__(self, folder: str | Path | None = None, max_entries: int = 256) -> None:
        if max_entries < 1:
            raise ValueError(f"max_entries must be >= 1, got {max_entries!r}")
        self.folder = Path(folder) if folder is not None else None
        self.max_entries = max_entries
        self._entries: OrderedDict[str, SwingSolution] = OrderedDict()
        self._infeasible: dict[str, str] = {}  # specs IPOPT found no swing for: its status
        self.hits = 0
        self.misses = 0

    @staticmethod
    def key(segments: SegmentParameters, spec: SwingSpec) -> str:
        """A stable digest of the parameters (rounded to 1e-9)."""
        payload = json.dumps(
            {
                "formulation": FORMULATION_VERSION,
                "segments": segments.key(),
                "spec": dataclasses.astuple(spec),
            },
            sort_keys=True,
        )
        return hashlib.sha256(payload.encode()).hexdigest()[:32]

    def solve(
        self, human_or_segments: HumanModel | SegmentParameters, spec: SwingSpec
    ) -> SwingSolution:
        """The cached solution, or a new solve stored for next time."""
        segments = (
            human_or_segments
            if isinstance(human_or_segments, SegmentParameters)
            else SegmentParameters.from_human(human_or_segments)
        )
        key = self.key(segments, spec)
        if key in self._entries:
            self.hits += 1
            self._entries.move_to_end(key)
            return self._entries[key]
        status = self._infeasible.get(key) or self._load_infeasible(key)
        if status is not None:  # solved before, and IPOPT found no swing: the same again
            self.hits += 1
            self._infeasible[key] = status
            raise GaitInfeasible(status, spec)
        stored = self._load(key, segments, spec)
        if stored is not None:
            self.hits += 1
            self._remember(key, stored)
            return stored
        self.misses += 1
        try:
            solution = solve_swing(build_swing_problem(segments, spec))
        except GaitInfeasible as err:
            if err.status not in _NOT_THE_PROBLEMS:
                self._infeasible[key] = err.status
                self._store_infeasible(key, err.status)
            raise
        self._remember(key, solution)
        self._store(key, solution)
        return solution

    def _load_infeasible(self, key: str) -> str | None:
        """IPOPT's status for a spec it found no swing for, if the folder holds one."""
        path = self._infeasible_path(key)
        if path is None or not path.is_file():
            return None
        return str(json.loads(path.read_text())["status"])

    def _store_infeasible(self, key: str, status: str) -> None:
        path = self._infeasible_path(key)
        if path is not None:
            write_atomic(path, json.dumps({"status": status}))

    def _infeasible_path(self, key: str) -> Path | None:
        return None if self.folder is None else self.folder / f"swing-{key}.infeasible.json"

    def __len__(self) -> int:
        return len(self._entries)

    def _remember(self, key: str, solution: SwingSolution) -> None:
        self._entries[key] = solution
        self._entries.move_to_end(key)
        while len(self._entries) > self.max_entries:
            self._entries.popitem(last=False)

    def _path(self, key: str) -> Path | None:
        return None if self.folder is None else self.folder / f"swing-{key}.npz"

    def _store(self, key: str, solution: SwingSolution) -> None:
        path = self._path(key)
        if path is None:
            return
        import io

        buffer = io.BytesIO()
        np.savez(
            buffer,
            time_s=solution.time_s,
            q=solution.q,
            v=solution.v,
            torque_nm=solution.torque_nm,
            meta=np.array(
                json.dumps(
                    {
                        "status": solution.status,
                        "iterations": solution.iterations,
                        "solve_time_s": solution.solve_time_s,
                        "cost": solution.cost,
                    }
                )
            ),
        )
        write_atomic(path, buffer.getvalue())

    def _load(self, key: str, segments: SegmentParameters, spec: SwingSpec) -> SwingSolution | None:
        path = self._path(key)
        if path is None or not path.is_file():
            return None
        with np.load(path) as stored:
            if stored["q"].shape != (spec.intervals + 1, 3):
                return None  # not this spec's solution: solve again
            meta = json.loads(str(stored["meta"]))
            return SwingSolution(
                spec=spec,
                segments=segments,
                time_s=stored["time_s"].copy(),
                q=stored["q"].copy(),
                v=stored["v"].copy(),
                torque_nm=stored["torque_nm"].copy(),
                status=meta["status"],
                iterations=int(meta["iterations"]),
                solve_time_s=float(meta["solve_time_s"]),
                cost=float(meta["cost"]),
            )
