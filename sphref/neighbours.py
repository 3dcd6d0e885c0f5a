"""Neighbour search: a 2D cell-linked list with optional periodicity in x and/or y.

Sources are binned into square-ish cells no smaller than the support radius and sorted by cell
with a stable counting sort, so that each cell's particles are contiguous in memory and the
neighbour order is deterministic: for a query point the cells are scanned row by row
(dy = -1, 0, 1; dx = -1, 0, 1), and within a cell by increasing sorted index.  The list is kept
in compressed rows (``start``, ``index``), ``index`` naming the sources by their original index.

Periodic directions use the minimum-image convention, so a periodic length must be at least
twice the support radius.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np
from numba import njit, prange


SKIN = 0.1  # the kept neighbour list's skin in units of h (sphref.neighbourhood)


class Box(NamedTuple):
    """Periodicity of the domain: ``Lx`` (``Ly``) > 0 makes x (y) periodic on [x0, x0 + Lx)."""

    x0: float = 0.0
    Lx: float = 0.0
    y0: float = 0.0
    Ly: float = 0.0

    @property
    def periodic(self) -> bool:
        return self.Lx > 0.0 or self.Ly > 0.0

    def for_pairs(self):
        """The box the pair loops take: ``None`` when no direction is periodic, so that numba
        compiles ``separation`` to the plain difference (the branch on the periods is pruned
        when the loop is compiled, not taken at every pair)."""
        return self if self.periodic else None


OPEN = Box()


def periodic_box(x_range=None, y_range=None) -> Box:
    """A :class:`Box` periodic on the given (min, max) ranges; ``None`` leaves a direction open."""
    x0, Lx = (0.0, 0.0) if x_range is None else (float(x_range[0]), float(x_range[1] - x_range[0]))
    y0, Ly = (0.0, 0.0) if y_range is None else (float(y_range[0]), float(y_range[1] - y_range[0]))
    for name, L in (("x", Lx), ("y", Ly)):
        if L < 0.0:
            raise ValueError(f"periodic range in {name} must have max > min")
    return Box(x0, Lx, y0, Ly)


@njit(cache=True, inline="always")
def separation(xa, ya, xb, yb, box):
    """x_ab = x_a - x_b, wrapped to the nearest image in periodic directions (``box`` None: an
    open domain, no wrap)."""
    x_ab = xa - xb
    y_ab = ya - yb
    if box is None:
        return x_ab, y_ab
    if box.Lx > 0.0:
        x_ab -= box.Lx * np.rint(x_ab / box.Lx)
    if box.Ly > 0.0:
        y_ab -= box.Ly * np.rint(y_ab / box.Ly)
    return x_ab, y_ab


def separation_array(xa, ya, xb, yb, box: Box):
    """x_a - x_b for arrays, wrapped to the nearest image in periodic directions."""
    x_ab = xa - xb
    y_ab = ya - yb
    if box.Lx > 0.0:
        x_ab = x_ab - box.Lx * np.rint(x_ab / box.Lx)
    if box.Ly > 0.0:
        y_ab = y_ab - box.Ly * np.rint(y_ab / box.Ly)
    return x_ab, y_ab


class Grid(NamedTuple):
    """The cells of a :class:`CellList`: origin (x0, y0), size (cx, cy) and count (ncx, ncy)."""

    x0: float
    y0: float
    cx: float
    cy: float
    ncx: int
    ncy: int


@dataclass
class CellList:
    """Sources binned into cells and sorted by cell (stable, so deterministic).

    ``order[j]`` is the original index of the j-th sorted source; the sources of cell
    ``c = iy * grid.ncx + ix`` are ``order[cell_start[c]:cell_start[c + 1]]``.
    """

    order: np.ndarray
    cell_start: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    grid: Grid
    support: float
    box: Box


@dataclass
class Neighbours:
    """Compressed neighbour rows: the neighbours of query a are ``index[start[a]:start[a+1]]``."""

    start: np.ndarray
    index: np.ndarray
    cells: CellList

    @property
    def n_pairs(self) -> int:
        return int(self.start[-1])


def _axis(lo, hi, L, origin, support):
    """Origin, cell size and cell count of one axis."""
    if L > 0.0:
        if L < 2.0 * support:
            raise ValueError(
                f"periodic length {L:g} is shorter than twice the support radius {support:g}")
        n = max(1, int(math.floor(L / support)))
        return origin, L / n, n
    n = max(1, int(math.floor((hi - lo) / support)) + 1)
    return lo, support, n


@njit(cache=True)
def _cell_of(x, y, grid, box):
    """Cell coordinates of a point in ``grid``; open directions clamp, periodic ones wrap."""
    x0, y0, cx, cy, ncx, ncy = grid
    if box.Lx > 0.0:
        x = x - box.Lx * math.floor((x - box.x0) / box.Lx)
    if box.Ly > 0.0:
        y = y - box.Ly * math.floor((y - box.y0) / box.Ly)
    ix = int(math.floor((x - x0) / cx))
    iy = int(math.floor((y - y0) / cy))
    ix = min(max(ix, 0), ncx - 1)
    iy = min(max(iy, 0), ncy - 1)
    return ix, iy


@njit(cache=True)
def _bin_and_sort(x, y, grid, box):
    """Stable counting sort of the sources by cell."""
    n = x.shape[0]
    ncell = grid.ncx * grid.ncy
    cell = np.empty(n, dtype=np.int64)
    count = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        ix, iy = _cell_of(x[i], y[i], grid, box)
        c = iy * grid.ncx + ix
        cell[i] = c
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    cell_start = count.copy()
    order = np.empty(n, dtype=np.int64)
    fill = count[:-1].copy()
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return order, cell_start


def build_cells(x: np.ndarray, y: np.ndarray, support: float, box: Box = OPEN,
                extent: tuple[float, float, float, float] | None = None) -> CellList:
    """Bin sources at (x, y) into cells of size >= ``support``.

    ``extent`` = (xmin, xmax, ymin, ymax) fixes the grid of open directions (queries outside
    it are clamped to the edge cells, which is exact); by default it is the sources' bounding box.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    if not support > 0.0:
        raise ValueError(f"support radius must be positive, got {support}")
    if extent is None:
        extent = (x.min(), x.max(), y.min(), y.max()) if x.size else (0.0, 0.0, 0.0, 0.0)
    x0, cx, ncx = _axis(extent[0], extent[1], box.Lx, box.x0, support)
    y0, cy, ncy = _axis(extent[2], extent[3], box.Ly, box.y0, support)
    grid = Grid(x0, y0, cx, cy, ncx, ncy)
    order, cell_start = _bin_and_sort(x, y, grid, box)
    return CellList(order, cell_start, x[order], y[order], grid, float(support), box)


@njit(cache=True, inline="always")
def _axis_cells(c, nc, periodic):
    """First cell, number of cells to scan, and whether to wrap, along one axis."""
    if periodic and nc < 3:
        return 0, nc, False
    return c - 1, 3, periodic


@njit(cache=True)
def _scan(xq, yq, xs, ys, order, cell_start, grid, box, r2max, out):
    """The sources within reach of one query point, in cell order: their indices written to
    out[0:n] (``out`` None: only counted); returns n.

    Branch-free over the candidates: each is written at out[n] and n advances only when it is
    in reach, since which candidates are in reach follows no pattern a branch predictor learns
    (so ``out`` must hold every candidate of the nine cells, plus one)."""
    ncx, ncy = grid.ncx, grid.ncy
    ix, iy = _cell_of(xq, yq, grid, box)
    jx0, nx, wrapx = _axis_cells(ix, ncx, box.Lx > 0.0)
    jy0, ny, wrapy = _axis_cells(iy, ncy, box.Ly > 0.0)
    n = 0
    for sy in range(ny):
        jy = jy0 + sy
        if wrapy:
            jy = jy % ncy
        elif jy < 0 or jy >= ncy:
            continue
        for sx in range(nx):
            jx = jx0 + sx
            if wrapx:
                jx = jx % ncx
            elif jx < 0 or jx >= ncx:
                continue
            c = jy * ncx + jx
            for j in range(cell_start[c], cell_start[c + 1]):
                x_qj, y_qj = separation(xq, yq, xs[j], ys[j], box)
                if out is not None:
                    out[n] = order[j]
                n += x_qj * x_qj + y_qj * y_qj <= r2max
    return n


@njit(cache=True, parallel=True)
def _neighbour_rows(xq, yq, xs, ys, order, cell_start, grid, box, r2max, buffers):
    """Count each query's neighbours, then write them, each thread through its row of
    ``buffers`` (nine times the fullest cell, plus one)."""
    nq = xq.shape[0]
    count = np.zeros(nq + 1, dtype=np.int64)
    for a in prange(nq):
        count[a + 1] = _scan(xq[a], yq[a], xs, ys, order, cell_start, grid, box, r2max, None)
    start = np.cumsum(count)
    index = np.empty(start[-1], dtype=np.int32)
    for a in prange(nq):
        buf = buffers[numba.get_thread_id()]
        n = _scan(xq[a], yq[a], xs, ys, order, cell_start, grid, box, r2max, buf)
        index[start[a]:start[a] + n] = buf[:n]
    return start, index


def neighbour_list(cells: CellList, xq: np.ndarray | None = None, yq: np.ndarray | None = None,
                   radius: float | None = None) -> Neighbours:
    """Neighbours within ``radius`` (default: the cell list's support) of each query point.

    Without query points the queries are the sources themselves (each lists itself too).
    """
    if xq is None:
        xq = np.empty_like(cells.xs)
        yq = np.empty_like(cells.ys)
        xq[cells.order] = cells.xs
        yq[cells.order] = cells.ys
    radius = cells.support if radius is None else float(radius)
    if radius > cells.support * (1.0 + 1e-12):
        raise ValueError(f"radius {radius:g} exceeds the cell list's support {cells.support:g}")
    xq = np.ascontiguousarray(xq, dtype=np.float64)
    yq = np.ascontiguousarray(yq, dtype=np.float64)
    fullest = int(np.max(np.diff(cells.cell_start))) if cells.cell_start.size > 1 else 0
    buffers = np.empty((numba.config.NUMBA_NUM_THREADS, 9 * fullest + 1), dtype=np.int32)
    start, index = _neighbour_rows(xq, yq, cells.xs, cells.ys, cells.order, cells.cell_start,
                                   cells.grid, cells.box, radius * radius, buffers)
    return Neighbours(start, index, cells)


def find_neighbours(x, y, support, box: Box = OPEN, xq=None, yq=None) -> Neighbours:
    """Cell list and neighbour list in one call."""
    cells = build_cells(x, y, support, box)
    return neighbour_list(cells, xq, yq)
