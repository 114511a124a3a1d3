# Nonlinear Gauss-Seidel on the exact 2D Signorini-Coulomb law, incremental
# velocity form: body velocities always include every current impulse.
from cython.parallel cimport parallel, threadid
from openmp cimport omp_get_num_threads
from libc.math cimport fabs, sqrt
import numpy as np

from granular_slip._typedefs cimport float64_t, int64_t

cdef extern from *:
    """
    /* an orphaned barrier: binds to the parallel region of its caller */
    static inline void _nlgs_barrier(void) {
    #ifdef _OPENMP
    #pragma omp barrier
    #endif
    }
    """
    void _nlgs_barrier() noexcept nogil

# columns of one packed contact row (one cache line pair per contact)
cdef enum:
    NX = 0
    NY = 1
    AI = 2      # arm_i x n
    BI = 3      # arm_i x t
    AJ = 4
    BJ = 5
    WNN = 6     # local Delassus operator
    WNT = 7
    WTT = 8
    CN = 9      # offset of the normal velocity in the Signorini condition [m/s]
    MU = 10
    ACTIVE = 11
    RN = 12     # impulses [N s / m]
    RT = 13
    SKIP_UNTIL = 14   # sweep before which a zero-impulse contact is not visited
    SKIP_COUNT = 15   # consecutive visits that left it at zero
    N_COLUMNS = 16

ROW_WIDTH = N_COLUMNS
COLUMN_RN = RN
COLUMN_RT = RT
COLUMN_CN = CN
COLUMN_ACTIVE = ACTIVE


def prepare(
    const int64_t[:, ::1] bodies,          # IN (n_contacts, 2), walls as -1 - w
    const float64_t[:, ::1] normals,       # IN (n_contacts, 2)
    const float64_t[:, :, ::1] arms,       # IN (n_contacts, 2, 2) [m]
    const float64_t[::1] gaps,             # IN (n_contacts,) [m]
    const float64_t[::1] friction,         # IN (n_contacts,)
    const float64_t[::1] restitution,      # IN (n_contacts,)
    const float64_t[:, ::1] velocities,    # IN (n_bodies + 1, 3) at the start of the step
    const float64_t[:, ::1] inverse_mass,  # IN (n_bodies + 1, 2): 1/m, 1/I; last row static
    float64_t dt, float64_t theta,
    float64_t[:, ::1] rows,                # OUT (n_contacts, N_COLUMNS); RN, RT untouched
    int64_t[:, ::1] pair,                  # OUT (n_contacts, 2) rows of velocities
):
    """Local frames, Delassus blocks and Signorini offsets of every contact.

    With ``g_pred = gap + (1 - theta) dt u_n^-`` the predicted gap:

    * e = 0: ``u_n^+ + max(g_pred, 0) / dt >= 0``. A closing contact reaches
      the surface in two steps without interpenetration for any theta: the
      first leaves the gap (1 - theta) g_pred, which makes the next g_pred
      exactly zero, so that step ends at rest on the surface. (Dividing by
      theta dt instead would reach the surface in one step but still moving,
      and the next step would sink by (1 - theta) dt |u_n|.)
    * e > 0: a contact with g_pred > 0 is inactive; an active one obeys
      Newton's law ``u_n^+ + e u_n^- >= 0``.
    """
    cdef Py_ssize_t k, i, j, static = velocities.shape[0] - 1
    cdef float64_t nx, ny, ai, bi, aj, bj, mi, ii, mj, ij, un, gp
    with nogil:
        for k in range(bodies.shape[0]):
            i = bodies[k, 0]
            if i < 0:
                i = static
            j = bodies[k, 1]
            pair[k, 0] = i
            pair[k, 1] = j
            nx = normals[k, 0]
            ny = normals[k, 1]
            ai = arms[k, 0, 0] * ny - arms[k, 0, 1] * nx
            bi = arms[k, 0, 0] * nx + arms[k, 0, 1] * ny
            aj = arms[k, 1, 0] * ny - arms[k, 1, 1] * nx
            bj = arms[k, 1, 0] * nx + arms[k, 1, 1] * ny
            mi = inverse_mass[i, 0]
            ii = inverse_mass[i, 1]
            mj = inverse_mass[j, 0]
            ij = inverse_mass[j, 1]
            rows[k, NX] = nx
            rows[k, NY] = ny
            rows[k, AI] = ai
            rows[k, BI] = bi
            rows[k, AJ] = aj
            rows[k, BJ] = bj
            rows[k, WNN] = mi + mj + ai * ai * ii + aj * aj * ij
            rows[k, WNT] = ai * bi * ii + aj * bj * ij
            rows[k, WTT] = mi + mj + bi * bi * ii + bj * bj * ij
            rows[k, MU] = friction[k]
            rows[k, SKIP_UNTIL] = 0.0
            rows[k, SKIP_COUNT] = 0.0
            un = (nx * (velocities[j, 0] - velocities[i, 0]) + ny * (velocities[j, 1] - velocities[i, 1])
                  + aj * velocities[j, 2] - ai * velocities[i, 2])
            gp = gaps[k] + (1.0 - theta) * dt * un
            rows[k, ACTIVE] = 1.0
            if restitution[k] == 0.0:
                rows[k, CN] = gp / dt if gp > 0.0 else 0.0
            elif gp > 0.0:
                rows[k, CN] = 0.0
                rows[k, ACTIVE] = 0.0
            else:
                rows[k, CN] = restitution[k] * un


cdef inline void _coulomb(
    float64_t wnn, float64_t wnt, float64_t wtt, float64_t fn, float64_t ft, float64_t mu,
    float64_t* rn, float64_t* rt,
) noexcept nogil:
    """Exact solution of u = W r + f, 0 <= r_n _|_ u_n >= 0, Coulomb in (r_t, u_t)."""
    cdef float64_t det, sn, st, s, ut, den
    cdef int attempt
    if fn >= 0.0:
        rn[0] = 0.0
        rt[0] = 0.0
        return
    det = wnn * wtt - wnt * wnt
    sn = (-wtt * fn + wnt * ft) / det
    st = (wnt * fn - wnn * ft) / det
    if sn > 0.0 and fabs(st) <= mu * sn:
        rn[0] = sn
        rt[0] = st
        return
    # sliding: r_t = s mu r_n with s = -sign(u_t), first the sign the stick trial points to
    s = 1.0 if st >= 0.0 else -1.0
    for attempt in range(2):
        den = wnn + s * mu * wnt
        if den > 0.0:
            sn = -fn / den
            ut = ft + wnt * sn + wtt * s * mu * sn
            if s * ut <= 0.0:
                rn[0] = sn
                rt[0] = s * mu * sn
                return
        s = -s
    # no consistent sliding branch (possible only when mu |W_nt| is large):
    # keep the normal-only solution, frictionless
    rn[0] = -fn / wnn
    rt[0] = 0.0


def local_solve(float64_t wnn, float64_t wnt, float64_t wtt, float64_t fn, float64_t ft, float64_t mu):
    """Python entry to the local Signorini-Coulomb solver: returns (r_n, r_t)."""
    cdef float64_t rn, rt
    _coulomb(wnn, wnt, wtt, fn, ft, mu, &rn, &rt)
    return rn, rt


cdef inline void _apply(
    float64_t[:, ::1] rows, Py_ssize_t k, Py_ssize_t i, Py_ssize_t j,
    float64_t[:, ::1] v, const float64_t[:, ::1] inverse_mass, float64_t dn, float64_t dt,
) noexcept nogil:
    cdef float64_t nx = rows[k, NX], ny = rows[k, NY]
    cdef float64_t px = dn * nx - dt * ny, py = dn * ny + dt * nx
    cdef float64_t mi = inverse_mass[i, 0], mj = inverse_mass[j, 0]
    v[j, 0] += px * mj
    v[j, 1] += py * mj
    v[j, 2] += (rows[k, AJ] * dn + rows[k, BJ] * dt) * inverse_mass[j, 1]
    if mi != 0.0:
        # the static wall body (side i, zero inverse mass) is never written: two threads
        # sweeping wall contacts at once share no written row
        v[i, 0] -= px * mi
        v[i, 1] -= py * mi
        v[i, 2] -= (rows[k, AI] * dn + rows[k, BI] * dt) * inverse_mass[i, 1]


def apply_impulses(
    float64_t[:, ::1] rows,                # IN (n_contacts, N_COLUMNS)
    const int64_t[:, ::1] pair,            # IN (n_contacts, 2)
    float64_t[:, ::1] velocities,          # INOUT (n_bodies + 1, 3)
    const float64_t[:, ::1] inverse_mass,  # IN (n_bodies + 1, 2)
):
    """Add M^-1 H r of the impulses stored in ``rows`` to ``velocities``; inactive
    contacts (skipped by the sweeps) have their impulses reset to zero first."""
    cdef Py_ssize_t k
    with nogil:
        for k in range(rows.shape[0]):
            if rows[k, ACTIVE] == 0.0:
                rows[k, RN] = 0.0
                rows[k, RT] = 0.0
            elif rows[k, RN] != 0.0 or rows[k, RT] != 0.0:
                _apply(rows, k, pair[k, 0], pair[k, 1], velocities, inverse_mass, rows[k, RN], rows[k, RT])


CRITERION_QUAD = 0
CRITERION_MAXM = 1
CRITERION_QM16 = 2
# LMGC90's 'QM/16': the maxima may reach this multiple of the tolerance
cdef float64_t _QM16_MAX_FACTOR = 16.666
QM16_MAX_FACTOR = _QM16_MAX_FACTOR


cdef struct SweepSums:
    # convergence sums of one sweep (see ``solve``)
    float64_t dvdv
    float64_t dvdvrr
    float64_t max_dvdv
    float64_t max_dvdvrr
    float64_t wrwr
    float64_t wrr
    float64_t n_active


cdef Py_ssize_t _sweep(
    float64_t[:, ::1] rows, const int64_t[:, ::1] pair, float64_t[:, ::1] velocities,
    const float64_t[:, ::1] inverse_mass, const int64_t[::1] order, Py_ssize_t start, Py_ssize_t stop,
    bint reverse, bint full, bint skip_zero, bint checking, float64_t relaxation, Py_ssize_t sweep,
    SweepSums* sums,
) noexcept nogil:
    """One Gauss-Seidel sweep over ``order[start:stop]`` (backwards if ``reverse``); returns the
    contact updates done, fills ``sums`` when checking (accumulated locally: a thread writes
    its caller's memory once)."""
    cdef Py_ssize_t s, k, i, j, updates = 0
    cdef float64_t nx, ny, dvx, dvy, un, ut, rn0, rt0, rn, rt, fn, ft, wnn, wnt, wtt, mu
    cdef float64_t dn, dt, dvn, dvt, ren, ret, wrn, wrt, dvdv, rr
    cdef SweepSums local
    local.dvdv = 0.0
    local.dvdvrr = 0.0
    local.max_dvdv = 0.0
    local.max_dvdvrr = 0.0
    local.wrwr = 0.0
    local.wrr = 0.0
    local.n_active = 0.0
    for s in range(start, stop):
        k = order[start + stop - 1 - s] if reverse else order[s]
        if rows[k, ACTIVE] == 0.0:
            continue
        if not full and rows[k, SKIP_UNTIL] > sweep:
            continue
        updates += 1
        i = pair[k, 0]
        j = pair[k, 1]
        nx = rows[k, NX]
        ny = rows[k, NY]
        dvx = velocities[j, 0] - velocities[i, 0]
        dvy = velocities[j, 1] - velocities[i, 1]
        un = (nx * dvx + ny * dvy + rows[k, AJ] * velocities[j, 2]
              - rows[k, AI] * velocities[i, 2] + rows[k, CN])
        ut = (-ny * dvx + nx * dvy + rows[k, BJ] * velocities[j, 2]
              - rows[k, BI] * velocities[i, 2])
        wnn = rows[k, WNN]
        wnt = rows[k, WNT]
        wtt = rows[k, WTT]
        rn0 = rows[k, RN]
        rt0 = rows[k, RT]
        fn = un - wnn * rn0 - wnt * rt0
        ft = ut - wnt * rn0 - wtt * rt0
        mu = rows[k, MU]
        _coulomb(wnn, wnt, wtt, fn, ft, mu, &rn, &rt)
        if relaxation != 1.0:
            # relaxed step, projected back on the Coulomb cone
            rn = relaxation * rn + (1.0 - relaxation) * rn0
            rt = relaxation * rt + (1.0 - relaxation) * rt0
            if rn < 0.0:
                rn = 0.0
            if rt > mu * rn:
                rt = mu * rn
            elif rt < -mu * rn:
                rt = -mu * rn
        dn = rn - rn0
        dt = rt - rt0
        if dn != 0.0 or dt != 0.0:
            rows[k, RN] = rn
            rows[k, RT] = rt
            _apply(rows, k, i, j, velocities, inverse_mass, dn, dt)
        if skip_zero:
            if rn == 0.0 and rt == 0.0:
                rows[k, SKIP_COUNT] += 1.0
                rows[k, SKIP_UNTIL] = sweep + 1 + rows[k, SKIP_COUNT]
            else:
                rows[k, SKIP_COUNT] = 0.0
        if not checking:
            continue
        # convergence sums
        ren = 0.5 * (rn + rn0)
        ret = 0.5 * (rt + rt0)
        if ren == 0.0 and ret == 0.0:
            continue
        local.n_active += 1.0
        dvn = wnn * dn + wnt * dt
        dvt = wnt * dn + wtt * dt
        dvdv = dvn * dvn + dvt * dvt
        rr = ren * ren + ret * ret
        local.dvdv += dvdv
        local.dvdvrr += dvdv * rr
        if dvdv > local.max_dvdv:
            local.max_dvdv = dvdv
        if dvdv * rr > local.max_dvdvrr:
            local.max_dvdvrr = dvdv * rr
        # |W r|^2 and r.W r averaged over the impulses before and after
        wrn = wnn * rn0 + wnt * rt0
        wrt = wnt * rn0 + wtt * rt0
        local.wrwr += 0.5 * (wrn * wrn + wrt * wrt)
        local.wrr += 0.5 * (wrn * rn0 + wrt * rt0)
        wrn = wnn * rn + wnt * rt
        wrt = wnt * rn + wtt * rt
        local.wrwr += 0.5 * (wrn * wrn + wrt * wrt)
        local.wrr += 0.5 * (wrn * rn + wrt * rt)
    sums[0] = local
    return updates


cdef void _combine(SweepSums* parts, Py_ssize_t n, SweepSums* sums) noexcept nogil:
    """The sums of a sweep from those of its ``n`` segments, added in segment order."""
    cdef Py_ssize_t q
    sums[0] = parts[0]
    for q in range(1, n):
        sums.dvdv += parts[q].dvdv
        sums.dvdvrr += parts[q].dvdvrr
        sums.wrwr += parts[q].wrwr
        sums.wrr += parts[q].wrr
        sums.n_active += parts[q].n_active
        if parts[q].max_dvdv > sums.max_dvdv:
            sums.max_dvdv = parts[q].max_dvdv
        if parts[q].max_dvdvrr > sums.max_dvdvrr:
            sums.max_dvdvrr = parts[q].max_dvdvrr


# relative Tikhonov weight of Anderson's least-squares problem
cdef float64_t _ANDERSON_REGULARIZATION = 1e-10
# largest extrapolation |dG gamma| taken, in units of the last sweeps' change |f|
cdef float64_t _ANDERSON_MAX_JUMP = 1000.0


cdef class Anderson:
    """Anderson extrapolation of the impulses between Gauss-Seidel sweeps.

    With x_k the impulses a sweep starts from and g_k = GS(x_k) those it ends
    with, f_k = g_k - x_k, the next sweep starts from

        x_{k+1} = g_k - sum_c gamma_c (g_{c+1} - g_c),
        gamma = argmin |f_k - sum_c gamma_c (f_{c+1} - f_c)|,

    over the last ``memory`` differences, projected back on the Coulomb cones;
    with ``period`` p > 1, GS is p sweeps (the extrapolation comes every p-th sweep).
    Safeguards: when |f_k| exceeds |f_{k-1}|, or the extrapolation would move
    the impulses by more than ``_ANDERSON_MAX_JUMP`` |f_k|, the differences are
    dropped and the next sweep starts from g_k (restarted Anderson). The active
    set of the Coulomb law changes under the extrapolation and can stall it
    otherwise; and a drift the differences cannot see (two points of a resting
    face trading tangential impulse in the null space of the contact operator,
    at a constant rate per sweep until one reaches its cone) makes gamma and the
    jump huge, undoing the drift at every extrapolation.
    The body velocities are affine in the impulses, so they are mixed with the
    same weights and corrected for the projection: they keep including every
    impulse exactly.

    The passes over the impulses and velocities run in ``splits`` fixed halves
    (1 or 2, set by ``begin``), on the threads of the solve's parallel region:
    the sums add the halves' in order, so any number of threads gives the same
    arithmetic.

    Parameters
    ----------
    memory : int
        Differences kept, >= 1.
    n_contacts, n_velocity_rows : int
        Rows of the contact table and of the velocity array.
    period : int
        Sweeps between extrapolations, >= 1.
    """

    cdef readonly Py_ssize_t period
    cdef Py_ssize_t memory, count, head, col, n, nv, splits
    cdef bint started
    cdef int restarting
    cdef float64_t f_norm2, f_norm2_last
    cdef float64_t[::1] x, f_last, g_last, gamma, rhs
    cdef float64_t[:, ::1] v_last, d_f, d_g, gram, factor, partial
    cdef float64_t[:, :, ::1] d_v

    def __init__(self, Py_ssize_t memory, Py_ssize_t n_contacts, Py_ssize_t n_velocity_rows,
                 Py_ssize_t period=1):
        self.memory = memory
        self.period = period
        self.n = 2 * n_contacts
        self.nv = n_velocity_rows
        self.x = np.empty(self.n)
        self.f_last = np.empty(self.n)
        self.g_last = np.empty(self.n)
        self.v_last = np.empty((self.nv, 3))
        self.d_f = np.empty((memory, self.n))
        self.d_g = np.empty((memory, self.n))
        self.d_v = np.empty((memory, self.nv, 3))
        self.gram = np.zeros((memory, memory))
        self.factor = np.zeros((memory, memory))
        self.gamma = np.zeros(memory)
        self.rhs = np.zeros(memory)
        self.partial = np.zeros((2, 2 * memory + 1))

    cdef void begin(self, const float64_t[:, ::1] rows, Py_ssize_t splits) noexcept nogil:
        """Record the impulses the first sweep starts from; the passes run in ``splits`` halves."""
        cdef Py_ssize_t k
        for k in range(rows.shape[0]):
            self.x[2 * k] = rows[k, RN]
            self.x[2 * k + 1] = rows[k, RT]
        self.splits = splits
        self.count = 0
        self.head = 0
        self.started = False
        self.f_norm2_last = 0.0

    cdef inline bint _mine(self, Py_ssize_t half, Py_ssize_t tid, Py_ssize_t n_threads) noexcept nogil:
        """Whether this thread does the given half of a pass."""
        return half < self.splits and (n_threads == 1 or half == tid)

    cdef void _restart(self, Py_ssize_t tid, Py_ssize_t n_threads) noexcept nogil:
        """Drop the differences; the next sweep starts from the last one's result g_k."""
        cdef Py_ssize_t a, t
        for t in range(2):
            if self._mine(t, tid, n_threads):
                for a in range(t * self.n // self.splits, (t + 1) * self.n // self.splits):
                    self.x[a] = self.g_last[a]
        if tid == 0:
            self.started = True
            self.count = 0
            self.head = 0

    cdef bint _solve_gamma(self) noexcept nogil:
        """gamma of the regularized normal equations by Cholesky; False if not positive."""
        cdef Py_ssize_t a, b, c, h = self.count
        cdef float64_t total, trace = 0.0
        for a in range(h):
            trace += self.gram[a, a]
        if trace <= 0.0:
            return False
        for a in range(h):
            for b in range(a + 1):
                total = self.gram[a, b]
                if a == b:
                    total += _ANDERSON_REGULARIZATION * trace
                for c in range(b):
                    total -= self.factor[a, c] * self.factor[b, c]
                if a == b:
                    if total <= 0.0:
                        return False
                    self.factor[a, a] = sqrt(total)
                else:
                    self.factor[a, b] = total / self.factor[b, b]
        for a in range(h):
            total = self.rhs[a]
            for c in range(a):
                total -= self.factor[a, c] * self.gamma[c]
            self.gamma[a] = total / self.factor[a, a]
        for a in range(h - 1, -1, -1):
            total = self.gamma[a]
            for c in range(a + 1, h):
                total -= self.factor[c, a] * self.gamma[c]
            self.gamma[a] = total / self.factor[a, a]
        return True

    cdef void step(
        self, float64_t[:, ::1] rows, const int64_t[:, ::1] pair, float64_t[:, ::1] velocities,
        const float64_t[:, ::1] inverse_mass, const int64_t[::1] order, const int64_t* bounds,
        Py_ssize_t tid, Py_ssize_t n_threads,
    ) noexcept nogil:
        """After a sweep: store its differences and move ``rows`` and ``velocities`` to the
        extrapolated iterate. Called by every thread of the region (``tid`` of ``n_threads``);
        the projection visits the four segments of ``order`` (``bounds``) as the sweeps do."""
        cdef Py_ssize_t k, c, a, t, q, phase, lo, hi, n = self.n, nv = self.nv, col
        cdef Py_ssize_t h, memory = self.memory
        cdef float64_t g, f, df, dot_new, dot_f, rn, rt, rn_p, rt_p, mu, jump, total
        cdef bint started = self.started
        # the last sweep's differences, its |f|^2 by halves
        col = self.head
        for t in range(2):
            if not self._mine(t, tid, n_threads):
                continue
            total = 0.0
            for k in range(t * (n // 2) // self.splits, (t + 1) * (n // 2) // self.splits):
                for c in range(2):
                    g = rows[k, RN + c]
                    f = g - self.x[2 * k + c]
                    if started:
                        self.d_f[col, 2 * k + c] = f - self.f_last[2 * k + c]
                        self.d_g[col, 2 * k + c] = g - self.g_last[2 * k + c]
                    self.f_last[2 * k + c] = f
                    self.g_last[2 * k + c] = g
                    total += f * f
            self.partial[t, 0] = total
            for k in range(t * nv // self.splits, (t + 1) * nv // self.splits):
                for c in range(3):
                    if started:
                        self.d_v[col, k, c] = velocities[k, c] - self.v_last[k, c]
                    self.v_last[k, c] = velocities[k, c]
        _nlgs_barrier()
        if tid == 0:
            self.f_norm2 = self.partial[0, 0] + (self.partial[1, 0] if self.splits == 2 else 0.0)
            # first sweep, or the residual grew: no differences yet
            self.restarting = not started or self.f_norm2 > self.f_norm2_last
            self.f_norm2_last = self.f_norm2
            if not self.restarting:
                if self.count < memory:
                    self.count += 1
                self.head = (self.head + 1) % memory
        _nlgs_barrier()
        if self.restarting:
            self._restart(tid, n_threads)
            return
        h = self.count
        # the new column's products with every kept column, and the right-hand side, by halves
        for t in range(2):
            if not self._mine(t, tid, n_threads):
                continue
            lo = t * n // self.splits
            hi = (t + 1) * n // self.splits
            for a in range(h):
                dot_new = 0.0
                dot_f = 0.0
                for k in range(lo, hi):
                    df = self.d_f[a, k]
                    dot_new += df * self.d_f[col, k]
                    dot_f += df * self.f_last[k]
                self.partial[t, 1 + a] = dot_new
                self.partial[t, 1 + memory + a] = dot_f
        _nlgs_barrier()
        if tid == 0:
            for a in range(h):
                dot_new = self.partial[0, 1 + a] + (self.partial[1, 1 + a] if self.splits == 2 else 0.0)
                self.gram[a, col] = dot_new
                self.gram[col, a] = dot_new
                self.rhs[a] = (self.partial[0, 1 + memory + a]
                               + (self.partial[1, 1 + memory + a] if self.splits == 2 else 0.0))
            # degenerate differences
            self.restarting = not self._solve_gamma()
        _nlgs_barrier()
        if self.restarting:
            self._restart(tid, n_threads)
            return
        for t in range(2):
            if not self._mine(t, tid, n_threads):
                continue
            jump = 0.0
            for k in range(t * n // self.splits, (t + 1) * n // self.splits):
                g = self.g_last[k]
                for a in range(h):
                    g -= self.gamma[a] * self.d_g[a, k]
                self.x[k] = g
                jump += (g - self.g_last[k]) * (g - self.g_last[k])
            self.partial[t, 0] = jump
        _nlgs_barrier()
        if tid == 0:
            jump = self.partial[0, 0] + (self.partial[1, 0] if self.splits == 2 else 0.0)
            self.restarting = jump > _ANDERSON_MAX_JUMP * _ANDERSON_MAX_JUMP * self.f_norm2
        _nlgs_barrier()
        if self.restarting:
            self._restart(tid, n_threads)
            return
        for t in range(2):
            if not self._mine(t, tid, n_threads):
                continue
            for k in range(t * nv // self.splits, (t + 1) * nv // self.splits):
                for c in range(3):
                    g = self.v_last[k, c]
                    for a in range(h):
                        g -= self.gamma[a] * self.d_v[a, k, c]
                    velocities[k, c] = g
        _nlgs_barrier()
        # back on the cones, segment pair by segment pair; the velocities follow the projection
        for phase in range(2):
            for t in range(2):
                if n_threads == 2 and t != tid:
                    continue
                q = 2 * phase + t
                for lo in range(bounds[q], bounds[q + 1]):
                    k = order[lo]
                    rn = self.x[2 * k]
                    rt = self.x[2 * k + 1]
                    mu = rows[k, MU]
                    rn_p = rn if rn > 0.0 else 0.0
                    rt_p = rt
                    if rt_p > mu * rn_p:
                        rt_p = mu * rn_p
                    elif rt_p < -mu * rn_p:
                        rt_p = -mu * rn_p
                    if rn_p != rn or rt_p != rt:
                        _apply(rows, k, pair[k, 0], pair[k, 1], velocities, inverse_mass, rn_p - rn, rt_p - rt)
                        self.x[2 * k] = rn_p
                        self.x[2 * k + 1] = rt_p
                    rows[k, RN] = rn_p
                    rows[k, RT] = rt_p
            _nlgs_barrier()


def solve(
    float64_t[:, ::1] rows,                # INOUT (n_contacts, N_COLUMNS): impulses
    const int64_t[:, ::1] pair,            # IN (n_contacts, 2)
    float64_t[:, ::1] velocities,          # INOUT (n_bodies + 1, 3), including the impulses
    const float64_t[:, ::1] inverse_mass,  # IN (n_bodies + 1, 2)
    const int64_t[::1] order,              # IN (n_contacts,) sweep order
    bint symmetric,                        # IN reverse the order every other sweep
    float64_t tolerance, Py_ssize_t max_iterations, int criterion,
    float64_t relaxation,                  # IN r <- proj(w r_local + (1 - w) r_old), w in (0, 2)
    bint skip_zero,                        # IN visit zero-impulse contacts less and less often
    Py_ssize_t check_interval,             # IN evaluate the norms every this many sweeps, >= 1
    float64_t[::1] norms,                  # OUT (2,) the two norms of the last checked sweep
    Anderson anderson=None,                # IN extrapolate the impulses between sweeps
    const int64_t[::1] segments=None,      # IN (5,) bounds of the four segments of ``order``
    int n_threads=1,                       # IN threads sweeping two segments at once, 1 or 2
):
    """Gauss-Seidel sweeps until converged or ``max_iterations``.

    Returns (sweeps done, converged, contact updates done): the updates count
    the contacts actually visited, fewer than sweeps x contacts when skipping.

    Convergence (LMGC90's norms, evaluated on each sweep's own updates):
    with DV = W dr the velocity change of a contact's update, r the mean of its
    impulses before and after, WR = W r, over the N contacts with r != 0,
    'quad': sqrt(sum |DV|^2 / sum |WR|^2) < tol and
            sqrt(N sum |DV|^2 |r|^2) / sum r.WR < tol;
    'maxm': sqrt(max |DV|^2) / sqrt(mean |WR|^2) < tol and
            sqrt(max |DV|^2 |r|^2) / mean r.WR < tol;
    'qm16': the 'quad' norms < tol and the 'maxm' norms < QM16_MAX_FACTOR tol
            (``norms`` holds the 'quad' ones).
    A sweep in which no contact carries an impulse is converged.

    With ``skip_zero``, a contact left at zero impulse n times in a row is not
    visited for the next n sweeps (LMGC90's trick: separated contacts cost
    little). Convergence is then declared only on a full sweep, which visits
    every contact: a sweep of the skipping kind that meets the tolerance is
    followed by a full one.

    With ``segments`` (bounds 0 <= b1 <= b2 <= b3 <= n_contacts into ``order``),
    a sweep visits order[0:b1] and order[b1:b2] at once on two threads, then
    order[b2:b3] and order[b3:] (see ``solver.strips``): the two segments of a
    pair must share no moving body. Their updates then commute, and any number
    of threads gives the impulses of one thread visiting the four segments in
    turn; the norms add the segments' sums in segment order.

    The norms cost about a third of an update; ``check_interval`` > 1
    evaluates them on each of the first check_interval sweeps (a step near
    equilibrium stops at once), then only on every check_interval-th sweep
    (and on the sweep after a skipping sweep met the tolerance), at the price
    of up to check_interval - 1 extra sweeps.

    With ``anderson``, every sweep that does not stop is followed by its
    extrapolation (see `Anderson`): the stop test still judges each sweep's own
    updates, so a converged step meets the same criterion; with skipping, the
    extrapolation mixes the skipped contacts' kept impulses too, and only a
    full sweep can stop the loop, as without it.
    """
    cdef Py_ssize_t m = order.shape[0], sweep, phase, p, q, t, tid, team
    # shared between the threads, written by thread 0: sweeps done, contact updates done
    cdef Py_ssize_t counts[2]
    cdef int64_t bounds[5]
    cdef Py_ssize_t part_updates[4]
    cdef SweepSums parts[4]
    cdef SweepSums sums
    # shared between the threads, written by thread 0: [full, converged, stop]
    cdef int flags[3]
    # the two norms of the last checked sweep, written by thread 0
    cdef float64_t last_norms[2]
    cdef float64_t first, second
    cdef bint checking, reverse, peaks_met
    cdef bint accelerated = anderson is not None
    if segments is None:
        bounds[0] = 0
        bounds[1] = m
        bounds[2] = m
        bounds[3] = m
        bounds[4] = m
    elif (segments.shape[0] != 5 or segments[0] != 0 or segments[4] != m
          or not (segments[0] <= segments[1] <= segments[2] <= segments[3] <= segments[4])):
        raise ValueError(f"segments must be 5 ordered bounds from 0 to the {m} contacts of order")
    else:
        for q in range(5):
            bounds[q] = segments[q]
    if n_threads not in (1, 2):
        raise ValueError(f"n_threads must be 1 or 2, got {n_threads}")
    flags[0] = 1
    flags[1] = 0
    flags[2] = 0
    counts[0] = 0
    counts[1] = 0
    last_norms[0] = 0.0
    last_norms[1] = 0.0
    if accelerated:
        anderson.begin(rows, 1 if segments is None else 2)
    with nogil, parallel(num_threads=n_threads):
        tid = threadid()
        # the team the runtime gave (fewer threads than asked share out the same work)
        team = omp_get_num_threads()
        for sweep in range(max_iterations):
            checking = (sweep < check_interval or (sweep + 1) % check_interval == 0
                        or (flags[0] and skip_zero) or sweep + 1 == max_iterations)
            reverse = symmetric and sweep % 2 == 1
            # segments 0 and 1 at once, then 2 and 3 (backwards: the exact reverse)
            for phase in range(2):
                p = 1 - phase if reverse else phase
                for t in range(2):
                    if team == 2 and t != tid:
                        continue
                    q = 2 * p + (1 - t if reverse and team == 1 else t)
                    part_updates[q] = _sweep(rows, pair, velocities, inverse_mass, order, bounds[q], bounds[q + 1],
                                             reverse, flags[0], skip_zero, checking, relaxation, sweep, &parts[q])
                _nlgs_barrier()
            if tid == 0:
                counts[0] = sweep + 1
                counts[1] += part_updates[0] + part_updates[1] + part_updates[2] + part_updates[3]
                if checking:
                    _combine(parts, 4, &sums)
                    if sums.n_active == 0.0:
                        first = 0.0
                        second = 0.0
                        peaks_met = True
                    elif criterion == 1:
                        first = sqrt(sums.max_dvdv) / sqrt(sums.wrwr / sums.n_active)
                        second = sqrt(sums.max_dvdvrr) / (sums.wrr / sums.n_active)
                        peaks_met = True
                    else:
                        first = sqrt(sums.dvdv / sums.wrwr)
                        second = sqrt(sums.n_active * sums.dvdvrr) / sums.wrr
                        peaks_met = (criterion == 0
                                     or (sqrt(sums.max_dvdv) / sqrt(sums.wrwr / sums.n_active)
                                         < _QM16_MAX_FACTOR * tolerance
                                         and sqrt(sums.max_dvdvrr) / (sums.wrr / sums.n_active)
                                         < _QM16_MAX_FACTOR * tolerance))
                    last_norms[0] = first
                    last_norms[1] = second
                    if first < tolerance and second < tolerance and peaks_met:
                        if flags[0]:
                            flags[1] = 1
                            flags[2] = 1
                        flags[0] = 1
                    else:
                        flags[0] = not skip_zero
            _nlgs_barrier()
            if flags[2]:
                break
            if accelerated and sweep + 1 < max_iterations and (sweep + 1) % anderson.period == 0:
                anderson.step(rows, pair, velocities, inverse_mass, order, bounds, tid, team)
    norms[0] = last_norms[0]
    norms[1] = last_norms[1]
    return counts[0], bool(flags[1]), counts[1]
