# The layered flow field of relative_motion: layer means, their merging, the
# piecewise-linear interpolation and every body's speed relative to it, in one
# walk of the bodies sorted by height.
from libc.math cimport fabs, floor, hypot
from granular_slip._typedefs cimport float64_t, int64_t


def layered_speeds(
    const float64_t[:, ::1] positions,   # IN (n_bodies, 2) [m]
    const float64_t[:, ::1] velocities,  # IN (n_bodies, 3) v_x, v_y [m/s], omega [rad/s]
    const float64_t[::1] radii,          # IN (n_bodies,) bounding radii [m]
    float64_t layer,                     # IN layer height [m] > 0
    const int64_t[::1] order,            # IN (n_bodies,) the bodies by increasing height
    int64_t[::1] layer_of,               # WORK (n_bodies,)
    float64_t[:, ::1] nodes,             # WORK (n_bodies + 2, 4) count, height, v_x, v_y of each layer
    float64_t[::1] speeds,               # OUT (n_bodies,) speed relative to the field [m/s]
):
    """Speeds of the bodies relative to the layer-averaged flow; returns the field's
    steepest slope |dV/dy| [1/s]. The arithmetic is that of
    :func:`granular_slip.contact.reference.relative_motion` (NumPy's bincount sums in
    body order, its interp formula), so the two agree to rounding."""
    cdef Py_ssize_t n = positions.shape[0]
    cdef Py_ssize_t i, b, k, n_rows, n_nodes
    cdef float64_t ymin, ymax, row, last_row, slope_x, slope_y, shear = 0.0
    cdef float64_t group_count, group_sum
    if n == 0:
        return 0.0
    with nogil:
        ymin = positions[order[0], 1]
        ymax = positions[order[n - 1], 1]
        # filled layers, bottom up: the rank of each body's layer among the filled ones
        n_rows = 0
        last_row = -1.0
        for b in range(n):
            i = order[b]
            row = floor((positions[i, 1] - ymin) / layer)
            if b == 0 or row != last_row:
                n_rows += 1
                last_row = row
            layer_of[i] = n_rows - 1
        for k in range(n_rows):
            nodes[k, 0] = 0.0
            nodes[k, 1] = 0.0
        for i in range(n):
            nodes[layer_of[i], 0] += 1.0
            nodes[layer_of[i], 1] += positions[i, 1]
        # a layer whose mean height lies within half a layer of its group's joins that group
        n_nodes = 0
        group_count = 0.0
        group_sum = 0.0
        for k in range(n_rows):
            if n_nodes == 0 or nodes[k, 1] / nodes[k, 0] - group_sum / group_count >= 0.5 * layer:
                n_nodes += 1
                group_count = 0.0
                group_sum = 0.0
            group_count = group_count + nodes[k, 0]
            group_sum = group_sum + nodes[k, 1]
            nodes[k, 2] = n_nodes - 1  # the group of layer k, read below before it is overwritten
        for i in range(n):
            layer_of[i] = <int64_t> nodes[layer_of[i], 2]
        # the groups' means, summed in body order; node 0 and n_nodes + 1 are the outer ends
        for k in range(n_nodes + 2):
            for b in range(4):
                nodes[k, b] = 0.0
        for i in range(n):
            k = layer_of[i] + 1
            nodes[k, 0] += 1.0
            nodes[k, 1] += positions[i, 1]
            nodes[k, 2] += velocities[i, 0]
            nodes[k, 3] += velocities[i, 1]
        for k in range(1, n_nodes + 1):
            nodes[k, 1] /= nodes[k, 0]
            nodes[k, 2] /= nodes[k, 0]
            nodes[k, 3] /= nodes[k, 0]
        if n_nodes == 1:
            _interpolated_speeds(positions, velocities, radii, order, nodes, 1, 1, speeds)
        else:
            for k in range(1, n_nodes):
                slope_x = (nodes[k + 1, 2] - nodes[k, 2]) / (nodes[k + 1, 1] - nodes[k, 1])
                slope_y = (nodes[k + 1, 3] - nodes[k, 3]) / (nodes[k + 1, 1] - nodes[k, 1])
                shear = max(shear, hypot(slope_x, slope_y))
            # the outer segments continue to the lowest and highest body
            k = n_nodes
            nodes[0, 1] = ymin
            nodes[k + 1, 1] = ymax
            for b in range(2, 4):
                nodes[0, b] = nodes[1, b] + (nodes[2, b] - nodes[1, b]) / (nodes[2, 1] - nodes[1, 1]) * (ymin - nodes[1, 1])
                nodes[k + 1, b] = (nodes[k, b]
                                   + (nodes[k, b] - nodes[k - 1, b]) / (nodes[k, 1] - nodes[k - 1, 1]) * (ymax - nodes[k, 1]))
            _interpolated_speeds(positions, velocities, radii, order, nodes, 0, n_nodes + 1, speeds)
    return shear


cdef void _interpolated_speeds(
    const float64_t[:, ::1] positions, const float64_t[:, ::1] velocities, const float64_t[::1] radii,
    const int64_t[::1] order, const float64_t[:, ::1] nodes, Py_ssize_t first, Py_ssize_t last,
    float64_t[::1] speeds,
) noexcept nogil:
    """Speeds relative to the field through nodes[first..last] (height, v_x, v_y in columns 1-3), interpolated
    as numpy.interp does: on the segment seg with nodes[seg] <= y < nodes[seg + 1], the last node's value at
    its height and above."""
    cdef Py_ssize_t b, i, seg = first
    cdef float64_t height, t, fx, fy
    for b in range(order.shape[0]):
        i = order[b]
        height = positions[i, 1]
        while seg < last and height >= nodes[seg + 1, 1]:
            seg += 1
        if seg == last:
            fx = nodes[seg, 2]
            fy = nodes[seg, 3]
        else:
            t = height - nodes[seg, 1]
            fx = (nodes[seg + 1, 2] - nodes[seg, 2]) / (nodes[seg + 1, 1] - nodes[seg, 1]) * t + nodes[seg, 2]
            fy = (nodes[seg + 1, 3] - nodes[seg, 3]) / (nodes[seg + 1, 1] - nodes[seg, 1]) * t + nodes[seg, 3]
        speeds[i] = hypot(velocities[i, 0] - fx, velocities[i, 1] - fy) + fabs(velocities[i, 2]) * radii[i]
