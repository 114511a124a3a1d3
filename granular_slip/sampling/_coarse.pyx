"""Compiled coarse-graining kernels: overlaps of polygons and segments with
horizontal slabs, and deposition of per-item quantities into slab sums.

Imported only by :mod:`granular_slip.sampling.coarse`, which fixes dtypes and
contiguity, allocates the outputs and computes the slab ranges. Every kernel
has a NumPy oracle in :mod:`granular_slip.sampling.reference`.

Sparse layout shared by the kernels: item ``i`` touches the slabs
``first[i], ..., first[i] + counts[i] - 1``; column ``j`` of a weight array
refers to slab ``first[i] + j``. Columns ``j >= counts[i]`` are not touched.
"""
from granular_slip._typedefs cimport float64_t, intp_t, int64_t


cdef inline float64_t _clamp(float64_t value, float64_t low, float64_t high) noexcept nogil:
    if value < low:
        return low
    if value > high:
        return high
    return value


cdef inline float64_t _edge_strip_integral(
    float64_t x0, float64_t y0, float64_t x1, float64_t y1, float64_t low, float64_t high
) noexcept nogil:
    """Integral of x dy along the part of edge (x0, y0) -> (x1, y1) with
    low <= y <= high. Summed over the edges of a closed counter-clockwise
    polygon it is the area of the polygon inside the strip: the boundary of
    the clipped region adds only horizontal pieces, along which dy = 0."""
    cdef float64_t ya, yb, t
    if y0 == y1:
        return 0.0
    ya = _clamp(y0, low, high)
    yb = _clamp(y1, low, high)
    if ya == yb:
        return 0.0
    # x is linear in y along the edge: the integral is (yb - ya) x(mid-height).
    t = (0.5 * (ya + yb) - y0) / (y1 - y0)
    return (yb - ya) * (x0 + t * (x1 - x0))


def polygon_slab_areas(
    const int64_t[::1] vertex_offsets,  # IN (n_bodies + 1,)
    const float64_t[::1] xs,            # IN (n_vertices,) x relative to the body centre [m]
    const float64_t[::1] ys,            # IN (n_vertices,) y [m]
    const float64_t[::1] edges,         # IN (n_slabs + 1,) [m]
    const intp_t[::1] first,            # IN (n_bodies,)
    const intp_t[::1] counts,           # IN (n_bodies,)
    float64_t[:, ::1] areas,            # OUT (n_bodies, n_span) [m^2]
):
    """Area of each counter-clockwise polygon inside each slab it touches."""
    cdef intp_t n_bodies = first.shape[0]
    cdef intp_t b, j, s, v, w
    cdef int64_t start, stop
    cdef float64_t low, high, total
    with nogil:
        for b in range(n_bodies):
            start = vertex_offsets[b]
            stop = vertex_offsets[b + 1]
            for j in range(counts[b]):
                s = first[b] + j
                low = edges[s]
                high = edges[s + 1]
                total = 0.0
                for v in range(start, stop):
                    w = v + 1 if v + 1 < stop else start
                    total = total + _edge_strip_integral(xs[v], ys[v], xs[w], ys[w], low, high)
                areas[b, j] = total


def segment_slab_fractions(
    const float64_t[::1] y_from,   # IN (n_segments,) [m]
    const float64_t[::1] y_to,     # IN (n_segments,) [m]
    const float64_t[::1] edges,    # IN (n_slabs + 1,) [m]
    const intp_t[::1] first,       # IN (n_segments,)
    const intp_t[::1] counts,      # IN (n_segments,)
    float64_t[:, ::1] fractions,   # OUT (n_segments, n_span)
):
    """Fraction of the length of each straight segment inside each slab.

    Only the heights of the end points matter: the length inside a horizontal
    strip is proportional to the height range inside it. A horizontal segment
    lies in one slab and gets fraction 1 there.
    """
    cdef intp_t n_segments = first.shape[0]
    cdef intp_t k, j, s
    cdef float64_t low, high, span
    with nogil:
        for k in range(n_segments):
            low = y_from[k] if y_from[k] < y_to[k] else y_to[k]
            high = y_to[k] if y_from[k] < y_to[k] else y_from[k]
            span = high - low
            for j in range(counts[k]):
                s = first[k] + j
                if span > 0.0:
                    fractions[k, j] = (
                        _clamp(high, edges[s], edges[s + 1]) - _clamp(low, edges[s], edges[s + 1])
                    ) / span
                else:
                    fractions[k, j] = 1.0


def deposit(
    const intp_t[::1] first,            # IN (n_items,)
    const intp_t[::1] counts,           # IN (n_items,)
    const float64_t[:, ::1] weights,    # IN (n_items, n_span)
    const float64_t[:, ::1] values,     # IN (n_items, n_quantities)
    float64_t[:, ::1] sums,             # IN/OUT (n_slabs, n_quantities), added to
):
    """sums[first[i] + j, q] += weights[i, j] * values[i, q] for j < counts[i]."""
    cdef intp_t n_items = first.shape[0]
    cdef intp_t n_quantities = values.shape[1]
    cdef intp_t i, j, s, q
    cdef float64_t weight
    with nogil:
        for i in range(n_items):
            for j in range(counts[i]):
                s = first[i] + j
                weight = weights[i, j]
                for q in range(n_quantities):
                    sums[s, q] = sums[s, q] + weight * values[i, q]
