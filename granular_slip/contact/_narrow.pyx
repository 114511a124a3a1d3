# Narrow phase: polygon-polygon (separating axes + clipping of the incident edge
# against the reference face, one or two points) and polygon-wall contacts.
from libc.math cimport cos, sin, sqrt, INFINITY
from granular_slip._typedefs cimport float64_t, int64_t

cdef enum:
    # vertices per polygon are encoded in 6 bits of a contact key
    MAX_VERTICES = 64


def transform(
    const float64_t[:, ::1] local_vertices,  # IN (n_vertices, 2) [m]
    const float64_t[:, ::1] local_normals,   # IN (n_vertices, 2) outward unit normal of edge k -> k+1
    const int64_t[::1] offsets,              # IN (n_bodies + 1,)
    const float64_t[:, ::1] positions,       # IN (n_bodies, 2) [m]
    const float64_t[::1] angles,             # IN (n_bodies,) [rad]
    float64_t[:, ::1] world_vertices,        # OUT (n_vertices, 2) [m]
    float64_t[:, ::1] world_normals,         # OUT (n_vertices, 2)
):
    """Place every body's vertices and edge normals in the world frame."""
    cdef Py_ssize_t b, k
    cdef float64_t c, s, x, y
    with nogil:
        for b in range(positions.shape[0]):
            c = cos(angles[b])
            s = sin(angles[b])
            for k in range(offsets[b], offsets[b + 1]):
                x = local_vertices[k, 0]
                y = local_vertices[k, 1]
                world_vertices[k, 0] = positions[b, 0] + c * x - s * y
                world_vertices[k, 1] = positions[b, 1] + s * x + c * y
                x = local_normals[k, 0]
                y = local_normals[k, 1]
                world_normals[k, 0] = c * x - s * y
                world_normals[k, 1] = s * x + c * y


cdef inline float64_t _edge_separation(
    const float64_t[:, ::1] vertices, const float64_t[:, ::1] normals, Py_ssize_t e,
    Py_ssize_t b0, Py_ssize_t b1, float64_t shift_a, float64_t shift_b,
) noexcept nogil:
    """Smallest signed distance of B's vertices to the line of A's edge e."""
    cdef Py_ssize_t k
    cdef float64_t sep = INFINITY, d
    cdef float64_t nx = normals[e, 0], ny = normals[e, 1]
    cdef float64_t px = vertices[e, 0] + shift_a, py = vertices[e, 1]
    for k in range(b0, b1):
        d = (vertices[k, 0] + shift_b - px) * nx + (vertices[k, 1] - py) * ny
        if d < sep:
            sep = d
    return sep


cdef inline float64_t _max_separation(
    const float64_t[:, ::1] vertices, const float64_t[:, ::1] normals,
    Py_ssize_t a0, Py_ssize_t a1, Py_ssize_t b0, Py_ssize_t b1,
    float64_t shift_a, float64_t shift_b, float64_t centre_x, float64_t centre_y,
    float64_t stop_above, Py_ssize_t* best_edge,
) noexcept nogil:
    """Largest over the edges of polygon A of the smallest signed distance of B's
    vertices to that edge's line (the first such edge of A on a tie).
    Returns early once it exceeds ``stop_above``.

    B's centre (centre_x, centre_y), already shifted, is a convex combination of its
    vertices, so its distance to an edge's line bounds that edge's separation from
    above: the edge of largest bound is measured first, and an edge whose bound is
    below the best separation so far is not measured at all.
    """
    cdef Py_ssize_t e, first = a0
    cdef float64_t best, sep, top = -INFINITY
    cdef float64_t bound[MAX_VERTICES]
    for e in range(a0, a1):
        bound[e - a0] = ((centre_x - vertices[e, 0] - shift_a) * normals[e, 0]
                         + (centre_y - vertices[e, 1]) * normals[e, 1])
        if bound[e - a0] > top:
            top = bound[e - a0]
            first = e
    best = _edge_separation(vertices, normals, first, b0, b1, shift_a, shift_b)
    best_edge[0] = first
    if best > stop_above:
        return best
    for e in range(a0, a1):
        if e == first or bound[e - a0] < best:
            continue
        sep = _edge_separation(vertices, normals, e, b0, b1, shift_a, shift_b)
        if sep > best or (sep == best and e < best_edge[0]):
            best = sep
            best_edge[0] = e
            if best > stop_above:
                return best
    return best


cdef inline void _vertex_mean(const float64_t[:, ::1] vertices, Py_ssize_t b0, Py_ssize_t b1,
                              float64_t* mean) noexcept nogil:
    cdef Py_ssize_t k
    mean[0] = 0.0
    mean[1] = 0.0
    for k in range(b0, b1):
        mean[0] += vertices[k, 0]
        mean[1] += vertices[k, 1]
    mean[0] /= b1 - b0
    mean[1] /= b1 - b0


def pair_separation(
    const float64_t[:, ::1] world_vertices,  # IN (n_vertices, 2)
    const float64_t[:, ::1] world_normals,   # IN (n_vertices, 2)
    const int64_t[::1] offsets,              # IN (n_bodies + 1,)
    Py_ssize_t i, Py_ssize_t j, float64_t shift,
):
    """Signed separation of bodies i and j (j shifted by ``shift`` along x):
    > 0 the gap along the best separating axis, < 0 minus the penetration depth
    (the minimum translation distance, exact for convex polygons)."""
    cdef Py_ssize_t ea, eb
    cdef float64_t sa, sb
    cdef float64_t mean_i[2]
    cdef float64_t mean_j[2]
    _vertex_mean(world_vertices, offsets[i], offsets[i + 1], mean_i)
    _vertex_mean(world_vertices, offsets[j], offsets[j + 1], mean_j)
    sa = _max_separation(world_vertices, world_normals, offsets[i], offsets[i + 1],
                         offsets[j], offsets[j + 1], 0.0, shift, mean_j[0] + shift, mean_j[1], INFINITY, &ea)
    sb = _max_separation(world_vertices, world_normals, offsets[j], offsets[j + 1],
                         offsets[i], offsets[i + 1], shift, 0.0, mean_i[0], mean_i[1], INFINITY, &eb)
    return max(sa, sb)


def polygon_contacts(
    const float64_t[:, ::1] world_vertices,  # IN (n_vertices, 2) [m]
    const float64_t[:, ::1] world_normals,   # IN (n_vertices, 2)
    const int64_t[::1] offsets,              # IN (n_bodies + 1,)
    const float64_t[:, ::1] positions,       # IN (n_bodies, 2) centres, each inside its polygon [m]
    const int64_t[:, ::1] pairs,             # IN (n_pairs, 2)
    const float64_t[::1] shifts,             # IN (n_pairs,) x shift of body j [m]
    Py_ssize_t n_pairs,
    const float64_t[::1] alerts,             # IN (n_pairs,) keep points with gap <= the pair's alert [m]
    float64_t flip_tolerance,                # IN prefer body i's face unless j's is better by this [m]
    float64_t merge_distance,                # IN clipped ends closer than this make one point [m]
    bint vertex_gaps,                        # IN a clipped end's gap is its incident vertex's
    int64_t[:, ::1] bodies,                  # OUT (capacity, 2)
    int64_t[::1] keys,                       # OUT (capacity,) identity of the contact point
    float64_t[:, ::1] points,                # OUT (capacity, 2) [m]
    float64_t[:, ::1] normals,               # OUT (capacity, 2) from body 0 to body 1
    float64_t[::1] gaps,                     # OUT (capacity,) [m]
    float64_t[:, :, ::1] arms,               # OUT (capacity, 2, 2) [m]
):
    """Contact points of every candidate pair; returns their number.

    The reference face is the face of largest separation (body i's unless body
    j's is larger by ``flip_tolerance``); the incident edge of the other body is
    the one most opposed to it, clipped to the reference face's extent. Each
    clipped end within the pair's ``alert`` of the face is a contact point placed midway
    between the end and the face: two points for face-to-face contacts, one for
    vertex-to-face. When no clipped end is within ``alert`` (the incident edge
    lies beyond an end of the face: vertex near vertex), the incident edge's end
    deepest below the face is the one point, so every pair separated by at most
    ``alert`` has a point. With ``vertex_gaps`` (LMGC90's shadow overlap), the
    gap of each clipped end, by which it is kept and constrained, is that of the
    incident vertex it was clipped from (and the point lies half that gap from the
    clipped end toward the face): an incident edge reaching past the face's end
    keeps its vertex's gap instead of the clipped point's.
    ``capacity`` must be at least 2 n_pairs.
    """
    cdef Py_ssize_t p, i, j, ref, inc, r0, r1, i0, i1, e_ref, e_a, e_b, e_inc, k, e, count = 0
    cdef Py_ssize_t n_body = positions.shape[0]
    cdef float64_t shift, s_a, s_b, shift_ref, shift_inc, nx, ny, tx, ty, length
    cdef float64_t ax, ay, bx, by, ta, tb, qx, qy, sep, d, dmin, sign_n
    cdef float64_t deep_x, deep_y, alert
    cdef float64_t cx[2]
    cdef float64_t cy[2]
    cdef float64_t vx[2]
    cdef float64_t vy[2]
    cdef float64_t seps[2]
    cdef Py_ssize_t deep, n_ends
    cdef bint beside
    cdef int64_t slot, feature
    with nogil:
        for p in range(n_pairs):
            i = pairs[p, 0]
            j = pairs[p, 1]
            shift = shifts[p]
            alert = alerts[p]
            s_a = _max_separation(world_vertices, world_normals, offsets[i], offsets[i + 1],
                                  offsets[j], offsets[j + 1], 0.0, shift,
                                  positions[j, 0] + shift, positions[j, 1], alert, &e_a)
            if s_a > alert:
                continue
            s_b = _max_separation(world_vertices, world_normals, offsets[j], offsets[j + 1],
                                  offsets[i], offsets[i + 1], shift, 0.0,
                                  positions[i, 0], positions[i, 1], alert, &e_b)
            if s_b > alert:
                continue
            if s_b > s_a + flip_tolerance:
                ref = j
                inc = i
                e_ref = e_b
                shift_ref = shift
                shift_inc = 0.0
                sign_n = -1.0
            else:
                ref = i
                inc = j
                e_ref = e_a
                shift_ref = 0.0
                shift_inc = shift
                sign_n = 1.0
            r0 = offsets[ref]
            r1 = offsets[ref + 1]
            i0 = offsets[inc]
            i1 = offsets[inc + 1]
            nx = world_normals[e_ref, 0]
            ny = world_normals[e_ref, 1]
            # reference face from vertex e_ref to its successor, tangent (-ny, nx)
            ax = world_vertices[e_ref, 0] + shift_ref
            ay = world_vertices[e_ref, 1]
            k = e_ref + 1 if e_ref + 1 < r1 else r0
            tx = -ny
            ty = nx
            length = (world_vertices[k, 0] + shift_ref - ax) * tx + (world_vertices[k, 1] - ay) * ty
            # incident edge: the most anti-parallel edge of the other body
            dmin = INFINITY
            e_inc = i0
            for e in range(i0, i1):
                d = world_normals[e, 0] * nx + world_normals[e, 1] * ny
                if d < dmin:
                    dmin = d
                    e_inc = e
            k = e_inc + 1 if e_inc + 1 < i1 else i0
            cx[0] = world_vertices[e_inc, 0] + shift_inc
            cy[0] = world_vertices[e_inc, 1]
            cx[1] = world_vertices[k, 0] + shift_inc
            cy[1] = world_vertices[k, 1]
            for slot in range(2):
                vx[slot] = cx[slot]
                vy[slot] = cy[slot]
            # its end deepest below the reference face: the one point kept when no
            # clipped end is within alert (the incident edge lies beside the face,
            # beyond one of its ends, and the bodies meet vertex to vertex)
            deep = 0
            if (cx[1] - ax) * nx + (cy[1] - ay) * ny < (cx[0] - ax) * nx + (cy[0] - ay) * ny:
                deep = 1
            deep_x = cx[deep]
            deep_y = cy[deep]
            # clip the incident segment to 0 <= t <= length along the reference face
            ta = (cx[0] - ax) * tx + (cy[0] - ay) * ty
            tb = (cx[1] - ax) * tx + (cy[1] - ay) * ty
            beside = (ta < 0 and tb < 0) or (ta > length and tb > length)
            bx = cx[1] - cx[0]
            by = cy[1] - cy[0]
            if ta != tb and not beside:
                if ta < 0:
                    cx[0] = cx[0] + bx * (0 - ta) / (tb - ta)
                    cy[0] = cy[0] + by * (0 - ta) / (tb - ta)
                elif ta > length:
                    cx[0] = cx[0] + bx * (length - ta) / (tb - ta)
                    cy[0] = cy[0] + by * (length - ta) / (tb - ta)
                if tb < 0:
                    cx[1] = cx[1] - bx * (tb - 0) / (tb - ta)
                    cy[1] = cy[1] - by * (tb - 0) / (tb - ta)
                elif tb > length:
                    cx[1] = cx[1] - bx * (tb - length) / (tb - ta)
                    cy[1] = cy[1] - by * (tb - length) / (tb - ta)
            for slot in range(2):
                if vertex_gaps:
                    seps[slot] = (vx[slot] - ax) * nx + (vy[slot] - ay) * ny
                else:
                    seps[slot] = (cx[slot] - ax) * nx + (cy[slot] - ay) * ny
            n_ends = 2
            if beside or (seps[0] > alert and seps[1] > alert):
                cx[0] = deep_x
                cy[0] = deep_y
                seps[0] = (deep_x - ax) * nx + (deep_y - ay) * ny
                n_ends = 1
            elif ((cx[1] - cx[0]) * (cx[1] - cx[0]) + (cy[1] - cy[0]) * (cy[1] - cy[0])
                  < merge_distance * merge_distance):
                # two ends almost on top of each other (the incident edge clipped to a
                # sliver): one point, the deeper, instead of a nearly singular pair
                if seps[1] < seps[0]:
                    cx[0] = cx[1]
                    cy[0] = cy[1]
                    seps[0] = seps[1]
                n_ends = 1
            for slot in range(n_ends):
                sep = seps[slot]
                if sep > alert:
                    continue
                qx = cx[slot] - 0.5 * sep * nx
                qy = cy[slot] - 0.5 * sep * ny
                bodies[count, 0] = i
                bodies[count, 1] = j
                feature = ((ref == j) * MAX_VERTICES + (e_ref - r0)) * 2 + slot
                keys[count] = (i * n_body + j) * (2 * MAX_VERTICES * 2) + feature
                points[count, 0] = qx
                points[count, 1] = qy
                normals[count, 0] = sign_n * nx
                normals[count, 1] = sign_n * ny
                gaps[count] = sep
                arms[count, 0, 0] = qx - positions[i, 0]
                arms[count, 0, 1] = qy - positions[i, 1]
                arms[count, 1, 0] = qx - positions[j, 0] - shift
                arms[count, 1, 1] = qy - positions[j, 1]
                count += 1
    return count


def wall_contacts(
    const float64_t[:, ::1] world_vertices,  # IN (n_vertices, 2) [m]
    const int64_t[::1] offsets,              # IN (n_bodies + 1,)
    const float64_t[:, ::1] positions,       # IN (n_bodies, 2) [m]
    const float64_t[::1] radii,              # IN (n_bodies,) bounding radii [m]
    const float64_t[:, ::1] wall_points,     # IN (n_walls, 2) [m]
    const float64_t[:, ::1] wall_normals,    # IN (n_walls, 2) unit, into the grains
    const float64_t[:, ::1] alerts,          # IN (n_walls, n_bodies) alert of each body at each wall [m]
    bint two_lowest,                         # IN LMGC90's polygon-line rule instead of every vertex
    Py_ssize_t start,                        # IN first free row of the outputs
    int64_t[:, ::1] bodies,                  # OUT (capacity, 2), wall side -1 - wall
    int64_t[::1] keys,                       # OUT (capacity,)
    float64_t[:, ::1] points,                # OUT (capacity, 2) [m]
    float64_t[:, ::1] normals,               # OUT (capacity, 2)
    float64_t[::1] gaps,                     # OUT (capacity,) [m]
    float64_t[:, :, ::1] arms,               # OUT (capacity, 2, 2) [m]
):
    """Contact points of polygons within their alert of wall lines.

    By default one point per vertex within the body's alert, midway between the
    vertex and the line. With ``two_lowest`` (LMGC90's polygon-line contact,
    ``mod_PLJCx``) only vertices on the wall's side of the body's centre count,
    the two lowest of them within the alert are kept, and the point is the vertex.
    Returns the row after the last one written; the caller provides
    ``capacity >= start + n_walls * n_vertices``.
    """
    cdef Py_ssize_t w, b, k, count = start
    cdef Py_ssize_t n_body = positions.shape[0]
    cdef Py_ssize_t lowest[2]
    cdef float64_t nx, ny, px, py, d, qx, qy, below, shift
    cdef float64_t lowest_gap[2]
    with nogil:
        for w in range(wall_points.shape[0]):
            nx = wall_normals[w, 0]
            ny = wall_normals[w, 1]
            px = wall_points[w, 0]
            py = wall_points[w, 1]
            for b in range(n_body):
                if (positions[b, 0] - px) * nx + (positions[b, 1] - py) * ny - radii[b] > alerts[w, b]:
                    continue
                if two_lowest:
                    lowest[0] = -1
                    lowest[1] = -1
                    lowest_gap[0] = INFINITY
                    lowest_gap[1] = INFINITY
                    for k in range(offsets[b], offsets[b + 1]):
                        below = (world_vertices[k, 0] - positions[b, 0]) * nx \
                            + (world_vertices[k, 1] - positions[b, 1]) * ny
                        d = (world_vertices[k, 0] - px) * nx + (world_vertices[k, 1] - py) * ny
                        if below >= 0.0 or d > alerts[w, b]:
                            continue
                        if d < lowest_gap[0]:
                            lowest[1] = lowest[0]
                            lowest_gap[1] = lowest_gap[0]
                            lowest[0] = k
                            lowest_gap[0] = d
                        elif d < lowest_gap[1]:
                            lowest[1] = k
                            lowest_gap[1] = d
                for k in range(offsets[b], offsets[b + 1]):
                    d = (world_vertices[k, 0] - px) * nx + (world_vertices[k, 1] - py) * ny
                    if two_lowest:
                        if k != lowest[0] and k != lowest[1]:
                            continue
                        shift = 0.0
                    else:
                        if d > alerts[w, b]:
                            continue
                        shift = 0.5 * d
                    qx = world_vertices[k, 0] - shift * nx
                    qy = world_vertices[k, 1] - shift * ny
                    bodies[count, 0] = -1 - w
                    bodies[count, 1] = b
                    keys[count] = -1 - ((w * n_body + b) * MAX_VERTICES + (k - offsets[b]))
                    points[count, 0] = qx
                    points[count, 1] = qy
                    normals[count, 0] = nx
                    normals[count, 1] = ny
                    gaps[count] = d
                    arms[count, 0, 0] = 0.0
                    arms[count, 0, 1] = 0.0
                    arms[count, 1, 0] = qx - positions[b, 0]
                    arms[count, 1, 1] = qy - positions[b, 1]
                    count += 1
    return count
