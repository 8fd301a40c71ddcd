"""meshcat views of pedlab's models: a live viewer in the browser, or a self-contained page.

meshcat runs offline: its viewer's JavaScript ships in the wheel, and
:meth:`meshcat.Visualizer.static_html` returns one page with the scene inlined, which a browser
opens from disk with no server and no network.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import meshcat
import meshcat.animation as manim
import meshcat.geometry as mg
import numpy as np

from biped.gait import SIDES
from biped.model import HumanModel
from biped.trajectory import GaitTrajectory
from common.files import write_atomic
from common.planar import rotation

if TYPE_CHECKING:
    from validation.run.simulation import EncounterRecord
    from world.scene import Scene

__all__ = [
    "FURNITURE_RGB",
    "WALKER_RGB",
    "WALL_RGB",
    "add_encounter_animation",
    "add_gait_animation",
    "add_human",
    "add_scene",
    "add_tinted_human",
    "encounter_page",
    "gait_page",
    "human_page",
    "open_visualizer",
    "scene_page",
    "set_human_pose",
    "write_encounter_page",
    "write_gait_page",
    "write_human_page",
    "write_scene_page",
]

_CAMERA_POSITION_M = (2.6, -2.2, 1.4)
"""Where the default camera looks from, in the world frame [m]: front left, above the hips."""
_CAMERA_TARGET_M = (0.0, 0.0, 0.9)


def _colour(rgba: tuple[float, float, float, float]) -> int:
    red, green, blue = (round(255 * c) for c in rgba[:3])
    return (red << 16) | (green << 8) | blue


@contextlib.contextmanager
def open_visualizer(*, quiet: bool = True) -> Iterator[meshcat.Visualizer]:
    """Start a meshcat server on localhost and close it on exit.

    Args:
        quiet: Swallow meshcat's own "You can open the visualizer…" line.
    """
    stream = io.StringIO() if quiet else None
    with contextlib.redirect_stdout(stream) if stream is not None else contextlib.nullcontext():
        vis = meshcat.Visualizer()
    try:
        yield vis
    finally:
        _close(vis)


def _close(vis: meshcat.Visualizer) -> None:
    """Stop the server subprocess (meshcat 0.3.2's own ``close`` calls a missing method)."""
    window = vis.window
    window.zmq_socket.close(linger=0)
    process = getattr(window, "server_proc", None)
    if process is not None:
        process.terminate()
        process.wait(timeout=10)


def _set_camera(
    vis: meshcat.Visualizer,
    position: tuple[float, ...],
    target: tuple[float, float, float] = _CAMERA_TARGET_M,
) -> None:
    """Put the camera at ``position`` looking at ``target`` (world frame, metres).

    meshcat's orbit controls always look at the origin of the world, whatever the camera's
    frame: to look at ``target`` the content, the floor grid and the axes are moved by
    ``-target`` (the picture is the same as a camera that looks at ``target``).
    """
    shift = np.eye(4)
    shift[:3, 3] = np.negative(target)
    for path in ("/meshcat", "/Grid", "/Axes"):
        vis[path].set_transform(shift)
    # The camera is y-up inside "/Cameras/default/rotated": (x, y, z) in the world is
    # (x, z, -y) there.
    x, y, z = (p - t for p, t in zip(position, target, strict=True))
    vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])


def add_human(vis: meshcat.Visualizer, human: HumanModel, path: str = "human") -> None:
    """Add every visual mesh of ``human`` under ``path``, one node per mesh.

    Poses are set separately by :func:`set_human_pose`.
    """
    for index, visual in enumerate(human.visual_meshes):
        node = vis[path][f"{index:02d}_{visual.link}"]
        geometry = mg.TriangularMeshGeometry(visual.mesh.vertices, visual.mesh.faces)
        node.set_object(geometry, mg.MeshLambertMaterial(color=_colour(visual.rgba)))


def set_human_pose(
    vis: meshcat.Visualizer, human: HumanModel, q: np.ndarray, path: str = "human"
) -> None:
    """Place the meshes added by :func:`add_human` at configuration ``q``."""
    for index, visual in enumerate(human.visual_meshes):
        transform = human.transform_frame_to_world(q, visual.link)
        vis[path][f"{index:02d}_{visual.link}"].set_transform(transform)


def human_page(human: HumanModel, q: np.ndarray | None = None) -> str:
    """A self-contained HTML page of the human at ``q`` (default: standing).

    Returns:
        The page's text; it needs no server and no network.
    """
    q = human.neutral_configuration() if q is None else q
    with open_visualizer() as vis:
        add_human(vis, human)
        set_human_pose(vis, human, q)
        _set_camera(vis, _CAMERA_POSITION_M)
        return str(vis.static_html())


def write_human_page(
    human: HumanModel, path: str | os.PathLike[str], q: np.ndarray | None = None
) -> Path:
    """Write :func:`human_page` to ``path`` (temporary file, then rename); returns the path."""
    return write_atomic(path, human_page(human, q))


_LEG_RGB = {"left": 0x33B35A, "right": 0xCC4D40}


def add_gait_animation(
    vis: meshcat.Visualizer,
    human: HumanModel,
    trajectory: GaitTrajectory,
    *,
    fps: float = 30.0,
    path: str = "human",
) -> manim.Animation:
    """Add the human, its ankle paths, and an animation of the walk; returns the animation.

    Args:
        vis: The visualizer.
        human: The model the trajectory was made for.
        trajectory: The walk to replay.
        fps: Frames per second of the animation (the walk is resampled to it).
        path: Scene path of the human.
    """
    add_human(vis, human, path)
    for side, positions in trajectory.ankle_m.items():
        vertices = np.asarray(positions, dtype=np.float32).T
        vis["ankle_paths"][side].set_object(
            mg.Line(mg.PointsGeometry(vertices), mg.LineBasicMaterial(color=_LEG_RGB[side]))
        )
    animation = manim.Animation(default_framerate=fps)
    duration = float(trajectory.time_s[-1] - trajectory.time_s[0])
    frames = max(1, round(duration * fps) + 1)
    for frame in range(frames):
        t = trajectory.time_s[0] + frame / fps
        k = int(np.clip(np.searchsorted(trajectory.time_s, t), 0, len(trajectory.time_s) - 1))
        with animation.at_frame(vis, frame) as frame_vis:
            set_human_pose(frame_vis, human, trajectory.q[k], path)
    vis.set_animation(animation, play=True, repetitions=1000)
    return animation


def gait_page(trajectory: GaitTrajectory, *, fps: float = 30.0) -> str:
    """A self-contained, animated HTML page of a walk (plays on load, loops)."""
    human = HumanModel.for_subject(trajectory.height_m, trajectory.mass_kg)
    with open_visualizer() as vis:
        add_gait_animation(vis, human, trajectory, fps=fps)
        middle = trajectory.q[len(trajectory.q) // 2, :3]
        _set_camera(
            vis,
            tuple(np.add(_CAMERA_POSITION_M, (middle[0], middle[1], 0.0))),
            target=(float(middle[0]), float(middle[1]), 0.8),
        )
        return str(vis.static_html())


def write_gait_page(
    trajectory: GaitTrajectory, path: str | os.PathLike[str], *, fps: float = 30.0
) -> Path:
    """Write :func:`gait_page` to ``path`` (temporary file, then rename); returns the path."""
    return write_atomic(path, gait_page(trajectory, fps=fps))


_STAGE_RGB = {0: 0x888888, 1: 0xCC4D40, 2: 0xF2A03D, 3: 0x33B35A, 4: 0x3D8FF2}
"""Stage plate colours: double support grey; the right leg's stages 1-2 red and orange, the
left leg's 3-4 green and blue."""


def _powerbot_mesh() -> mg.TriangularMeshGeometry:
    """The PowerBot's URDF visuals as one mesh in its ``base_footprint`` frame."""
    import yourdfpy

    from robot.model import PowerBot

    urdf = yourdfpy.URDF.load(str(PowerBot.urdf_path()), build_collision_scene_graph=False)
    mesh = urdf.scene.to_mesh()
    return mg.TriangularMeshGeometry(np.asarray(mesh.vertices), np.asarray(mesh.faces))


def _planar(x: float, y: float, yaw: float, z: float = 0.0) -> np.ndarray:
    transform = np.eye(4)
    transform[:2, :2] = rotation(yaw)
    transform[:3, 3] = (x, y, z)
    return transform


FURNITURE_RGB = 0x8B5A2B
"""Furniture is drawn brown."""
WALL_RGB = 0xB4B4B4
"""Walls light grey, half transparent, and low (1 m) so that the room can be seen into."""
WALKER_RGB = (0xC030C0, 0xF2F2F2, 0x20B0B0, 0xE07020)
"""The other walkers of an encounter, one colour each — magenta, white, … (the pedestrian
keeps its green left and red right legs; none is the sky's blue)."""

_DRAWN_HEIGHT_M = {"Wall": 1.0, "Table": 0.72, "Chair": 0.45, "Box": 1.0, "Pole": 0.9}
"""How tall each kind of item is drawn [m]; the laser sees them at 0.1 m."""


def add_scene(vis: meshcat.Visualizer, scene: Scene, path: str = "scene") -> None:
    """Add a scene's walls and furniture under ``path``.

    What the laser sees of each item (legs as cylinders, sides as thin slabs) is drawn up to
    the item's height, with table tops and chair seats.
    """
    for index, item in enumerate(scene.items):
        kind = type(item).__name__
        height = _DRAWN_HEIGHT_M.get(kind, 0.8)
        wall = item.kind == "wall"
        material = mg.MeshLambertMaterial(
            color=WALL_RGB if wall else FURNITURE_RGB, opacity=0.5 if wall else 1.0,
            transparent=wall,
        )  # fmt: skip
        node = vis[path][f"{index:03d}_{kind.lower()}"]
        circles, segments = item.geometry()
        for k, (x, y, r) in enumerate(circles):
            node[f"c{k}"].set_object(mg.Cylinder(height, r), material)
            node[f"c{k}"].set_transform(_planar(x, y, 0.0, height / 2) @ _rot_x_90())
        for k, (a, b) in enumerate(segments):
            length = float(np.hypot(*(b - a)))
            if length < 1e-6:
                continue
            yaw = float(np.arctan2(*(b - a)[::-1]))
            middle = (a + b) / 2
            node[f"s{k}"].set_object(mg.Box([length, 0.05 if wall else 0.02, height]), material)
            node[f"s{k}"].set_transform(_planar(middle[0], middle[1], yaw, height / 2))
        top = _top(item)
        if top is not None:
            (x, y), size, yaw = top
            node["top"].set_object(mg.Box([size[0], size[1], 0.03]), material)
            node["top"].set_transform(_planar(x, y, yaw, height))


def _top(item: object) -> tuple[tuple[float, float], tuple[float, float], float] | None:
    """A table's top or a chair's seat: centre, size and yaw; ``None`` for other items."""
    from world.items import Chair, Table

    if isinstance(item, Table):
        return item.centre, item.size, item.yaw_rad
    if isinstance(item, Chair):
        return item.centre, (item.size_m, item.size_m), item.yaw_rad
    return None


def add_tinted_human(vis: meshcat.Visualizer, human: HumanModel, path: str, rgb: int) -> None:
    """:func:`add_human` with every mesh in one colour (another walker than the pedestrian)."""
    for index, visual in enumerate(human.visual_meshes):
        node = vis[path][f"{index:02d}_{visual.link}"]
        geometry = mg.TriangularMeshGeometry(visual.mesh.vertices, visual.mesh.faces)
        node.set_object(geometry, mg.MeshLambertMaterial(color=rgb))


def scene_page(scene: Scene) -> str:
    """A self-contained HTML page of a scene, seen from above its south-west corner."""
    with open_visualizer() as vis:
        add_scene(vis, scene)
        x0, y0, x1, y1 = scene.bounds
        target = ((x0 + x1) / 2, (y0 + y1) / 2, 0.3)
        span = max(x1 - x0, y1 - y0, 2.0)
        _set_camera(vis, (target[0] - 0.3 * span, target[1] - 0.9 * span, 0.7 * span), target)
        return str(vis.static_html())


def write_scene_page(scene: Scene, path: str | os.PathLike[str]) -> Path:
    """Write :func:`scene_page` to ``path`` (temporary file, then rename)."""
    return write_atomic(path, scene_page(scene))


def _add_encounter_scene(
    vis: meshcat.Visualizer, record: EncounterRecord, human: HumanModel
) -> list[HumanModel]:
    """The replay's objects; returns the other walkers' models, in the record's order.

    The human, the robot and its path, the goal, legs and stages, the scene and the other
    walkers.
    """
    add_human(vis, human, "human")
    add_scene(vis, record.scene)
    others = []
    for index, walker in enumerate(record.others):
        model = HumanModel.for_subject(float(walker["height_m"]), float(walker["mass_kg"]))  # type: ignore[arg-type]
        add_tinted_human(vis, model, f"walker_{index + 1}", WALKER_RGB[index % len(WALKER_RGB)])
        others.append(model)
    vis["robot"].set_object(_powerbot_mesh(), mg.MeshLambertMaterial(color=0xD9B230))
    robot_path = np.column_stack([record.robot[:, :2], np.full(len(record.robot), 0.01)])
    vis["paths"]["robot"].set_object(
        mg.Line(
            mg.PointsGeometry(robot_path.T.astype(np.float32)), mg.LineBasicMaterial(color=0xD9B230)
        )
    )
    goal = np.eye(4)
    goal[:2, 3] = record.goal_xy
    vis["goal"].set_object(mg.Cylinder(0.01, 0.15), mg.MeshLambertMaterial(color=0x222222))
    vis["goal"].set_transform(goal @ _rot_x_90())
    for side in SIDES:
        for state, geometry in (("seen", mg.Sphere(0.05)), ("hidden", mg.Sphere(0.03))):
            material = mg.MeshLambertMaterial(
                color=_LEG_RGB[side], opacity=1.0 if state == "seen" else 0.35, transparent=True
            )
            vis["estimate"][side][state].set_object(geometry, material)
    for stage, colour in _STAGE_RGB.items():
        vis["stage"][str(stage)].set_object(
            mg.Box([0.3, 0.3, 0.02]), mg.MeshLambertMaterial(color=colour)
        )
    return others


def _add_beams(
    beams: meshcat.Visualizer,
    record: EncounterRecord,
    k: int,
    angles: np.ndarray,
    laser_height_m: float,
) -> None:
    """Scan ``k``'s hits and the beams that returned, from the laser to their hits."""
    hits = _hits_in_world(record, k, angles, laser_height_m)
    beams["hits"].set_object(
        mg.Points(
            mg.PointsGeometry(hits.T.astype(np.float32)),
            mg.PointsMaterial(size=0.03, color=0xE03030),
        )
    )
    origin = np.array([*record.laser_pose[k, :2], hits[0, 2]])
    rays = np.empty((2 * len(hits), 3))
    rays[0::2], rays[1::2] = origin, hits
    beams["rays"].set_object(
        mg.LineSegments(
            mg.PointsGeometry(rays.T.astype(np.float32)),
            mg.LineBasicMaterial(color=0xE08080, opacity=0.35, transparent=True),
        )
    )


def add_encounter_animation(
    vis: meshcat.Visualizer, record: EncounterRecord, *, fps: float = 15.0
) -> manim.Animation:
    """Add a closed-loop run and its animation; returns the animation.

    The scene: the human's meshes, the PowerBot's URDF visuals, the laser's beams that
    returned and their hits, the
    estimated legs (a solid sphere when measured, a small faint one when hidden), a plate over
    the pedestrian coloured by the estimated stage (grey double support, red and orange the
    seed's stages 1-2, green and blue 3-4), the goal and the robot's path.

    Args:
        vis: The visualizer.
        record: The run.
        fps: Frames per second of the replay (the scans are resampled to it).
    """
    from biped.model import HumanModel
    from robot.model import PowerBot

    scenario = record.scenario
    human = HumanModel.for_subject(scenario.height_m, scenario.mass_kg)
    others = _add_encounter_scene(vis, record, human)
    duration = record.duration_s
    frames = max(1, int(duration * fps) + 1)
    angles = scenario.laser_spec().angles_rad
    laser_height_m = PowerBot.load().laser_height_m
    animation = manim.Animation(default_framerate=fps)
    for frame in range(frames):
        k = int(
            np.clip(
                np.searchsorted(record.time_s, record.time_s[0] + frame / fps),
                0,
                len(record.time_s) - 1,
            )
        )
        _add_beams(vis["beams"][f"{frame:04d}"], record, k, angles, laser_height_m)
        with animation.at_frame(vis, frame) as frame_vis:
            set_human_pose(frame_vis, human, record.q[k], "human")
            for index, model in enumerate(others):
                set_human_pose(frame_vis, model, record.others_q[k, index], f"walker_{index + 1}")
            x, y, yaw = record.robot[k, :3]
            frame_vis["robot"].set_transform(_planar(x, y, yaw))
            for f in (frame - 1, frame, frame + 1):
                if 0 <= f < frames:
                    frame_vis["beams"][f"{f:04d}"].set_property("visible", "boolean", f == frame)
            for index, side in enumerate(SIDES):
                position = record.estimate_position[k, index]
                hidden = bool(record.estimate_hidden[k, index])
                for state in ("seen", "hidden"):
                    shown = bool(np.all(np.isfinite(position))) and (state == "hidden") == hidden
                    node = frame_vis["estimate"][side][state]
                    node.set_property("visible", "boolean", shown)
                    if shown:
                        node.set_transform(_planar(position[0], position[1], 0.0, 0.1))
            body = np.nanmean(record.section_centroid[k], axis=0)
            for stage in _STAGE_RGB:
                node = frame_vis["stage"][str(stage)]
                shown = int(record.estimate_stage[k]) == stage and bool(np.all(np.isfinite(body)))
                node.set_property("visible", "boolean", shown)
                if shown:
                    node.set_transform(_planar(body[0], body[1], 0.0, 1.95))
    vis.set_animation(animation, play=True, repetitions=1000)
    # Frame every place the robot and the walkers go (a walker that slows is still far away
    # when the robot has moved; after the crossing it walks on past the robot's start).
    visited = np.vstack(
        [record.robot[:, :2], record.goal_xy[None], record.q[:, :2]]
        + [record.others_q[:, i, :2] for i in range(record.others_q.shape[1])]
    )
    low, high = np.nanmin(visited, axis=0), np.nanmax(visited, axis=0)
    middle = (low + high) / 2
    target = (float(middle[0]), float(middle[1]), 0.3)
    room = 1.6 if record.scene.items or record.others else 1.0  # a room: from farther
    back = max(room, float(np.max(high - low)) / 6.0)
    _set_camera(vis, (target[0] - 2.0 * back, target[1] - 3.6 * back, 2.4 * back), target)
    return animation


def _rot_x_90() -> np.ndarray:
    transform = np.eye(4)
    transform[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]
    return transform


def _hits_in_world(
    record: EncounterRecord, k: int, angles: np.ndarray, height: float
) -> np.ndarray:
    """The scan's finite returns at scan k as world points at the laser's height (P, 3)."""
    ranges = record.ranges[k]
    finite = np.isfinite(ranges)
    x, y, yaw = record.laser_pose[k]
    r, a = ranges[finite], angles[finite] + yaw
    points = np.column_stack([x + r * np.cos(a), y + r * np.sin(a), np.full(len(r), height)])
    return points if len(points) else np.array([[x, y, height]])  # nothing returned


def encounter_page(record: EncounterRecord, *, fps: float = 15.0) -> str:
    """A self-contained, animated HTML page replaying a closed-loop run."""
    with open_visualizer() as vis:
        add_encounter_animation(vis, record, fps=fps)
        return str(vis.static_html())


def write_encounter_page(
    record: EncounterRecord, path: str | os.PathLike[str], *, fps: float = 15.0
) -> Path:
    """Write :func:`encounter_page` to ``path`` (temporary file, then rename)."""
    return write_atomic(path, encounter_page(record, fps=fps))
