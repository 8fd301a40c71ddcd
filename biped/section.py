"""Cross-sections of the leg meshes by a horizontal plane, as the laser sees them.

A laser 0.1 m above the floor sees each leg as the curve where the plane z = h cuts the leg's
meshes. :class:`LegSectioner` computes those cuts for a configuration, fast:

- each mesh's faces are grouped into 8 × 4 × 4 cells along its principal axes; a cell whose
  bounding sphere the plane misses is skipped;
- the plane is moved into each mesh's link frame (one 3-vector and one offset) instead of the
  mesh's thousands of vertices into the world;
- every triangle that straddles the plane gives one segment, oriented with the surface's
  outward normal so that the cut's outline runs counter-clockwise seen from above; the area
  and centroid then follow from Green's theorem over the segments, in any order:

      A = ½ Σ (x_a y_b - x_b y_a),   c = 1/(6A) Σ (a + b)(x_a y_b - x_b y_a)

Segments are returned in the world frame ``W`` (x, y at z = h) for the ray caster. The cut
runs compiled (:mod:`biped.section_kernel`, one face at a time); the numpy form it was written
from is kept as its reference (``sections(..., compiled=False)``), and gives the same bits.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from biped.model import LEG_LINKS, HumanModel
from common.kernels import compiled as resolve_compiled

__all__ = ["LegSection", "LegSectioner", "sectioner_for"]


@dataclass(frozen=True)
class LegSection:
    """One leg's cut by the plane z = height.

    Attributes:
        side: ``"left"`` or ``"right"``.
        height_m: Height of the plane above the floor [m].
        segments: Oriented segments in the world frame, shape (n, 2, 2): n × (start, end) × (x, y)
            [m]; the outline is counter-clockwise seen from above. Empty when the plane misses
            the leg.
        area_m2: Area enclosed [m²] (0 when empty).
        centroid: Area centroid (x, y) [m], NaN when empty.
    """

    side: str
    height_m: float
    segments: np.ndarray
    area_m2: float
    centroid: np.ndarray

    @property
    def is_empty(self) -> bool:
        """Whether the plane misses the leg."""
        return len(self.segments) == 0

    def polygons(self, tolerance_m: float = 1e-7) -> list[np.ndarray]:
        """The outline as closed loops, each counter-clockwise, shape (k, 2) [m].

        Segments are chained end to start; consecutive triangles of a watertight mesh share
        their cut points exactly, so the chains close. A shank and a foot give two loops.
        """
        remaining = dict(enumerate(self.segments))
        scale = 1.0 / tolerance_m

        def key(point: np.ndarray) -> tuple[int, int]:
            return round(float(point[0]) * scale), round(float(point[1]) * scale)

        by_start: dict[tuple[int, int], list[int]] = {}
        for i, seg in remaining.items():
            by_start.setdefault(key(seg[0]), []).append(i)
        loops: list[np.ndarray] = []
        while remaining:
            first, segment = remaining.popitem()
            by_start[key(segment[0])].remove(first)
            points = [segment[0], segment[1]]
            while True:
                candidates = by_start.get(key(points[-1]), [])
                if not candidates:
                    break
                nxt = candidates.pop()
                points.append(remaining.pop(nxt)[1])
            loops.append(np.array(points[:-1] if len(points) > 2 else points))
        return loops


_CELLS = (8, 4, 4)
"""Cells per mesh along its three principal axes: a plane cuts a few, and only their faces are
tested (a shank cut across its length and a foot cut along its length both skip most)."""


def _slabs(vertices: np.ndarray, faces: np.ndarray) -> list[np.ndarray]:
    """Face indices grouped into cells of a grid aligned with the mesh's principal axes."""
    centred = vertices - vertices.mean(axis=0)
    axes = np.linalg.svd(centred, full_matrices=False)[2]
    coordinates = (vertices[faces].mean(axis=1) - vertices.mean(axis=0)) @ axes.T  # (F, 3)
    cell = np.zeros(len(faces), dtype=np.int64)
    for k, count in enumerate(_CELLS):
        edges = np.quantile(coordinates[:, k], np.linspace(0.0, 1.0, count + 1)[1:-1])
        cell = cell * count + np.searchsorted(edges, coordinates[:, k])
    order = np.argsort(cell, kind="stable")
    boundaries = np.nonzero(np.diff(cell[order]))[0] + 1
    return [part for part in np.split(order, boundaries) if len(part)]


class LegSectioner:
    """Cuts the leg meshes of a :class:`HumanModel` by horizontal planes.

    All leg meshes are stacked into one vertex and one face array at construction, with the
    slabs' bounding spheres, so that a cut is a few vectorised passes over the faces near the
    plane, whatever the number of meshes.

    Args:
        human: The model whose leg meshes (:meth:`HumanModel.leg_meshes`) are cut.
    """

    def __init__(self, human: HumanModel) -> None:
        self.human = human
        self._model = human.model
        self._data = human.model.createData()
        meshes = human.leg_meshes()
        vertices, faces, normals, face_mesh, vertex_mesh = [], [], [], [], []
        slab_faces, slab_vertices, slab_centres, slab_radii, slab_mesh = [], [], [], [], []
        self._frame_ids: list[int] = []
        self._sides: list[str] = []
        offset = 0
        face_offset = 0
        for side, links in LEG_LINKS.items():
            for link in links:
                index = len(self._frame_ids)
                mesh = meshes[link]
                v = np.asarray(mesh.vertices, dtype=float)
                f = np.asarray(mesh.faces, dtype=np.int64)
                for slab in _slabs(v, f):
                    used = np.unique(f[slab])
                    points = v[used]
                    centre = (points.min(axis=0) + points.max(axis=0)) / 2
                    slab_faces.append(slab + face_offset)
                    slab_vertices.append(used + offset)
                    slab_centres.append(centre)
                    slab_radii.append(float(np.linalg.norm(points - centre, axis=1).max()))
                    slab_mesh.append(index)
                vertices.append(v)
                faces.append(f + offset)
                normals.append(np.asarray(mesh.face_normals, dtype=float))
                face_mesh.append(np.full(len(f), index))
                vertex_mesh.append(np.full(len(v), index))
                self._frame_ids.append(human.frame_id(link))
                self._sides.append(side)
                offset += len(v)
                face_offset += len(f)
        self._vertices = np.concatenate(vertices)
        self._faces = np.concatenate(faces)
        self._normals = np.concatenate(normals)
        self._face_mesh = np.concatenate(face_mesh)
        self._vertex_mesh = np.concatenate(vertex_mesh)
        self._slab_faces = slab_faces
        self._slab_vertices = slab_vertices
        self._slab_centres = np.array(slab_centres)
        self._slab_radii = np.array(slab_radii)
        self._slab_mesh = np.array(slab_mesh)
        self._left_mesh = np.array([side == "left" for side in self._sides])
        # The compiled cut's flat form: cell k's faces are flat[start[k]:start[k + 1]].
        self._slab_face_start = np.cumsum([0] + [len(f) for f in slab_faces]).astype(np.int64)
        self._slab_face_flat = np.concatenate(slab_faces).astype(np.int64)
        self._slab_vertex_start = np.cumsum([0] + [len(v) for v in slab_vertices]).astype(np.int64)
        self._slab_vertex_flat = np.concatenate(slab_vertices).astype(np.int64)
        self._distance = np.empty(len(self._vertices))

    def sections(
        self, q: np.ndarray, height_m: float = 0.1, *, compiled: bool | None = None
    ) -> dict[str, LegSection]:
        """Both legs' cuts at configuration ``q``.

        Args:
            q: Configuration of the human, shape (nq,).
            height_m: Height of the cutting plane above the floor [m].
            compiled: Cut with the compiled kernel (:mod:`biped.section_kernel`); ``False``
                runs the numpy form it is checked against (same segments, 10× slower);
                ``None``: :func:`common.kernels.use_compiled`.

        Returns:
            ``{"left": LegSection, "right": LegSection}``.
        """
        rotations, translations = self._placements(q)
        # The plane in each link frame: n_L · x = d_L with n_L = Rᵀ e_z, d_L = h - t_z.
        normals = np.ascontiguousarray(rotations[:, 2, :])
        offsets = height_m - translations[:, 2]
        if resolve_compiled(compiled):
            from biped.section_kernel import cut

            left, right, areas, centroids = cut(
                self._vertices,
                self._faces,
                self._normals,
                self._face_mesh,
                self._vertex_mesh,
                self._slab_centres,
                self._slab_radii,
                self._slab_mesh,
                self._slab_face_start,
                self._slab_face_flat,
                self._slab_vertex_start,
                self._slab_vertex_flat,
                self._left_mesh,
                normals,
                offsets,
                rotations,
                translations,
                self._distance,
            )
            parts = {
                "left": (left, float(areas[0]), centroids[0]),
                "right": (right, float(areas[1]), centroids[1]),
            }
        else:
            segments, owner = self._cut_numpy(normals, offsets, rotations, translations)
            parts = {}
            for side, mask in (("left", owner), ("right", ~owner)):
                part = segments[mask]
                parts[side] = (part, *area_centroid_numpy(part))
        result = {}
        for side, (part, area, centroid) in parts.items():
            part.setflags(write=False)
            centroid.setflags(write=False)
            result[side] = LegSection(side, height_m, part, area, centroid)
        return result

    def _placements(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each leg mesh's link rotation (M, 3, 3) and translation (M, 3) in the world."""
        pin.forwardKinematics(self._model, self._data, np.asarray(q, dtype=float))
        placements = [pin.updateFramePlacement(self._model, self._data, i) for i in self._frame_ids]
        rotations = np.array([p.rotation for p in placements])
        translations = np.array([p.translation for p in placements])
        return rotations, translations

    def _cut_numpy(
        self,
        normals: np.ndarray,
        offsets: np.ndarray,
        rotations: np.ndarray,
        translations: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """World-frame oriented segments, in numpy: the reference of the compiled cut.

        Returns:
            The segments, shape (n, 2, 2), and whether each belongs to the left leg.
        """
        slab_distance = np.einsum("ij,ij->i", self._slab_centres, normals[self._slab_mesh])
        near = np.nonzero(np.abs(slab_distance - offsets[self._slab_mesh]) <= self._slab_radii)[0]
        if len(near) == 0:
            return np.zeros((0, 2, 2)), np.zeros(0, dtype=bool)
        candidates = np.concatenate([self._slab_faces[i] for i in near])
        used = np.concatenate([self._slab_vertices[i] for i in near])
        mesh_of = self._vertex_mesh[used]
        distance = np.empty(len(self._vertices))
        distance[used] = (
            np.einsum("ij,ij->i", self._vertices[used], normals[mesh_of]) - offsets[mesh_of]
        )
        candidate_faces = self._faces[candidates]
        above = distance[candidate_faces] > 0.0  # (F, 3)
        count = above.sum(axis=1)
        keep = (count == 1) | (count == 2)
        crossing, faces, above, count = (
            candidates[keep],
            candidate_faces[keep],
            above[keep],
            count[keep],
        )
        # The lone vertex: the one above when one is above, else the one below.
        lone = np.where(count == 1, np.argmax(above, axis=1), np.argmin(above, axis=1))
        rows = np.arange(len(faces))
        i0, i1, i2 = (faces[rows, (lone + k) % 3] for k in range(3))
        d0, d1, d2 = distance[i0], distance[i1], distance[i2]
        v0, v1, v2 = self._vertices[i0], self._vertices[i1], self._vertices[i2]
        p = v0 + (d0 / (d0 - d1))[:, None] * (v1 - v0)
        r = v0 + (d0 / (d0 - d2))[:, None] * (v2 - v0)
        # Orient each segment so that (up × segment) points inward, against the outward normal:
        # then the outline runs counter-clockwise seen from above.
        mesh = self._face_mesh[crossing]
        up = normals[mesh]
        flip = np.einsum("ij,ij->i", np.cross(up, r - p), self._normals[crossing]) > 0.0
        start = np.where(flip[:, None], r, p)
        end = np.where(flip[:, None], p, r)
        rotation, translation = rotations[mesh], translations[mesh]
        world_start = np.einsum("fij,fj->fi", rotation[:, :2, :], start) + translation[:, :2]
        world_end = np.einsum("fij,fj->fi", rotation[:, :2, :], end) + translation[:, :2]
        return np.stack([world_start, world_end], axis=1), self._left_mesh[mesh]


def area_centroid_numpy(segments: np.ndarray) -> tuple[float, np.ndarray]:
    """Area [m²] and centroid [m] of oriented segments (module docstring), in numpy.

    The reference of :func:`biped.section_kernel.area_centroid`.
    """
    if len(segments) == 0:
        return 0.0, np.array([np.nan, np.nan])
    a, b = segments[:, 0, :], segments[:, 1, :]
    cross = a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]
    area = 0.5 * float(cross.sum())
    if abs(area) < 1e-12:
        return area, np.mean(segments.reshape(-1, 2), axis=0)
    centroid = ((a + b) * cross[:, None]).sum(axis=0) / (6.0 * area)
    return area, centroid


_SECTIONERS: weakref.WeakKeyDictionary[HumanModel, LegSectioner] = weakref.WeakKeyDictionary()


def sectioner_for(human: HumanModel) -> LegSectioner:
    """The cutter of a model's legs, built once per model (its tables take 0.1 s).

    What a :class:`LegSectioner` keeps between calls is scratch that each call overwrites
    first, so sharing one gives the same sections.
    """
    sectioner = _SECTIONERS.get(human)
    if sectioner is None:
        sectioner = _SECTIONERS[human] = LegSectioner(human)
    return sectioner
