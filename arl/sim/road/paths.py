"""Straight segments and circular arcs as flat arrays: positions and headings of many
agents in one call.

Stepping hundreds of agents through highway-env's per-object lane methods would cost a
Python call per agent and frame; a :class:`PathSet` mirrors the same geometry, and the
tests check it against the lane objects.
"""

from __future__ import annotations

import math

import numpy as np


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


class PathSet:
    """Straight segments and circular arcs as arrays, evaluated many at a time.

    Arc convention is highway-env's ``CircularLane``: ``phi = phase0 + sign * s / r``
    and ``pos = centre + (r - lat * sign) * (cos phi, sin phi)``; ``sign = +1`` runs
    counter-clockwise. ``lat > 0`` is to the left of the direction of travel.
    """

    def __init__(self, items: list[tuple]):
        n = len(items)
        self.is_arc = np.zeros(n, bool)
        self.start = np.zeros((n, 2))
        self.dir = np.zeros((n, 2))
        self.length = np.zeros(n)
        self.center = np.zeros((n, 2))
        self.radius = np.ones(n)
        self.phase0 = np.zeros(n)
        self.sign = np.ones(n)
        for i, it in enumerate(items):
            if it[0] == "line":
                _, a, b = it
                d = np.asarray(b, float) - np.asarray(a, float)
                self.start[i] = a
                self.length[i] = np.hypot(*d)
                self.dir[i] = d / self.length[i]
            else:
                _, c, r, ph, sg = it
                self.is_arc[i] = True
                self.center[i], self.radius[i], self.phase0[i], self.sign[i] = c, r, ph, sg
                self.length[i] = r * np.pi / 2
                self.start[i] = np.asarray(c) + r * np.array([math.cos(ph), math.sin(ph)])
        self.yaw0 = np.arctan2(self.dir[:, 1], self.dir[:, 0])
        # plain-float copies: one scalar query in pure Python is ~10x faster than numpy
        self.table = np.column_stack([self.is_arc, self.start, self.dir, self.center, self.radius,
                                      self.phase0, self.sign, self.yaw0])
        self._rows = [tuple(map(float, r)) for r in self.table]

    def pose1(self, i: int, s: float, lat: float = 0.0) -> tuple[float, float, float]:
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, yaw0 = self._rows[i]
        if arc:
            phi = ph + sg * s / r
            rr = r - lat * sg
            return cx + rr * math.cos(phi), cy + rr * math.sin(phi), phi + sg * math.pi / 2
        return sx + s * dx - lat * dy, sy + s * dy + lat * dx, yaw0

    def local_one(self, i: int, x: np.ndarray, y: np.ndarray):
        """(s, lat) of many points in one path: the cheap case of :meth:`local`."""
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, _ = self._rows[i]
        if arc:
            ux, uy = x - cx, y - cy
            dphi = (np.arctan2(uy, ux) - ph + np.pi) % (2 * np.pi) - np.pi
            return sg * r * dphi, sg * (r - np.hypot(ux, uy))
        ux, uy = x - sx, y - sy
        return ux * dx + uy * dy, uy * dx - ux * dy

    def local1(self, i: int, x: float, y: float) -> tuple[float, float]:
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, _ = self._rows[i]
        if arc:
            phi = math.atan2(y - cy, x - cx)
            dphi = (phi - ph + math.pi) % (2 * math.pi) - math.pi
            return sg * dphi * r, sg * (r - math.hypot(x - cx, y - cy))
        return (x - sx) * dx + (y - sy) * dy, -(x - sx) * dy + (y - sy) * dx

    def __len__(self) -> int:
        return len(self.length)

    def pose(self, idx, s, lat=0.0):
        """World (x, y, yaw) of points at arc length ``s`` and offset ``lat``."""
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, yaw0 = self.table[idx].T
        phi = ph + sg * s / r
        rr = r - lat * sg
        arc = arc > 0.5
        x = np.where(arc, cx + rr * np.cos(phi), sx + s * dx - lat * dy)
        y = np.where(arc, cy + rr * np.sin(phi), sy + s * dy + lat * dx)
        yaw = np.where(arc, phi + sg * (np.pi / 2), yaw0)
        return x, y, yaw

    def xy(self, idx, s, lat=0.0):
        """:meth:`pose` without the heading, for callers that only need positions."""
        arc, sx, sy, dx, dy, cx, cy, r, ph, sg, _ = self.table[idx].T
        phi = ph + sg * s / r
        rr = r - lat * sg
        arc = arc > 0.5
        return (np.where(arc, cx + rr * np.cos(phi), sx + s * dx - lat * dy),
                np.where(arc, cy + rr * np.sin(phi), sy + s * dy + lat * dx))

    def local(self, idx, x, y):
        """(s, lat) of world points in paths ``idx`` (both broadcast)."""
        arc = self.is_arc[idx]
        dx = x - self.start[idx, 0]
        dy = y - self.start[idx, 1]
        d = self.dir[idx]
        cx = x - self.center[idx, 0]
        cy = y - self.center[idx, 1]
        sg = self.sign[idx]
        r = self.radius[idx]
        phi = np.arctan2(cy, cx)
        s_arc = sg * wrap(phi - self.phase0[idx]) * r
        lat_arc = sg * (r - np.hypot(cx, cy))
        s = np.where(arc, s_arc, dx * d[..., 0] + dy * d[..., 1])
        lat = np.where(arc, lat_arc, -dx * d[..., 1] + dy * d[..., 0])
        return s, lat
