"""Meshes built in code for the tests and the benchmarks: a torus."""

from __future__ import annotations

import numpy as np


def torus(centre, major: float, minor: float, n: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n m, 3), triangles (2 n m, 3)) of a torus about z through `centre`: `n` steps
    round the ring of radius `major`, `m` round the tube of radius `minor`, two triangles a quad."""
    u, v = np.meshgrid(2 * np.pi * np.arange(n) / n, 2 * np.pi * np.arange(m) / m, indexing="ij")
    ring = major + minor * np.cos(v)
    vertices = np.stack([ring * np.cos(u), ring * np.sin(u), minor * np.sin(v)], axis=-1).reshape(-1, 3) + centre
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    a, b, c, d = i * m + j, ((i + 1) % n) * m + j, ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
    triangles = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return vertices, triangles
