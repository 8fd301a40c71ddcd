"""Gait datasets: many sampled pedestrians, their scans and their exact ground truth, on disk.

Layout of a dataset folder::

    generation.json                written first: what was asked (checked by --resume)
    manifest.json                  written last: schema version, pedlab version, seed,
                                   generation parameters, every file's sha256 and row count
    samples/000042/params.json     what was sampled for sample 42
    samples/000042/gait.parquet    the GaitTrajectory (ground truth)
    samples/000042/scans.parquet   the scans (one row per scan, ranges as a list column)
    samples/000042/scans.mcap      the same scans as ROS 2 LaserScan (with --formats mcap)
    samples/000042/done.json       written after the sample's other files: their sha256
    runs.jsonl                     one line per `pedlab dataset` run that wrote here: its
                                   command line, workers, scheduler (what equal runs differ in)

A crowd sample (``--scene`` / ``--walkers``) holds ``scene.toml``, ``walkers.json`` and one
``walker_NN.parquet`` per walker instead of ``gait.parquet``, and its scans label every beam
with its walker, leg or scene item (:func:`generate_crowd_sample`).

Every file goes through :func:`common.files.write_atomic`, so an interrupted run leaves whole
files or none; a sample counts as done only when ``done.json`` exists and its hashes match.
While a run writes a folder it holds a lock on ``.lock`` there (``flock``: released when the
process and the workers it forked end, however they end), and a second run on the same folder
is refused after 5 s of asking (the workers of a run just killed take a moment to go). A run that
fails before its first sample (a bad seed or scheduler address) leaves no folder it made.
:func:`verify_dataset` also reports files the manifest does not list and a sample count that
disagrees with them.
Sample i draws from the i-th child of ``numpy.random.SeedSequence(seed)``, so the same seed
gives the same bytes whatever the number of workers and the order they finish in.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import io
import json
import math
import os
import shutil
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from common.checks import check_integer
from common.files import strict_json, write_atomic
from validation.datasets.samples import (
    CrowdSampleParameters,
    SampleParameters,
    sample_crowd_parameters,
    sample_parameters,
)
from validation.errors import DatasetError, DatasetExists, UnknownSchema
from validation.parallel import check_scheduler, map_jobs

if TYPE_CHECKING:
    from biped.trajectory import GaitTrajectory
    from robot.laser import LaserSpec
    from robot.log import LoggedScan
    from robot.model import PowerBot
    from robot.survey import CrowdScan, WalkScan

__all__ = [
    "DATASET_SCHEMA_VERSION",
    "DatasetError",
    "DatasetExists",
    "SampleParameters",
    "UnknownSchema",
    "generate_dataset",
    "load",
    "sample_parameters",
    "verify_dataset",
]

DATASET_SCHEMA_VERSION = 1
"""Version of the folder layout and file schemas written here."""

FORMATS = ("parquet", "mcap")


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _logged_columns(rows: list[LoggedScan]) -> dict[str, object]:
    """The columns of what the robot logged: stamp, sensor pose, base (tf), beams, ranges."""
    return {
        "t_s": [r.scan.stamp_s for r in rows],
        "sensor_x_m": [r.scan.sensor_pose[0] for r in rows],
        "sensor_y_m": [r.scan.sensor_pose[1] for r in rows],
        "sensor_yaw_rad": [r.scan.sensor_pose[2] for r in rows],
        "base_x_m": [r.base.x_m if r.base else math.nan for r in rows],
        "base_y_m": [r.base.y_m if r.base else math.nan for r in rows],
        "base_yaw_rad": [r.base.yaw_rad if r.base else math.nan for r in rows],
        "angle_min_rad": [r.scan.angle_min for r in rows],
        "angle_increment_rad": [r.scan.angle_increment for r in rows],
        "ranges_m": pa.array([r.scan.ranges for r in rows], type=pa.list_(pa.float32())),
        "intensities": pa.array([r.scan.intensities for r in rows], type=pa.list_(pa.float32())),
    }


def _scans_table(scans: list[WalkScan]) -> pa.Table:
    """One row per scan: its pose, the base, ranges, intensities, and what each beam hit.

    The beams' labels are :data:`robot.survey.BEAM_LABELS` (-1 nothing, 0 left leg, 1 right
    leg, 2 furniture, 3 wall).
    """
    return pa.table(
        {
            **_logged_columns([s.logged for s in scans]),
            "beam_label": pa.array(
                [s.beam_label if s.beam_label is not None else [] for s in scans],
                type=pa.list_(pa.int8()),
            ),
            "beams_on_left": [s.beams_on["left"] for s in scans],
            "beams_on_right": [s.beams_on["right"] for s in scans],
            "stage": pa.array([s.stage for s in scans], type=pa.int8()),
        }
    )


_ENTRIES = {
    "ranges_m": (
        "beam k at angle_min_rad + k * angle_increment_rad; REP-117: +inf nothing in range, "
        "-inf closer than range_min, NaN a dropout"
    ),
    "intensities": "beam k, as ranges_m",
    "beam_label": "beam k: -1 nothing, 0 left leg, 1 right leg, 2 furniture, 3 wall",
    "beam_person": "beam k: the walker hit (entry j of the walker_* lists), -1 none",
    "beam_item": "beam k: the scene item hit (its index in scene.toml), -1 none",
    "walker_x_m": "walker j (walker_{j:02d}.parquet), world frame",
    "walker_y_m": "walker j (walker_{j:02d}.parquet), world frame",
    "walker_present": "walker j: in the scene at this scan",
    "beams_on_left": "walker j: beams on its left leg",
    "beams_on_right": "walker j: beams on its right leg",
}
"""What the entries of each list column of a scans table are."""


def _described(table: pa.Table, spec: LaserSpec) -> pa.Table:
    """``table`` with its provenance and what the entries of each list column are.

    The provenance (pedlab version, frames, the laser) goes to the file's ``pedlab`` metadata.
    """
    from common.files import pedlab_version

    fields = [
        field.with_metadata({"entries": _ENTRIES[field.name]})
        if pa.types.is_list(field.type)
        else field
        for field in table.schema
    ]
    provenance = {
        "kind": "scans",
        "schema_version": DATASET_SCHEMA_VERSION,
        "pedlab_version": pedlab_version(),
        "frames": {
            "sensor_*, base_*": "odom: where the robot believes it is (its odometry)",
            "true_base_*, walker_*": "world",
        },
        "laser": asdict(spec),
    }
    schema = pa.schema(fields, metadata={"pedlab": json.dumps(provenance, sort_keys=True)})
    return table.cast(schema)


def _parquet_bytes(table: pa.Table) -> bytes:
    buffer = io.BytesIO()
    pq.write_table(table, buffer, compression="zstd")
    return buffer.getvalue()


def generate_sample(
    parameters: SampleParameters, folder: Path, formats: tuple[str, ...], cache_dir: Path | None
) -> dict[str, dict[str, object]]:
    """Make one sample's files in ``folder``; returns ``{file: {sha256, rows}}``."""
    from biped.gait import GaitParameters
    from biped.model import HumanModel
    from biped.swing import SwingCache
    from biped.walk import Step, Walker
    from robot.base import BaseState
    from robot.laser import Clutter
    from robot.model import PowerBot
    from robot.survey import scan_walk

    p = parameters
    robot = PowerBot.load()
    human = HumanModel.for_subject(p.height_m, p.mass_kg)
    gait = GaitParameters(stride_m=p.stride_m, period_s=p.period_s, step_width_m=p.step_width_m)
    walker = Walker(
        human, gait, cache=SwingCache(folder=cache_dir), section_height_m=robot.laser_height_m
    )
    plan = walker.straight_plan(p.steps)
    middle = range(2, 2 + min(3, p.steps - 3))
    plan = [
        Step(
            s.length_m,
            s.width_m,
            heading_change_rad=p.heading_change_rad / len(middle) if k in middle else 0.0,
            lateral_shift_m=p.lateral_shift_m / len(middle) if k in middle else 0.0,
        )
        for k, s in enumerate(plan)
    ]
    walk = walker.walk(plan)
    spec = _laser(p.spec, p.noise_sigma_m, p.dropout_probability)
    clutter = Clutter(circles=np.array(p.poles, dtype=float).reshape(-1, 3))
    start = BaseState(p.robot_x_m, p.robot_y_m, p.robot_yaw_rad, p.robot_speed_mps, 0.0)
    scans = scan_walk(
        walk, spec, start, np.random.default_rng(p.seed), clutter=clutter, robot=robot
    )
    files = _SampleFiles(folder, p)
    files.put("gait.parquet", _parquet_bytes(walk.to_table()), len(walk.time_s))
    return files.finish(
        formats, lambda: _scans_table(scans), [s.logged for s in scans], robot, spec
    )


def _laser(preset: str, noise_sigma_m: float, dropout_probability: float) -> LaserSpec:
    from robot.laser import LaserSpec

    return LaserSpec.preset(
        preset, noise_sigma_m=noise_sigma_m, dropout_probability=dropout_probability
    )


class _SampleFiles:
    """One sample's files, each written atomically, with their sha256 and row counts."""

    def __init__(self, folder: Path, parameters: SampleParameters | CrowdSampleParameters) -> None:
        if folder.exists():  # a stopped attempt's files: a sample is written whole, or again
            shutil.rmtree(folder)
        folder.mkdir(parents=True)
        self.folder = folder
        self.written: dict[str, dict[str, object]] = {}
        self.put("params.json", strict_json(asdict(parameters), sort_keys=True).encode(), 1)

    def put(self, name: str, data: bytes, rows: int) -> None:
        write_atomic(self.folder / name, data)
        self.written[name] = {"sha256": _sha256(data), "rows": rows}

    def finish(
        self,
        formats: tuple[str, ...],
        table: Callable[[], pa.Table],
        logged: list[LoggedScan],
        robot: PowerBot,
        spec: LaserSpec,
    ) -> dict[str, dict[str, object]]:
        """The scans in the formats asked, then ``done.json``; returns the records."""
        from robot.log import mcap_bytes

        if "parquet" in formats:
            self.put("scans.parquet", _parquet_bytes(_described(table(), spec)), len(logged))
        if "mcap" in formats:
            offset = robot.transform_laser_to_base[:3, 3]
            mount = (float(offset[0]), float(offset[1]), float(offset[2]))
            self.put("scans.mcap", mcap_bytes(logged, laser_in_base=mount), len(logged))
        write_atomic(self.folder / "done.json", strict_json(self.written, sort_keys=True))
        return self.written


def _crowd_scans_table(scans: list[CrowdScan], kinds: tuple[str, ...]) -> pa.Table:
    """One row per scan of a crowd.

    The logged pose and base (odometry), the true base, the ranges, and per beam what it
    hit: ``beam_label`` as :data:`robot.survey.BEAM_LABELS`,
    ``beam_person`` the walker (-1 none), ``beam_item`` the scene item (its index in the
    sample's ``scene.toml``, -1 none); per walker
    its centre, whether it is in the scene and the beams on each of its legs.
    """
    labels = []
    for s in scans:
        label = np.where(s.beam_side >= 0, s.beam_side, -1).astype(np.int8)
        on_item = s.beam_item >= 0
        wall = np.array([kind == "wall" for kind in kinds], dtype=bool)
        label[on_item] = np.where(wall[s.beam_item[on_item]], 3, 2)
        labels.append(label)
    return pa.table(
        {
            **_logged_columns([s.logged for s in scans]),
            "true_base_x_m": [s.true_base.x_m for s in scans],
            "true_base_y_m": [s.true_base.y_m for s in scans],
            "true_base_yaw_rad": [s.true_base.yaw_rad for s in scans],
            "beam_label": pa.array(labels, type=pa.list_(pa.int8())),
            "beam_person": pa.array([s.beam_person for s in scans], type=pa.list_(pa.int8())),
            "beam_item": pa.array([s.beam_item for s in scans], type=pa.list_(pa.int16())),
            "walker_x_m": pa.array([s.centres[:, 0] for s in scans], type=pa.list_(pa.float64())),
            "walker_y_m": pa.array([s.centres[:, 1] for s in scans], type=pa.list_(pa.float64())),
            "walker_present": pa.array([s.present for s in scans], type=pa.list_(pa.bool_())),
            "beams_on_left": pa.array([s.beams_on[:, 0] for s in scans], type=pa.list_(pa.int32())),
            "beams_on_right": pa.array(
                [s.beams_on[:, 1] for s in scans], type=pa.list_(pa.int32())
            ),
        }
    )


def generate_crowd_sample(
    parameters: CrowdSampleParameters,
    folder: Path,
    formats: tuple[str, ...],
    cache_dir: Path | None,
) -> dict[str, dict[str, object]]:
    """Make one crowd sample's files in ``folder``; returns ``{file: {sha256, rows}}``.

    Files: ``params.json``, ``scene.toml`` (the scene as scanned), ``walkers.json`` (each
    walker's route, subject, pose and start), ``walker_NN.parquet`` (each one's
    GaitTrajectory in its own frame), ``scans.parquet`` (:func:`_crowd_scans_table`) and,
    with mcap, ``scans.mcap`` (the tf from the odometry).
    """
    from biped.swing import SwingCache
    from robot.model import PowerBot
    from robot.survey import OdometryNoise
    from validation.run.crowd import ROUTES, route_walks, scan_crowd_in
    from world.presets import SCENES
    from world.scene import Scene

    p = parameters
    robot = PowerBot.load()
    scene = Scene.preset(p.scene) if p.scene in SCENES else Scene.from_toml(p.scene)
    # In the order scene.toml holds them (kind by kind), so that beam_item indexes that file.
    scene = Scene.from_text(scene.to_toml(), "scene.toml")
    walks = route_walks(p.scene, p.subjects, cache=SwingCache(folder=cache_dir))
    spec = _laser(p.spec, p.noise_sigma_m, p.dropout_probability)
    driving = p.robot == "driving"
    scans = scan_crowd_in(
        scene, walks, spec, np.random.default_rng(p.seed), robot_speed_mps=p.robot_speed_mps,
        odometry=OdometryNoise() if driving else None,
    )  # fmt: skip
    routes = ROUTES.get(p.scene, ROUTES["empty"])
    files = _SampleFiles(folder, p)
    files.put("scene.toml", scene.to_toml().encode(), len(scene.items))
    placements = [
        {
            "route": route.name,
            "height_m": placed.walk.height_m,
            "mass_kg": placed.walk.mass_kg,
            "pose": list(placed.pose),
            "start_s": placed.start_s,
        }
        for route, placed in zip(routes, walks, strict=False)
    ]
    files.put("walkers.json", strict_json(placements).encode(), len(walks))
    for k, placed in enumerate(walks):
        table = placed.walk.to_table()
        files.put(f"walker_{k:02d}.parquet", _parquet_bytes(table), len(placed.walk.time_s))
    return files.finish(
        formats,
        lambda: _crowd_scans_table(scans, scene.kinds),
        [s.logged for s in scans],
        robot,
        spec,
    )


def _sample_done(folder: Path) -> dict[str, dict[str, object]] | None:
    """The sample's file records if it is complete and intact, else ``None``."""
    done = folder / "done.json"
    if not done.is_file():
        return None
    try:
        records = json.loads(done.read_text())
    except json.JSONDecodeError:
        return None
    for name, record in records.items():
        path = folder / name
        if not path.is_file() or _sha256(path.read_bytes()) != record["sha256"]:
            return None
    return dict(records)


def _work(
    arguments: tuple[SampleParameters | CrowdSampleParameters, str, tuple[str, ...], str | None],
) -> tuple[int, dict[str, dict[str, object]]]:
    parameters, folder, formats, cache = arguments
    cache_dir = Path(cache) if cache else None
    if isinstance(parameters, CrowdSampleParameters):
        records = generate_crowd_sample(parameters, Path(folder), formats, cache_dir)
    else:
        records = generate_sample(parameters, Path(folder), formats, cache_dir)
    return parameters.index, records


_LOCK = ".lock"
_LOCK_WAIT_S = 5.0  # a held lock is asked again this long before the run is refused


@contextlib.contextmanager
def _locked(root: Path) -> Iterator[None]:
    """Hold the folder's lock while a run writes it (module docstring).

    Raises:
        DatasetError: If another process holds it.
    """
    import fcntl

    root.mkdir(parents=True, exist_ok=True)
    with open(root / _LOCK, "a+") as handle:
        deadline = time.monotonic() + _LOCK_WAIT_S
        while True:
            try:
                fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() < deadline:  # a killed run's workers may still be going
                    time.sleep(0.1)
                    continue
                handle.seek(0)
                holder = handle.read().strip() or "another process"
                raise DatasetError(
                    f"{root} is being written by {holder}; wait for it to end or choose another "
                    "folder"
                ) from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"pedlab (pid {os.getpid()})\n")
        handle.flush()
        try:
            yield
        finally:
            handle.seek(0)
            handle.truncate()
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


def _prepare_folder(
    root: Path, generation: dict[str, object], *, resume: bool, force: bool
) -> None:
    """Make the dataset's folder ready: refuse, replace or resume what is there.

    Raises:
        DatasetExists: If the folder holds a dataset and neither ``resume`` nor ``force``.
        DatasetError: If ``resume`` asks for another generation than the one started.
    """
    if root.is_file():
        raise IsADirectoryError(20, "the output is a file, not a folder", str(root))
    samples_dir = root / "samples"
    existing = (root / "manifest.json").exists() or samples_dir.exists()
    if existing and not (resume or force):
        raise DatasetExists(
            f"{root} already holds a dataset: add --resume to finish it or --force to replace it"
        )
    if force and not resume and samples_dir.exists():
        shutil.rmtree(samples_dir)
        (root / "manifest.json").unlink(missing_ok=True)
        (root / "generation.json").unlink(missing_ok=True)
    samples_dir.mkdir(parents=True, exist_ok=True)
    started = root / "generation.json"
    if resume and started.is_file():
        before = json.loads(started.read_text())
        if before != generation:
            raise DatasetError(
                f"{root} was started with {before}; --resume must ask the same, got {generation}"
            )
    write_atomic(started, strict_json(generation, sort_keys=True))


def generate_dataset(
    folder: str | os.PathLike[str],
    count: int,
    *,
    seed: int = 0,
    workers: int = 1,
    spec: str = "sick-lms200-1deg",
    formats: Iterable[str] = ("parquet",),
    resume: bool = False,
    force: bool = False,
    scheduler: str | None = None,
    scene: str = "empty",
    walkers: int = 1,
    progress: Callable[[str, int, int], None] | None = None,
) -> dict[str, object]:
    """Generate (or finish) a dataset; returns the manifest.

    Samples run on ``workers`` local processes, or on the Dask distributed cluster whose
    scheduler is at ``scheduler`` (``tcp://host:port``); the files are the same either way.
    With a scene other than ``empty`` or more than one walker, every sample is a crowd
    sample (:class:`CrowdSampleParameters`, :func:`generate_crowd_sample`): the scene's
    routes walked by ``walkers`` subjects, every beam labelled with its walker, leg or item.

    Raises:
        DatasetExists: If the folder holds a dataset and neither ``resume`` nor ``force``.
        ValueError: For a bad count, worker number or format.
    """
    from robot.laser import LaserSpec

    check_integer("n", count, 1, 1_000_000)
    check_integer("workers", workers, 1, 64)
    formats = tuple(formats)
    unknown = sorted(set(formats) - set(FORMATS))
    if unknown or not formats:
        raise ValueError(f"formats must be some of {', '.join(FORMATS)}, got {','.join(formats)}")
    LaserSpec.preset(spec)  # an unknown preset fails before any work
    crowd = scene != "empty" or walkers != 1
    if crowd:
        from validation.run.crowd import check_crowd_scene

        check_crowd_scene(scene, walkers)  # before any file is written
    check_integer("seed", seed, 0, 2**63 - 1)
    check_scheduler(scheduler)
    root = Path(folder)
    if root.is_file():
        raise IsADirectoryError(20, "the output is a file, not a folder", str(root))
    with _writing(root):
        samples_dir = root / "samples"
        generation: dict[str, object] = {
            "n": count,
            "seed": seed,
            "spec": spec,
            "formats": list(formats),
        }
        if crowd:
            generation.update(scene=scene, walkers=walkers)
        _prepare_folder(root, generation, resume=resume, force=force)
        children = np.random.SeedSequence(seed).spawn(count)
        parameters: list[SampleParameters | CrowdSampleParameters] = [
            sample_crowd_parameters(i, np.random.default_rng(child), spec, scene, walkers)
            if crowd
            else sample_parameters(i, np.random.default_rng(child), spec)
            for i, child in enumerate(children)
        ]
        records: dict[int, dict[str, dict[str, object]]] = {}
        todo = []
        for p in parameters:
            folder_i = samples_dir / f"{p.index:06d}"
            done = _sample_done(folder_i) if resume else None
            if done is not None:
                records[p.index] = done
            else:
                todo.append(p)
        from biped.swing import default_cache_folder

        cache = default_cache_folder()  # shared by every run (biped.swing.default_cache_folder)
        jobs = [(p, str(samples_dir / f"{p.index:06d}"), formats, str(cache)) for p in todo]
        finished = len(records)
        if progress is not None:
            progress("sample", finished, count)
        for _, (index, record) in map_jobs(_work, jobs, workers=workers, scheduler=scheduler):
            records[index] = record
            finished += 1
            if progress is not None:
                progress("sample", finished, count)
        files = {
            f"samples/{index:06d}/{name}": record
            for index in sorted(records)
            for name, record in sorted(records[index].items())
        }
        manifest: dict[str, object] = {
            "schema_version": DATASET_SCHEMA_VERSION,
            "pedlab_version": importlib.metadata.version("pedlab"),
            "seed": seed,
            "generation": generation,
            "samples": count,
            "files": files,
        }
        write_atomic(root / "manifest.json", strict_json(manifest, sort_keys=True))
        return manifest


def _any_sample(root: Path) -> bool:
    """Whether a sample of the folder was finished (its done.json written)."""
    return any((root / "samples").glob("*/done.json"))


@contextlib.contextmanager
def _writing(root: Path) -> Iterator[None]:
    """A run's hold on its folder while it writes it.

    Locked (:func:`_locked`), and removed if the run fails before its first sample in a folder
    it made: nothing of value is in it.
    """
    made = not root.exists() or not any(root.iterdir())
    try:
        with _locked(root):
            yield
    except BaseException:
        if made and not _any_sample(root):
            shutil.rmtree(root, ignore_errors=True)
        raise


def _manifest(root: Path) -> dict[str, object]:
    path = root / "manifest.json"
    if not path.is_file():
        raise DatasetError(
            f"{root} has no manifest.json: it is not a finished pedlab dataset "
            "(finish it with pedlab dataset --resume)"
        )
    try:
        manifest = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise DatasetError(f"{path}: not a JSON manifest ({err})") from err
    if not isinstance(manifest, dict) or not isinstance(manifest.get("files"), dict):
        raise DatasetError(
            f"{path}: a manifest is a JSON object with its files, got {type(manifest).__name__}"
            f" {str(manifest)[:40]}"
        )
    version = manifest.get("schema_version")
    if version != DATASET_SCHEMA_VERSION:
        raise UnknownSchema(
            f"{root} is a dataset of schema version {version!r}; this pedlab reads version "
            f"{DATASET_SCHEMA_VERSION}: regenerate it with this pedlab (pedlab dataset --force) "
            "or use the pedlab that wrote it"
        )
    return dict(manifest)


def verify_dataset(folder: str | os.PathLike[str]) -> list[str]:
    """Check every file against the manifest: existence, sha256, rows, schema.

    Returns:
        One line per bad file (empty when the dataset is intact).
    """
    root = Path(folder)
    manifest = _manifest(root)
    problems = []
    files = cast("dict[str, dict[str, object]]", manifest["files"])
    for name, record in sorted(files.items()):
        path = root / name
        if not path.is_file():
            problems.append(f"{name}: missing")
            continue
        data = path.read_bytes()
        if _sha256(data) != record["sha256"]:
            problems.append(f"{name}: sha256 differs from the manifest (changed or damaged)")
            continue
        if name.endswith(".parquet"):
            try:
                rows = pq.read_metadata(io.BytesIO(data)).num_rows
            except Exception as err:  # a damaged file with a matching hash cannot happen; be safe
                problems.append(f"{name}: not readable as Parquet ({err})")
                continue
            if rows != record["rows"]:
                problems.append(f"{name}: {rows} rows, the manifest says {record['rows']}")
    samples_dir = root / "samples"
    on_disk = sorted(
        p.relative_to(root).as_posix() for p in samples_dir.rglob("*") if p.is_file()
    ) if samples_dir.is_dir() else []  # fmt: skip
    for name in on_disk:
        if name not in files and not name.endswith("/done.json"):
            problems.append(f"{name}: not in the manifest (added after it was written)")
    listed = {name.split("/")[1] for name in files if name.startswith("samples/")}
    if manifest.get("samples") != len(listed):
        problems.append(
            f"manifest.json: says {manifest.get('samples')!r} samples, its files are of "
            f"{len(listed)}"
        )
    return problems


@dataclass(frozen=True)
class Sample:
    """One loaded sample.

    Attributes:
        parameters: What was sampled.
        gait: The ground truth (a crowd sample's first walker).
        scans: The scans table (pyarrow), or ``None`` when only MCAP was written.
        folder: Where its files are.
        walkers: A crowd sample's walks, each in its own frame (empty otherwise).
        placements: Where and when each of them walks (``walkers.json``).
    """

    parameters: SampleParameters | CrowdSampleParameters
    gait: GaitTrajectory
    scans: pa.Table | None
    folder: Path
    walkers: tuple[GaitTrajectory, ...] = ()
    placements: tuple[dict[str, object], ...] = ()


def load(folder: str | os.PathLike[str]) -> list[Sample]:
    """Load a verified dataset's samples (ground truth as GaitTrajectory, scans as a table).

    Raises:
        DatasetError: If the dataset has no manifest or fails verification.
        UnknownSchema: If it has another schema version.
    """
    from biped.trajectory import GaitTrajectory

    root = Path(folder)
    problems = verify_dataset(root)
    if problems:
        raise DatasetError(
            f"{root} fails verification: {problems[0]} (and {len(problems) - 1} more)"
        )
    samples = []
    for sample_dir in sorted((root / "samples").iterdir()):
        raw = json.loads((sample_dir / "params.json").read_text())
        scans_path = sample_dir / "scans.parquet"
        scans = pq.read_table(scans_path) if scans_path.is_file() else None
        if "scene" in raw:  # a crowd sample
            raw["subjects"] = tuple(tuple(s) for s in raw["subjects"])
            crowd = CrowdSampleParameters(**raw)
            walks = tuple(
                GaitTrajectory.load(sample_dir / f"walker_{k:02d}.parquet")
                for k in range(len(crowd.subjects))
            )
            placements = tuple(json.loads((sample_dir / "walkers.json").read_text()))
            samples.append(Sample(crowd, walks[0], scans, sample_dir, walks, placements))
            continue
        raw["poles"] = tuple(tuple(p) for p in raw["poles"])
        parameters = SampleParameters(**raw)
        gait = GaitTrajectory.load(sample_dir / "gait.parquet")
        samples.append(Sample(parameters, gait, scans, sample_dir))
    return samples
