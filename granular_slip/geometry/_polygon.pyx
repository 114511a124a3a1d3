# Mass properties of many convex polygons stored as one flat vertex array.
from granular_slip._typedefs cimport float64_t, int64_t


def mass_properties(
    const float64_t[:, ::1] vertices,   # IN (n_vertices, 2) [m]
    const int64_t[::1] offsets,         # IN (n_polygons + 1,)
    float64_t[::1] areas,               # OUT (n_polygons,) [m^2]
    float64_t[:, ::1] centroids,        # OUT (n_polygons, 2) [m]
    float64_t[::1] polar_moments,       # OUT (n_polygons,) [m^4], about the centroid
):
    """Shoelace area, centroid and polar second moment of area of each polygon."""
    cdef Py_ssize_t p, k, start, stop, n
    cdef float64_t x0, y0, x1, y1, cross, a, cx, cy, jxx, ox, oy
    with nogil:
        for p in range(offsets.shape[0] - 1):
            start = offsets[p]
            stop = offsets[p + 1]
            n = stop - start
            # work relative to the first vertex to limit cancellation
            ox = vertices[start, 0]
            oy = vertices[start, 1]
            a = 0.0
            cx = 0.0
            cy = 0.0
            jxx = 0.0
            for k in range(n):
                x0 = vertices[start + k, 0] - ox
                y0 = vertices[start + k, 1] - oy
                x1 = vertices[start + (k + 1) % n, 0] - ox
                y1 = vertices[start + (k + 1) % n, 1] - oy
                cross = x0 * y1 - x1 * y0
                a += cross
                cx += (x0 + x1) * cross
                cy += (y0 + y1) * cross
                jxx += (x0 * x0 + x0 * x1 + x1 * x1 + y0 * y0 + y0 * y1 + y1 * y1) * cross
            a *= 0.5
            cx /= 6.0 * a
            cy /= 6.0 * a
            areas[p] = a
            centroids[p, 0] = cx + ox
            centroids[p, 1] = cy + oy
            # polar moment about the local origin, moved to the centroid
            polar_moments[p] = jxx / 12.0 - a * (cx * cx + cy * cy)
