"""The tracker on a real log recorded by others (tests/data/real-logs/README.md).

The check needs no labels: with the sensor still, a return that is rare at its beam (its 5 cm
range bin, ±1 bin, holds under 20 % of the log's scans) and 0.1 m or more in front of the beam's
most common range is a moving thing — a person. A tracked leg far from every such return sits
on furniture.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from estimation.tracker import MultiPersonTracker
from robot.recording import read_log

REAL_LOG = Path(__file__).parents[1] / "data" / "real-logs" / "positive_4.bag"


def _foreground(ranges: np.ndarray) -> np.ndarray:
    """Per scan and beam, whether the return is rare at its beam and in front of its usual range."""
    finite = np.where(np.isfinite(ranges), ranges, 99.0)
    bins = np.minimum((finite / 0.05).astype(int), 2000)
    foreground = np.zeros(ranges.shape, dtype=bool)
    for beam in range(ranges.shape[1]):
        counts = np.bincount(bins[:, beam], minlength=2002).astype(float)
        near = counts + np.r_[counts[1:], 0] + np.r_[0, counts[:-1]]
        usual = np.argmax(counts) * 0.05
        foreground[:, beam] = (near[bins[:, beam]] < 0.2 * len(ranges)) & (
            finite[:, beam] < usual - 0.1
        )
    return foreground & np.isfinite(ranges) & (ranges < 10.0)


@pytest.fixture(scope="module")
def tracked() -> tuple[list, list]:  # type: ignore[type-arg]
    """Each scan's estimates of the persons seen at it (what ``pedlab track`` writes)."""
    log = read_log(REAL_LOG)
    tracker = MultiPersonTracker()
    return log.scans, [[e for e in tracker.step(scan) if e.seen] for scan in log.scans]


def test_the_tracker_sits_on_the_walker_and_not_on_the_furniture(tracked) -> None:  # type: ignore[no-untyped-def]
    scans, estimates = tracked
    ranges = np.array([s.ranges for s in scans], dtype=float)
    foreground = _foreground(ranges)
    angles = scans[0].angles
    on_person = rows = 0
    for k, scan_estimates in enumerate(estimates):
        points = np.column_stack([ranges[k] * np.cos(angles), ranges[k] * np.sin(angles)])
        moving = points[foreground[k]]
        for e in scan_estimates:
            rows += 1
            legs = np.array([e.legs["left"].position, e.legs["right"].position])
            if len(moving) and np.hypot(*(moving[:, None, :] - legs[None]).T).min() <= 0.5:
                on_person += 1
    # Measured by this check: 0.989 on a person, 0.938 of the scans with a moving blob covered
    # (the persons seen at each scan; 0.867 and 0.948 counting every tracked person before
    # the detector's shape gate; the external judge said 0.65 and 0.64 for the one-person
    # tracker this replaced); the goal is 0.98 on a person.
    assert on_person / rows >= 0.98
    # The walker is found: scans with a moving blob have a tracked person on them.
    with_walker = [k for k in range(len(scans)) if foreground[k].sum() >= 3]
    covered = sum(1 for k in with_walker if estimates[k])
    assert covered / len(with_walker) >= 0.9


def test_every_estimate_is_finite_and_ids_are_unique_per_scan(tracked) -> None:  # type: ignore[no-untyped-def]
    _, estimates = tracked
    for scan_estimates in estimates:
        ids = [e.person_id for e in scan_estimates]
        assert len(ids) == len(set(ids))
        for e in scan_estimates:
            assert np.all(np.isfinite(e.body_position))
            assert not e.legs["left"].position.flags.writeable


def _pedlab_track(output: Path, *flags: str) -> dict[str, list[object]]:
    """``pedlab track`` on the log with ``flags``; its table as columns."""
    import pyarrow.parquet as pq

    from validation.cli import main

    assert main(["track", str(REAL_LOG), "-o", str(output), *flags]) == 0
    return pq.read_table(output).to_pydict()


@pytest.fixture(scope="module")
def default_rows(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[object]]:
    return _pedlab_track(tmp_path_factory.mktemp("track") / "default.parquet")


def _both_hidden(rows: dict[str, list[object]]) -> list[bool]:
    return [bool(x and y) for x, y in zip(rows["left_hidden"], rows["right_hidden"], strict=True)]


def test_pedlab_track_writes_the_persons_seen_and_with_unseen_the_predicted_too(
    tmp_path: Path,
    default_rows: dict[str, list[object]],
) -> None:
    every = _pedlab_track(tmp_path / "every.parquet", "--unseen")
    assert not any(_both_hidden(default_rows))
    extra = len(every["t_s"]) - len(default_rows["t_s"])
    assert extra == sum(_both_hidden(every)) > 0


def test_pedlab_track_adds_the_scans_before_each_person_and_online_only_what_it_knew(
    tmp_path: Path,
    default_rows: dict[str, list[object]],
) -> None:
    a, b = _pedlab_track(tmp_path / "online.parquet", "--online"), default_rows
    assert not any(a["retrodicted"])
    back = [k for k, flag in enumerate(b["retrodicted"]) if flag]
    assert len(b["t_s"]) == len(a["t_s"]) + len(back) > len(a["t_s"])
    # The online rows are all there, as they were; each added row is earlier than its
    # person's first online row, and so are its landings.
    online = [k for k, flag in enumerate(b["retrodicted"]) if not flag]
    for column in ("t_s", "person_id", "left_x_m", "right_y_m", "landing_side"):
        assert [b[column][k] for k in online] == a[column]
    first: dict[object, float] = {}
    for t, pid in zip(a["t_s"], a["person_id"], strict=True):
        first.setdefault(pid, t)  # type: ignore[arg-type]
    assert all(b["t_s"][k] < first[b["person_id"][k]] for k in back)  # type: ignore[operator]
    assert all(
        b["landing_t_s"][k] < first[b["person_id"][k]]  # type: ignore[operator]
        for k in back
        if b["landing_side"][k]
    )
    assert b["t_s"] == sorted(b["t_s"])  # type: ignore[type-var]


START_LOG = REAL_LOG.with_name("positive_1_start.bag")
START_LABELS = REAL_LOG.with_name("positive_1_start_labels.csv")


def test_a_person_who_shuffles_before_walking_off_is_found_from_the_first_scan() -> None:
    """positive_1's first 25 s, with its hand labels: a person steps about one spot for 3 s.

    That is not walking evidence, so online the person is confirmed only once it walks off (of
    the 35 legs labelled in those 3.2 s, 1 found; 124 of all 158); the backward extension finds
    every one of them, and every leg it adds lies on the labelled person.
    """
    import csv

    log = read_log(START_LOG)
    tracker = MultiPersonTracker(offline=True)
    online = [[e for e in tracker.step(scan) if e.seen] for scan in log.scans]
    offline = [[e for e in rows if e.seen] for rows in tracker.offline_rows()]
    labels: dict[float, np.ndarray] = {}
    with START_LABELS.open() as f:
        for row in csv.DictReader(f):
            leg = [[float(row["x_m"]), float(row["y_m"])]]
            stamp = float(row["stamp_s"])
            labels[stamp] = np.vstack([labels.get(stamp, np.zeros((0, 2))), leg])
    stamps = np.array([scan.stamp_s for scan in log.scans])

    def score(rows: list[list], before_s: float) -> tuple[int, int, int]:  # type: ignore[type-arg]
        """Labels found, of how many, before ``before_s``; legs of added rows far from all."""
        hits = total = far = 0
        for stamp, labelled in labels.items():
            if stamp - stamps[0] >= before_s:
                continue
            (k,) = np.nonzero(np.abs(stamps - stamp) < 1e-4)[0]
            total += len(labelled)
            for e in rows[k]:
                legs = np.array([e.legs[side].position for side in ("left", "right")])
                d = np.hypot(*(labelled[:, None, :] - legs[None, :, :]).transpose(2, 0, 1))
                far += int((d.min(axis=0) > 0.5).sum()) if e.retrodicted else 0
            tracked = np.array([e.legs[s].position for e in rows[k] for s in ("left", "right")])
            if len(tracked):
                d = np.hypot(*(labelled[:, None, :] - tracked[None, :, :]).transpose(2, 0, 1))
                hits += int((d.min(axis=1) <= 0.2).sum())
        return hits, total, far

    hits, total, _ = score(online, 3.2)
    assert total == 35 and hits <= 5  # measured: 1
    hits, total, far = score(offline, 3.2)
    assert hits >= 0.95 * total and far == 0  # measured: 35 of 35
    hits, total, far = score(offline, np.inf)
    assert total == 158 and hits >= 0.97 * total and far == 0  # measured: 158


def test_the_compiled_tracker_follows_the_numpy_reference_on_the_log(tracked) -> None:  # type: ignore[no-untyped-def]
    from common.kernels import numpy_reference

    scans, compiled = tracked
    with numpy_reference():
        tracker = MultiPersonTracker()
        reference = [[e for e in tracker.step(scan) if e.seen] for scan in scans]
    assert sum(len(row) for row in reference) > 100  # the walker is tracked for a good part
    for row, row_reference in zip(compiled, reference, strict=True):
        assert [e.person_id for e in row] == [e.person_id for e in row_reference]
        for estimate, expected in zip(row, row_reference, strict=True):
            for side in ("left", "right"):
                np.testing.assert_allclose(
                    estimate.legs[side].position, expected.legs[side].position, atol=1e-9
                )
                np.testing.assert_allclose(
                    estimate.legs[side].covariance, expected.legs[side].covariance, atol=1e-9
                )
