"""The leg cut compiled: :class:`biped.section.LegSectioner`'s inner loop in numba.

The same arithmetic as the numpy form kept beside it (:func:`biped.section.cut_numpy`), in the
same order, one face at a time instead of one pass per operation over thousands of faces:
each slab whose bounding sphere the plane reaches, each of its vertices' signed distance in
its link's frame, each of its faces that straddles the plane, the lone vertex, the two cut
points, the orientation from the face's outward normal, the world frame. No fast-math, and the
three-term dot products summed as numpy's einsum sums them here, (x₀ + x₂) + x₁: the segments
are those of the numpy form to the last bit on this kind of machine, and within 1e-12 m on any
(the tests check both).

Imported by :mod:`biped.section` only; compiled on first use and cached on disk
(``cache=True``), so a process pays the compilation once per installation.
"""

from __future__ import annotations

import numba
import numpy as np

from common.sums import pairwise_sum

__all__ = ["area_centroid", "cut"]


@numba.njit(cache=True, nogil=True)
def cut(
    vertices: np.ndarray,
    faces: np.ndarray,
    face_normals: np.ndarray,
    face_mesh: np.ndarray,
    vertex_mesh: np.ndarray,
    slab_centres: np.ndarray,
    slab_radii: np.ndarray,
    slab_mesh: np.ndarray,
    slab_face_start: np.ndarray,
    slab_faces: np.ndarray,
    slab_vertex_start: np.ndarray,
    slab_vertices: np.ndarray,
    left_mesh: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
    rotations: np.ndarray,
    translations: np.ndarray,
    distance: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """World-frame oriented segments where the plane cuts the leg meshes, and their sides.

    Args:
        vertices: The stacked meshes' vertices in their link frames, shape (V, 3) [m].
        faces: Their faces (vertex indices), shape (F, 3).
        face_normals: The faces' outward normals in their link frames, shape (F, 3).
        face_mesh: Each face's mesh, shape (F,).
        vertex_mesh: Each vertex's mesh, shape (V,).
        slab_centres: The cells' bounding spheres' centres, shape (K, 3) [m].
        slab_radii: Their radii, shape (K,) [m].
        slab_mesh: Each cell's mesh, shape (K,).
        slab_face_start: Cell k's faces are ``slab_faces[start[k]:start[k + 1]]``, (K + 1,).
        slab_faces: The cells' faces, one after the other.
        slab_vertex_start: Cell k's vertices are ``slab_vertices[start[k]:start[k + 1]]``.
        slab_vertices: The cells' vertices, one after the other.
        left_mesh: Whether mesh m is on the left leg, shape (M,).
        normals: The plane's normal n_L in each mesh's link frame, shape (M, 3).
        offsets: Its offset d_L (n_L · x = d_L) in each, shape (M,) [m].
        rotations: Each link's rotation in the world, shape (M, 3, 3).
        translations: Its translation, shape (M, 3) [m].
        distance: Scratch, one entry per vertex (overwritten).

    Returns:
        The left leg's and the right leg's segments, shape (n, 2, 2) each, their areas (2,)
        and their centroids (2, 2), left first.
    """
    slabs = len(slab_radii)
    near = np.zeros(slabs, dtype=np.bool_)
    candidates = 0
    for k in range(slabs):
        m = slab_mesh[k]
        along = (slab_centres[k, 0] * normals[m, 0] + slab_centres[k, 2] * normals[m, 2]) + (
            slab_centres[k, 1] * normals[m, 1]
        )
        if abs(along - offsets[m]) <= slab_radii[k]:
            near[k] = True
            candidates += slab_face_start[k + 1] - slab_face_start[k]
            for j in range(slab_vertex_start[k], slab_vertex_start[k + 1]):
                i = slab_vertices[j]
                mv = vertex_mesh[i]
                distance[i] = (
                    (vertices[i, 0] * normals[mv, 0] + vertices[i, 2] * normals[mv, 2])
                    + vertices[i, 1] * normals[mv, 1]
                ) - offsets[mv]
    segments = np.empty((candidates, 2, 2))
    left = np.empty(candidates, dtype=np.bool_)
    count = 0
    for k in range(slabs):
        if not near[k]:
            continue
        for j in range(slab_face_start[k], slab_face_start[k + 1]):
            f = slab_faces[j]
            a0 = distance[faces[f, 0]] > 0.0
            a1 = distance[faces[f, 1]] > 0.0
            a2 = distance[faces[f, 2]] > 0.0
            above = int(a0) + int(a1) + int(a2)
            if above == 0 or above == 3:
                continue
            # The lone vertex: the one above when one is above, else the one below (the
            # first such, as numpy's argmax and argmin take it).
            if above == 1:
                lone = 0 if a0 else (1 if a1 else 2)
            else:
                lone = 0 if not a0 else (1 if not a1 else 2)
            i0 = faces[f, lone]
            i1 = faces[f, (lone + 1) % 3]
            i2 = faces[f, (lone + 2) % 3]
            d0, d1, d2 = distance[i0], distance[i1], distance[i2]
            s1 = d0 / (d0 - d1)
            s2 = d0 / (d0 - d2)
            px = vertices[i0, 0] + s1 * (vertices[i1, 0] - vertices[i0, 0])
            py = vertices[i0, 1] + s1 * (vertices[i1, 1] - vertices[i0, 1])
            pz = vertices[i0, 2] + s1 * (vertices[i1, 2] - vertices[i0, 2])
            rx = vertices[i0, 0] + s2 * (vertices[i2, 0] - vertices[i0, 0])
            ry = vertices[i0, 1] + s2 * (vertices[i2, 1] - vertices[i0, 1])
            rz = vertices[i0, 2] + s2 * (vertices[i2, 2] - vertices[i0, 2])
            m = face_mesh[f]
            ux, uy, uz = normals[m, 0], normals[m, 1], normals[m, 2]
            ex, ey, ez = rx - px, ry - py, rz - pz
            c0 = uy * ez - uz * ey
            c1 = uz * ex - ux * ez
            c2 = ux * ey - uy * ex
            turn = (c0 * face_normals[f, 0] + c2 * face_normals[f, 2]) + c1 * face_normals[f, 1]
            if turn > 0.0:  # flipped: from r to p
                px, py, pz, rx, ry, rz = rx, ry, rz, px, py, pz
            for row in range(2):
                a, b, c = rotations[m, row, 0], rotations[m, row, 1], rotations[m, row, 2]
                t = translations[m, row]
                segments[count, 0, row] = ((a * px + c * pz) + b * py) + t
                segments[count, 1, row] = ((a * rx + c * rz) + b * ry) + t
            left[count] = left_mesh[m]
            count += 1
    sides = (segments[:count][left[:count]], segments[:count][~left[:count]])
    areas = np.empty(2)
    centroids = np.empty((2, 2))
    for side in range(2):
        areas[side], centroids[side, 0], centroids[side, 1] = area_centroid(sides[side])
    return sides[0], sides[1], areas, centroids


@numba.njit(cache=True, nogil=True)
def area_centroid(segments: np.ndarray) -> tuple[float, float, float]:
    """Area and centroid of an outline by Green's theorem (:mod:`biped.section`).

    Summed as numpy sums (:func:`biped.section.area_centroid_numpy`): the area's cross
    products pairwise, the centroid's moments row after row; the same bits.
    """
    n = len(segments)
    if n == 0:
        return 0.0, np.nan, np.nan
    cross = np.empty(n)
    for i in range(n):
        cross[i] = segments[i, 0, 0] * segments[i, 1, 1] - segments[i, 1, 0] * segments[i, 0, 1]
    area = 0.5 * pairwise_sum(cross, 0, n)
    mx = 0.0
    my = 0.0
    if abs(area) < 1e-12:  # a degenerate outline: the mean of its points
        for i in range(n):
            for end in range(2):
                mx += segments[i, end, 0]
                my += segments[i, end, 1]
        return area, mx / (2 * n), my / (2 * n)
    for i in range(n):
        mx += (segments[i, 0, 0] + segments[i, 1, 0]) * cross[i]
        my += (segments[i, 0, 1] + segments[i, 1, 1]) * cross[i]
    return area, mx / (6.0 * area), my / (6.0 * area)
