"""Geometry shared by the model, the methods and the plant: surface bases, hulls, projections."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """a x b of 3-vectors along the last axis, broadcast: ``numpy.cross``'s arithmetic (the same
    products and differences) without its axis handling, which dominates for small arrays."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def tangent_bases(normals: NDArray[np.float64]) -> NDArray[np.float64]:
    """Two unit vectors t1, t2 orthogonal to each unit normal n, with t1 x t2 = n, ``(..., 2, 3)``.

    t1 is the world x axis projected on the plane (the world y axis when n is
    nearly along x), t2 = n x t1.
    """
    helper = np.where(np.abs(normals[..., :1]) < 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    first = helper - np.sum(helper * normals, axis=-1, keepdims=True) * normals
    first = first / np.linalg.norm(first, axis=-1, keepdims=True)
    return np.stack([first, cross(normals, first)], axis=-2)


def hull_projection(points: NDArray[np.float64], target: NDArray[np.float64]) -> NDArray[np.float64]:
    """Closest point to ``target`` in the convex hull of ``points`` (rows, any dimension)."""
    from scipy.optimize import nnls  # here: scipy.optimize takes most of a bare import's time

    weight = 1e4 * (1.0 + float(np.max(np.abs(points))) + float(np.max(np.abs(target))))
    matrix = np.vstack([points.T, weight * np.ones(len(points))])
    lam, _ = nnls(matrix, np.concatenate([target, [weight]]))
    lam = lam / lam.sum()
    return np.asarray(lam @ points)


def rectangle_axes(normal: NDArray[np.float64], yaw: float) -> NDArray[np.float64]:
    """Length and width axes (u, v) of a rectangle on a surface of unit ``normal``.

    u is the world x axis projected on the surface (the world y axis when the
    normal is parallel to x), v = n x u, both turned by ``yaw`` about n.
    """
    ex = np.array([1.0, 0.0, 0.0])
    u = ex - (ex @ normal) * normal
    if np.linalg.norm(u) < 1e-9:
        ey = np.array([0.0, 1.0, 0.0])
        u = ey - (ey @ normal) * normal
    u = u / np.linalg.norm(u)
    v = cross(normal, u)
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([c * u + s * v, -s * u + c * v])


def convex_hull_ccw(points: NDArray[np.float64]) -> list[int]:
    """Indices of the 2-D convex hull vertices in counter-clockwise order.

    Points on or within a relative 1e-9 of a hull edge are left out; the hull
    of the rest is then inside the true one, so a cone built from it is a subset.
    The chain itself keeps every strictly convex vertex (so the extremes stay,
    even when rounding puts a point of an edge first in the sort); the points
    within the tolerance of the edge joining their neighbours are dropped after.
    """
    n = len(points)
    if n <= 1:
        return list(range(n))
    xy = points.tolist()  # Python floats: the same arithmetic as numpy's scalars, without their overhead
    order = sorted(range(n), key=lambda k: (xy[k][0], xy[k][1]))
    extent = float(np.ptp(points, axis=0).max())
    tol = 1e-9 * max(extent, 1e-12) ** 2

    def turn(o: int, a: int, b: int) -> float:
        po, pa, pb = xy[o], xy[a], xy[b]
        return float((pa[0] - po[0]) * (pb[1] - po[1]) - (pa[1] - po[1]) * (pb[0] - po[0]))

    lower: list[int] = []
    for k in order:
        while len(lower) >= 2 and turn(lower[-2], lower[-1], k) <= 0.0:
            lower.pop()
        lower.append(k)
    upper: list[int] = []
    for k in reversed(order):
        while len(upper) >= 2 and turn(upper[-2], upper[-1], k) <= 0.0:
            upper.pop()
        upper.append(k)
    hull = lower[:-1] + upper[:-1]
    while len(hull) > 2:
        flat = [i for i in range(len(hull)) if turn(hull[i - 1], hull[i], hull[(i + 1) % len(hull)]) <= tol]
        if not flat:
            break

        def span(i: int) -> float:  # the middle point of a nearly straight run has the farthest neighbours
            return float(np.sum((points[hull[(i + 1) % len(hull)]] - points[hull[i - 1]]) ** 2))

        del hull[max(flat, key=span)]
    if len(hull) == 2 and np.linalg.norm(points[hull[0]] - points[hull[1]]) <= 1e-9 * max(extent, 1e-12):
        return hull[:1]
    return hull
