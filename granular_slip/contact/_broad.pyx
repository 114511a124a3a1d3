# Broad phase: a uniform cell grid, optionally periodic along x.
from libc.math cimport fabs, floor, sqrt
from granular_slip._typedefs cimport float64_t, int64_t


def cell_pairs(
    const float64_t[:, ::1] positions,  # IN (n_bodies, 2) [m], x in [0, L) when periodic
    const float64_t[::1] radii,         # IN (n_bodies,) bounding radii [m]
    const float64_t[:, ::1] velocities, # IN (n_bodies, 3) v_x, v_y [m/s], omega [rad/s]
    float64_t cell_size,                # IN >= the largest centre distance of a kept pair [m]
    float64_t margin,                   # IN the smallest alert of a pair [m]
    float64_t horizon,                  # IN alert of a pair >= horizon x its closing-speed bound [s]
    float64_t periodic_length,          # IN period along x [m], 0 for none
    int64_t[::1] cell_of,               # WORK (n_bodies,)
    int64_t[::1] cell_start,            # WORK (>= n_cells + 1,)
    int64_t[::1] sorted_bodies,         # WORK (n_bodies,)
    int64_t[:, ::1] pairs,              # OUT (capacity, 2), i < j
    float64_t[::1] shifts,              # OUT (capacity,) x shift to add to body j [m]
    float64_t[::1] alerts,              # OUT (capacity,) alert distance of the pair [m]
):
    """Candidate pairs whose bounding circles come within their alert distance
    max(margin, horizon w_ij), w_ij = |v_i - v_j| + |omega_i| r_i + |omega_j| r_j
    the fastest the pair can close (Galilean-invariant).

    Returns the number of pairs found; when it exceeds ``pairs.shape[0]`` only
    the first ``capacity`` are stored and the caller must retry with more room.
    ``cell_start`` must hold at least ``n_cells_x * n_cells_y + 1`` entries,
    as returned by :func:`grid_shape`.
    """
    cdef Py_ssize_t n = positions.shape[0]
    cdef Py_ssize_t capacity = pairs.shape[0]
    cdef Py_ssize_t i, j, b, c, k, kk, count = 0
    cdef int64_t nx, ny, cx, cy, ox, oy, gx, gy, dx, dy, m, n_images, n_stencil
    cdef float64_t xmin, ymin, xmax, ymax, width_x, shift, ddx, ddy, reach, alert, dvx, dvy
    cdef bint periodic = periodic_length > 0
    # the contract on cell_size, with room for its rounding
    cdef float64_t beyond = 1.0000001 * cell_size * cell_size
    cdef int64_t stencil_x[5]
    cdef int64_t stencil_y[5]
    stencil_x[:] = [0, 1, -1, 0, 1]
    stencil_y[:] = [0, 0, 1, 1, 1]
    if n == 0:
        return 0
    with nogil:
        xmin = positions[0, 0]
        xmax = xmin
        ymin = positions[0, 1]
        ymax = ymin
        for i in range(n):
            xmin = min(xmin, positions[i, 0])
            xmax = max(xmax, positions[i, 0])
            ymin = min(ymin, positions[i, 1])
            ymax = max(ymax, positions[i, 1])
        if periodic:
            nx = _periodic_columns(periodic_length, cell_size)
            width_x = periodic_length / nx
            xmin = 0.0
        else:
            nx = <int64_t> floor((xmax - xmin) / cell_size) + 1
            width_x = cell_size
        ny = <int64_t> floor((ymax - ymin) / cell_size) + 1
        # counting sort of the bodies by cell
        for c in range(nx * ny + 1):
            cell_start[c] = 0
        for i in range(n):
            cx = <int64_t> floor((positions[i, 0] - xmin) / width_x)
            if cx >= nx:
                cx = nx - 1
            if cx < 0:
                cx = 0
            cy = <int64_t> floor((positions[i, 1] - ymin) / cell_size)
            if cy >= ny:
                cy = ny - 1
            cell_of[i] = cy * nx + cx
            cell_start[cell_of[i] + 1] += 1
        for c in range(nx * ny):
            cell_start[c + 1] += cell_start[c]
        for i in range(n):
            sorted_bodies[cell_start[cell_of[i]]] = i
            cell_start[cell_of[i]] += 1
        for c in range(nx * ny, 0, -1):
            cell_start[c] = cell_start[c - 1]
        cell_start[0] = 0
        # half stencil: each neighbouring pair of cells is visited once; a period narrower
        # than three cells is one column, whose cells meet their row and the row above
        # through the images j - L, j and j + L (every image within a cell, as cell <= L)
        n_images = 1
        n_stencil = 5
        if periodic and nx == 1:
            n_images = 3
            n_stencil = 2
            stencil_x[:2] = [0, 0]
            stencil_y[:2] = [0, 1]
        for c in range(nx * ny):
            cx = c % nx
            cy = c // nx
            for k in range(n_stencil):
                for m in range(n_images):
                    gx = cx + stencil_x[k]
                    gy = cy + stencil_y[k]
                    shift = (m - 1) * periodic_length if n_images == 3 else 0.0
                    if gy >= ny:
                        continue
                    if gx < 0 or gx >= nx:
                        if not periodic:
                            continue
                        if gx < 0:
                            gx += nx
                            shift = -periodic_length
                        else:
                            gx -= nx
                            shift = periodic_length
                    for kk in range(cell_start[c], cell_start[c + 1]):
                        i = sorted_bodies[kk]
                        for b in range(cell_start[gy * nx + gx], cell_start[gy * nx + gx + 1]):
                            j = sorted_bodies[b]
                            if k == 0 and j <= i:
                                continue
                            ddx = positions[j, 0] + shift - positions[i, 0]
                            ddy = positions[j, 1] - positions[i, 1]
                            # no kept pair is farther apart than a cell: skip the closing speed
                            if ddx * ddx + ddy * ddy > beyond:
                                continue
                            dvx = velocities[j, 0] - velocities[i, 0]
                            dvy = velocities[j, 1] - velocities[i, 1]
                            alert = max(margin, horizon * (sqrt(dvx * dvx + dvy * dvy)
                                                           + fabs(velocities[i, 2]) * radii[i]
                                                           + fabs(velocities[j, 2]) * radii[j]))
                            reach = radii[i] + radii[j] + alert
                            if ddx * ddx + ddy * ddy > reach * reach:
                                continue
                            if count < capacity:
                                if i < j:
                                    pairs[count, 0] = i
                                    pairs[count, 1] = j
                                    shifts[count] = shift
                                else:
                                    pairs[count, 0] = j
                                    pairs[count, 1] = i
                                    shifts[count] = -shift
                                alerts[count] = alert
                            count += 1
    return count


def grid_cells(const float64_t[:, ::1] positions, float64_t cell_size, float64_t periodic_length):
    """Number of cells the grid of :func:`cell_pairs` will use."""
    cdef Py_ssize_t i, n = positions.shape[0]
    cdef float64_t xmin, xmax, ymin, ymax
    if n == 0:
        return 1
    xmin = xmax = positions[0, 0]
    ymin = ymax = positions[0, 1]
    for i in range(n):
        xmin = min(xmin, positions[i, 0])
        xmax = max(xmax, positions[i, 0])
        ymin = min(ymin, positions[i, 1])
        ymax = max(ymax, positions[i, 1])
    if periodic_length > 0:
        nx = _periodic_columns(periodic_length, cell_size)
    else:
        nx = <int64_t> floor((xmax - xmin) / cell_size) + 1
    ny = <int64_t> floor((ymax - ymin) / cell_size) + 1
    return nx * ny


cdef inline int64_t _periodic_columns(float64_t periodic_length, float64_t cell_size) noexcept nogil:
    """Columns of cells across the period: floor(L / cell), or one when fewer than three fit."""
    cdef int64_t nx = <int64_t> floor(periodic_length / cell_size)
    return nx if nx >= 3 else 1
