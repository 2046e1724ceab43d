/* envcore._ckernels: small compiled kernels for envcore's hot paths (C99, CPython C API).
 *
 * Rules for every kernel here (docs/CONVENTIONS.md, "Compiled kernels"):
 * - arrays cross the interface through the CPython buffer protocol only (float64, C-contiguous,
 *   checked), so building needs no numpy headers;
 * - the loops run with the GIL released (Py_BEGIN_ALLOW_THREADS): they touch only the buffers'
 *   memory, so the server's threads compute in parallel;
 * - compiled with -O2 and no -ffast-math (results must match the published reference values);
 * - each kernel has a numpy implementation that stays the fallback when this module is missing
 *   or disabled (ENVCORE_NO_CKERNELS=1), and a test runs both against the reference values.
 *
 * Kernels:
 *   wmm_synthesis  spherical-harmonic synthesis of an internal field of degree <= 16 in the
 *                  geodetic north/east/down frame (the World Magnetic Model), see below;
 *   wmm_elements   the WMM's derived elements (H, F, I, D, grid variation, their rates) and
 *                  the field vector in NED, ECEF and (one rotation) ECI;
 *   sh_gravity     acceleration and potential of a fully normalised spherical-harmonic
 *                  gravity field (normalised Cunningham recursion), any degree.
 *   cheb_position  position and velocity from a JPL ephemeris' Chebyshev series (DE405, DE421);
 *   vfp_position   the van Flandern & Pulkkinen (1979) Sun and Moon series by angle addition.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <string.h>

/* ------------------------------------------------------------------------- buffer helpers */

/* Acquire a C-contiguous float64 buffer; on failure set a TypeError/ValueError naming `name`. */
static int
get_f64(PyObject *obj, Py_buffer *view, int writable, const char *name)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous%s float64 buffer", name,
                     writable ? ", writable" : "");
        return -1;
    }
    const char *f = view->format ? view->format : "B";
    if (f[0] == '<' || f[0] == '=' || f[0] == '@')
        f++;
    if (view->itemsize != 8 || strcmp(f, "d") != 0) {
        PyErr_Format(PyExc_TypeError, "%s must hold float64 values (got format '%s')", name,
                     view->format ? view->format : "B");
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* --------------------------------------------------------------------------- WMM synthesis
 *
 * Reference: A. Chulliat et al., The US/UK World Magnetic Model for 2025-2030 (and 2015-2020,
 * 2020-2025), NOAA Technical Report, section 1.2; and NOAA's C library GeomagnetismLibrary.c
 * (MAG_GeodeticToSpherical, MAG_PcupLow, MAG_Summation, MAG_SummationSpecial,
 * MAG_RotateMagneticVector), whose algorithm is followed step by step:
 *
 * 1. geodetic (phi, lambda, h) -> geocentric (phi', lambda, r) on the ellipsoid (a, e^2),
 *    report eqs. (7)-(8): rc = a / sqrt(1 - e^2 sin^2 phi), p = (rc + h) cos phi,
 *    z = (rc (1 - e^2) + h) sin phi, r = sqrt(p^2 + z^2), sin phi' = z / r, cos phi' = p / r.
 * 2. Associated Legendre functions of x = sin phi', in the Gauss normalisation by the
 *    recursion of MAG_PcupLow (stable for degree <= 16 at every latitude, poles included):
 *      P(n,n) = s P(n-1,n-1),                 dP(n,n) = s dP(n-1,n-1) + x P(n-1,n-1)
 *      P(n,m) = x P(n-1,m) - k(n,m) P(n-2,m), dP(n,m) = x dP(n-1,m) - s P(n-1,m) - k dP(n-2,m)
 *    with s = cos phi', k(n,m) = ((n-1)^2 - m^2) / ((2n-1)(2n-3)) and dP = d/d(colatitude).
 *    The Schmidt semi-normalised functions are S(n,m) P(n,m) with
 *      S(n,0) = S(n-1,0) (2n-1)/n, S(n,m) = S(n,m-1) sqrt((n-m+1)(1 + delta(m,1)) / (n+m));
 *    the factors are folded into the coefficients once per call (G = S g, H = S h).
 * 3. Geocentric components, report eqs. (10)-(12) (dP/dphi' = -dP/d(colatitude)):
 *      X' =  sum_n (a/r)^(n+2) sum_m (G cos m lambda + H sin m lambda) dP(n,m)
 *      Y' =  1/cos phi' sum_n (a/r)^(n+2) sum_m m (G sin m lambda - H cos m lambda) P(n,m)
 *      Z' = -sum_n (n+1) (a/r)^(n+2) sum_m (G cos m lambda + H sin m lambda) P(n,m)
 *    At a geographic pole (|cos phi'| <= 1e-10, NOAA's threshold) Y' is the 0/0 limit taken
 *    as in MAG_SummationSpecial: only the m = 1 terms survive, with P(n,1)/cos phi' from the
 *    recursion  Ps(1) = 1, Ps(n) = x Ps(n-1) - k(n,1) Ps(n-2).
 * 4. Rotation to geodetic NED, report eq. (17), psi = phi' - phi:
 *      X = X' cos psi - Z' sin psi,  Y = Y',  Z = X' sin psi + Z' cos psi,
 *    with cos psi = cos phi' cos phi + sin phi' sin phi, sin psi = sin phi' cos phi
 *    - cos phi' sin phi.
 *
 * Several coefficient sets (e.g. the time-adjusted main field g(t) = g(t0) + (t - t0) dg/dt,
 * report eq. 9, and the secular variation dg/dt, whose synthesis gives the NED rates) share
 * steps 1-2 per point.
 */

#define WMM_NMAX_LIMIT 16                     /* MAG_PcupLow's range; Gauss P overflow beyond */
#define WMM_NCOEF ((WMM_NMAX_LIMIT + 1) * (WMM_NMAX_LIMIT + 2) / 2)
#define WMM_MAX_SETS 8
#define WMM_POLE_COS 1e-10                    /* NOAA: |cos phi'| <= 1e-10 -> special sum */

static double k_rec[WMM_NCOEF];               /* k(n,m) at index n(n+1)/2 + m */
static double schmidt[WMM_NCOEF];             /* S(n,m) */

static void
wmm_tables(void)
{
    schmidt[0] = 1.0;
    for (int n = 1; n <= WMM_NMAX_LIMIT; n++) {
        int i0 = n * (n + 1) / 2;
        schmidt[i0] = schmidt[(n - 1) * n / 2] * (double)(2 * n - 1) / (double)n;
        for (int m = 1; m <= n; m++)
            schmidt[i0 + m] = schmidt[i0 + m - 1]
                * sqrt((double)((n - m + 1) * (m == 1 ? 2 : 1)) / (double)(n + m));
        for (int m = 0; m <= n; m++)
            k_rec[i0 + m] = n > 1 ? (double)((n - 1) * (n - 1) - m * m)
                                        / (double)((2 * n - 1) * (2 * n - 3)) : 0.0;
    }
}

typedef struct {
    int nmax, nsets;
    Py_ssize_t npts;
    double a_ref, ell_a, ell_e2;
    const double *G, *H;      /* [set][index n(n+1)/2+m], Schmidt factors folded in */
    const double *sphi, *cphi, *slam, *clam, *h;
    double *out;              /* [set][component X|Y|Z][point] */
} wmm_job;

/* Points are processed in blocks of LANES: every step below is a short loop over the lanes of
 * a block, which the compiler vectorises (and which keeps independent work in flight); the
 * last block is padded with copies of its last point. */
#define LANES 8
#define LANE for (int j = 0; j < LANES; j++)

/* On x86-64 with GCC and glibc the blocks are also compiled for AVX2 and AVX-512 and the loader
 * picks the version the CPU runs (target_clones, an ifunc): AVX2 1.4-1.5x faster than the
 * baseline here, AVX-512 another 1.1-1.2x. No FMA (setup.py builds with -ffp-contract=off;
 * AVX-512 would otherwise contract a * b + c): the same IEEE operations lane by lane, so all
 * versions give bit-identical results (tested). Build with -DENVCORE_NO_CLONES to compile the
 * baseline version only, or set ENVCORE_CLONE_TARGETS. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__GLIBC__) \
    && !defined(ENVCORE_NO_CLONES)
#ifndef ENVCORE_CLONE_TARGETS
#define ENVCORE_CLONE_TARGETS "avx512f", "avx2", "default"
#endif
#define ENVCORE_CLONES __attribute__((target_clones(ENVCORE_CLONE_TARGETS)))
#define ENVCORE_CLONES_ON 1
#else
#define ENVCORE_CLONES
#endif

/* One step of the recursion over the lanes: the sectoral P(n,n) from P(n-1,n-1) (sectoral = 1,
 * u = cos phi', w = sin phi') or P(n,m) from P(n-1,m) and P(n-2,m) (u = sin phi', w = cos phi';
 * Pb = NULL when P(n-2,m) = 0). restrict: the rows are distinct, so the loops vectorise. */
static inline void
legendre_step(double *restrict Pn, double *restrict dPn, const double *restrict Pa,
              const double *restrict dPa, const double *restrict Pb,
              const double *restrict dPb, const double *restrict u,
              const double *restrict w, double kk, int sectoral)
{
    if (sectoral) {
        LANE {
            Pn[j] = u[j] * Pa[j];
            dPn[j] = u[j] * dPa[j] + w[j] * Pa[j];
        }
    } else if (Pb == NULL) {
        LANE {
            Pn[j] = u[j] * Pa[j];
            dPn[j] = u[j] * dPa[j] - w[j] * Pa[j];
        }
    } else {
        LANE {
            Pn[j] = u[j] * Pa[j] - kk * Pb[j];
            dPn[j] = u[j] * dPa[j] - w[j] * Pa[j] - kk * dPb[j];
        }
    }
}

ENVCORE_CLONES static void
wmm_block(const wmm_job *job, Py_ssize_t first, int count)
{
    const int nmax = job->nmax, ns = job->nsets;
    const int ncoef = (nmax + 1) * (nmax + 2) / 2;
    const Py_ssize_t npts = job->npts;
    double sphi[LANES], cphi[LANES], x[LANES], s[LANES], q[LANES];
    double rr[WMM_NMAX_LIMIT + 1][LANES], cm[WMM_NMAX_LIMIT + 1][LANES];
    double sm[WMM_NMAX_LIMIT + 1][LANES];
    double P[WMM_NCOEF][LANES], dP[WMM_NCOEF][LANES];
    double X[WMM_MAX_SETS][LANES], Y[WMM_MAX_SETS][LANES], Z[WMM_MAX_SETS][LANES];
    double sx[LANES], sy[LANES], sz[LANES], hgt[LANES];

    LANE {
        const Py_ssize_t i = first + (j < count ? j : count - 1);
        sphi[j] = job->sphi[i];
        cphi[j] = job->cphi[i];
        hgt[j] = job->h[i];
        cm[1][j] = job->clam[i];
        sm[1][j] = job->slam[i];
    }
    /* 1. geodetic -> geocentric */
    const double ell_a = job->ell_a, e2 = job->ell_e2, a_ref = job->a_ref;
    LANE {
        const double rc = ell_a / sqrt(1.0 - e2 * sphi[j] * sphi[j]);
        const double p = (rc + hgt[j]) * cphi[j];
        const double zc = (rc * (1.0 - e2) + hgt[j]) * sphi[j];
        const double r = sqrt(p * p + zc * zc);
        x[j] = zc / r;                               /* sin phi' */
        s[j] = p / r;                                /* cos phi' */
        q[j] = a_ref / r;
    }
    LANE rr[1][j] = q[j] * q[j] * q[j];              /* (a/r)^(n+2) */
    for (int n = 2; n <= nmax; n++)
        LANE rr[n][j] = rr[n - 1][j] * q[j];
    LANE {
        cm[0][j] = 1.0;
        sm[0][j] = 0.0;
    }
    for (int m = 2; m <= nmax; m++)                  /* cos, sin m lambda */
        LANE {
            cm[m][j] = cm[m - 1][j] * cm[1][j] - sm[m - 1][j] * sm[1][j];
            sm[m][j] = cm[m - 1][j] * sm[1][j] + sm[m - 1][j] * cm[1][j];
        }
    for (int k = 0; k < ns; k++)
        LANE X[k][j] = Y[k][j] = Z[k][j] = 0.0;

    /* 2.-3. Legendre recursion (Gauss normalisation) and the sums, degree by degree */
    LANE {
        P[0][j] = 1.0;
        dP[0][j] = 0.0;
    }
    for (int n = 1; n <= nmax; n++) {
        const int i0 = n * (n + 1) / 2, i1 = (n - 1) * n / 2, i2 = (n - 2) * (n - 1) / 2;
        for (int m = 0; m <= n; m++) {
            if (m == n)
                legendre_step(P[i0 + m], dP[i0 + m], P[i1 + m - 1], dP[i1 + m - 1], NULL, NULL,
                              s, x, 0.0, 1);
            else                                     /* P(n-2, m) = 0 when m = n - 1 */
                legendre_step(P[i0 + m], dP[i0 + m], P[i1 + m], dP[i1 + m],
                              m == n - 1 ? NULL : P[i2 + m], m == n - 1 ? NULL : dP[i2 + m],
                              x, s, k_rec[i0 + m], 0);
        }
        for (int k = 0; k < ns; k++) {
            const double *g = job->G + (size_t)k * ncoef + i0;
            const double *h = job->H + (size_t)k * ncoef + i0;
            LANE sx[j] = sy[j] = sz[j] = 0.0;
            for (int m = 0; m <= n; m++) {
                const double gm = g[m], hm = h[m], fm = (double)m;
                const double *Pn = P[i0 + m], *dPn = dP[i0 + m];
                LANE {
                    const double gc = gm * cm[m][j] + hm * sm[m][j];
                    const double gs = gm * sm[m][j] - hm * cm[m][j];
                    sx[j] += gc * dPn[j];
                    sy[j] += fm * gs * Pn[j];
                    sz[j] += gc * Pn[j];
                }
            }
            const double fz = -(double)(n + 1);
            LANE {
                X[k][j] += rr[n][j] * sx[j];
                Y[k][j] += rr[n][j] * sy[j];
                Z[k][j] += fz * rr[n][j] * sz[j];
            }
        }
    }
    int poles = 0;
    LANE poles |= !(fabs(s[j]) > WMM_POLE_COS);
    for (int k = 0; k < ns; k++)
        LANE Y[k][j] /= s[j];
    if (poles) {                                     /* MAG_SummationSpecial */
        for (int j = 0; j < LANES; j++) {
            if (fabs(s[j]) > WMM_POLE_COS)
                continue;
            double ps1 = 1.0, ps2 = 0.0;             /* Ps(n-1), Ps(n-2) */
            for (int k = 0; k < ns; k++)
                Y[k][j] = 0.0;
            for (int n = 1; n <= nmax; n++) {
                const int idx = n * (n + 1) / 2 + 1;
                const double ps = n == 1 ? 1.0 : x[j] * ps1 - k_rec[idx] * ps2;
                if (n > 1) {
                    ps2 = ps1;
                    ps1 = ps;
                }
                for (int k = 0; k < ns; k++)
                    Y[k][j] += rr[n][j] * (job->G[(size_t)k * ncoef + idx] * sm[1][j]
                                           - job->H[(size_t)k * ncoef + idx] * cm[1][j]) * ps;
            }
        }
    }

    /* 4. geocentric -> geodetic NED */
    double cpsi[LANES], spsi[LANES];
    LANE {
        cpsi[j] = s[j] * cphi[j] + x[j] * sphi[j];
        spsi[j] = x[j] * cphi[j] - s[j] * sphi[j];
    }
    for (int k = 0; k < ns; k++) {
        double *o = job->out + (size_t)k * 3 * npts + first;
        for (int j = 0; j < count; j++) {
            o[j] = X[k][j] * cpsi[j] - Z[k][j] * spsi[j];
            o[npts + j] = Y[k][j];
            o[2 * npts + j] = X[k][j] * spsi[j] + Z[k][j] * cpsi[j];
        }
    }
}

static void
wmm_run(const wmm_job *job)
{
    for (Py_ssize_t i = 0; i < job->npts; i += LANES)
        wmm_block(job, i, job->npts - i < LANES ? (int)(job->npts - i) : LANES);
}

PyDoc_STRVAR(wmm_synthesis_doc,
"wmm_synthesis(g, h, nmax, a_ref_m, ell_a_m, ell_e2, sphi, cphi, slam, clam, h_m, out)\n"
"--\n\n"
"Field of an internal spherical-harmonic model in the geodetic north/east/down frame (the\n"
"WMM's X, Y, Z, in the coefficients' unit) at points, for one or more coefficient sets.\n\n"
"g, h: float64 buffers of nsets * (nmax+1)**2 Schmidt semi-normalised coefficients indexed\n"
"[set][n][m] (e.g. numpy arrays (nsets, nmax+1, nmax+1)); nmax <= 16, nsets <= 8.\n"
"a_ref_m: the model's reference radius; ell_a_m, ell_e2: the ellipsoid of the heights.\n"
"sphi, cphi, slam, clam, h_m: float64 buffers of n values (sin/cos of the geodetic latitude\n"
"and longitude, height above the ellipsoid in metres). out: writable float64 buffer of\n"
"nsets * 3 * n values, filled as [set][X|Y|Z][point]. The GIL is released while it runs.");

static PyObject *
wmm_synthesis(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *objs[8];
    int nmax;
    double a_ref, ell_a, ell_e2;
    static const char *names[8] = {"g", "h", "sphi", "cphi", "slam", "clam", "h_m", "out"};
    if (!PyArg_ParseTuple(args, "OOidddOOOOOO:wmm_synthesis", &objs[0], &objs[1], &nmax,
                          &a_ref, &ell_a, &ell_e2, &objs[2], &objs[3], &objs[4], &objs[5],
                          &objs[6], &objs[7]))
        return NULL;
    if (nmax < 1 || nmax > WMM_NMAX_LIMIT) {
        PyErr_Format(PyExc_ValueError, "nmax must be within [1, %d]; got %d", WMM_NMAX_LIMIT,
                     nmax);
        return NULL;
    }
    Py_buffer v[8];
    int got = 0;
    PyObject *result = NULL;
    double *G = NULL;
    for (; got < 8; got++)
        if (get_f64(objs[got], &v[got], got == 7, names[got]) < 0)
            goto done;
    const Py_ssize_t side = nmax + 1, per_set = side * side;
    const Py_ssize_t ncg = v[0].len / 8;
    if (ncg == 0 || ncg % per_set || v[1].len != v[0].len) {
        PyErr_Format(PyExc_ValueError, "g and h must each hold nsets * %zd values (nmax = %d);"
                     " got %zd and %zd", per_set, nmax, ncg, v[1].len / 8);
        goto done;
    }
    const int nsets = (int)(ncg / per_set);
    if (nsets > WMM_MAX_SETS) {
        PyErr_Format(PyExc_ValueError, "at most %d coefficient sets; got %d", WMM_MAX_SETS,
                     nsets);
        goto done;
    }
    const Py_ssize_t npts = v[2].len / 8;
    for (int j = 3; j < 7; j++)
        if (v[j].len != v[2].len) {
            PyErr_Format(PyExc_ValueError, "%s has %zd values, sphi has %zd", names[j],
                         v[j].len / 8, npts);
            goto done;
        }
    if (v[7].len / 8 != (Py_ssize_t)nsets * 3 * npts) {
        PyErr_Format(PyExc_ValueError, "out must hold nsets * 3 * n = %zd values; got %zd",
                     (Py_ssize_t)nsets * 3 * npts, v[7].len / 8);
        goto done;
    }
    /* Fold the Schmidt factors into the coefficients: [set][n(n+1)/2 + m]. */
    const int ncoef = (nmax + 1) * (nmax + 2) / 2;
    G = PyMem_Malloc(sizeof(double) * 2 * (size_t)nsets * ncoef);
    if (G == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    double *H = G + (size_t)nsets * ncoef;
    const double *g = v[0].buf, *h = v[1].buf;
    for (int k = 0; k < nsets; k++)
        for (int n = 0; n <= nmax; n++)
            for (int m = 0; m <= n; m++) {
                const int idx = n * (n + 1) / 2 + m;
                const Py_ssize_t src = k * per_set + n * side + m;
                G[(size_t)k * ncoef + idx] = n ? g[src] * schmidt[idx] : 0.0;
                H[(size_t)k * ncoef + idx] = n ? h[src] * schmidt[idx] : 0.0;
            }
    wmm_job job = {nmax, nsets, npts, a_ref, ell_a, ell_e2, G, H, v[2].buf, v[3].buf,
                   v[4].buf, v[5].buf, v[6].buf, v[7].buf};
    Py_BEGIN_ALLOW_THREADS
    wmm_run(&job);
    Py_END_ALLOW_THREADS
    result = Py_NewRef(Py_None);
done:
    PyMem_Free(G);
    for (int j = 0; j < got; j++)
        PyBuffer_Release(&v[j]);
    return result;
}

/* --------------------------------------------------------------------- WMM derived elements
 *
 * Reference: the WMM report (Chulliat et al. 2020/2025), section 1.2, eqs. 19 (H, F, I, D)
 * and 22 (their secular variation), and NOAA's MAG_CalculateGridVariation for the grid
 * variation; the same formulas, in the same order, as envcore/magnetic/__init__.py
 * (_elements, _grid_variation: its docstring gives the meridian-convergence series):
 *
 *   H = sqrt(X^2 + Y^2), F = sqrt(H^2 + Z^2), I = atan2(Z, H), D = atan2(Y, X),
 *   dH = (X dX + Y dY) / H, dF = (X dX + Y dY + Z dZ) / F,
 *   dI = (H dZ - Z dH) / F^2, dD = (X dY - Y dX) / H^2,
 *   GV = D - lambda north of 55 N, D + lambda south of 55 S, else D - gamma (UTM zone),
 *
 * and the field vector in ECEF from the geodetic NED basis, N = (-sin phi cos lambda,
 * -sin phi sin lambda, cos phi), E = (-sin lambda, cos lambda, 0), D = (-cos phi cos lambda,
 * -cos phi sin lambda, -sin phi). With per-point epochs the field is B(t0) + (t - t0) dB/dt
 * (report eq. 9; the synthesis is linear in the coefficients).
 */

#define WMM_RAD (3.141592653589793 / 180.0)   /* numpy's radians/degrees use these factors */
#define WMM_DEG (180.0 / 3.141592653589793)
#define WMM_POLAR_LAT 55.0
#define WMM_NSCAL 15                           /* X Y Z H F I D GV, 7 rates */

/* atan2 by the method of the Cephes Math Library (S. L. Moshier, atan.c and atan2): the
 * octant symmetries reduce it to atan(t), t = min(|x|, |y|) / max(|x|, |y|) in [0, 1];
 * t > 0.66 maps to pi/4 + atan((t - 1)/(t + 1)); then atan(t) = t + t^3 P(t^2)/Q(t^2), a
 * degree 4/5 rational (Cephes' coefficients, peak relative error 2.6e-18 on [0, 0.66]); the
 * low parts of pi/4, pi/2 and pi (MOREBITS) keep the additions exact to rounding. Written
 * with selects, no branches, so that a loop over lanes vectorises (libm's atan2 does not);
 * within 2 ulp of the correctly rounded value (tested against numpy). */
#define ATAN_MOREBITS 6.123233995736765886130E-17      /* pi/2 - (double)(pi/2) */

static inline double
wmm_atan2(double y, double x)
{
    const double ax = fabs(x), ay = fabs(y);
    const int swap = ay > ax;
    const double hi = swap ? ay : ax, lo = swap ? ax : ay;
    const double t0 = lo / (hi > 0.0 ? hi : 1.0);     /* atan2(0, 0) = 0, as libm */
    const double t1 = (t0 - 1.0) / (t0 + 1.0);        /* (every arm computed: selects) */
    const int mid = t0 > 0.66;
    const double t = mid ? t1 : t0;
    const double z = t * t;
    const double p = ((((-8.750608600031904122785E-1 * z - 1.615753718733365076637E1) * z
                        - 7.500855792314704667340E1) * z - 1.228866684490136173410E2) * z
                      - 6.485021904942025371773E1) * z;
    const double q = ((((z + 2.485846490142306297962E1) * z + 1.650270098316988542046E2) * z
                       + 4.328810604912902668951E2) * z + 4.853903996359136964868E2) * z
                     + 1.945506571482613964425E2;
    const double r0 = t + t * (p / q);
    const double r0m = 7.853981633974483096157E-1 + (r0 + 0.5 * ATAN_MOREBITS);
    const double r1 = mid ? r0m : r0;
    const double r1s = (1.570796326794896619231 - r1) + ATAN_MOREBITS;
    const double r2 = swap ? r1s : r1;
    const double r2n = (3.141592653589793238463 - r2) + 2.0 * ATAN_MOREBITS;
    return copysign(copysign(1.0, x) < 0.0 ? r2n : r2, y);    /* x = -0 counts as negative */
}

/* x mod 360 in [0, 360) (the sign of the divisor, as numpy's remainder); exact, and the
 * identity, for x in [0, 360) */
static inline double
wmm_mod360(double x)
{
    const double r = x - 360.0 * floor(x / 360.0), rp = r + 360.0, rm = r - 360.0;
    return (r < 0.0 ? rp : r >= 360.0 ? rm : r) + 0.0;  /* + 0.0: -0 -> +0, as numpy */
}

typedef struct {
    Py_ssize_t m, n, first;
    int rates;
    double e2;
    const double *b, *dt, *sphi, *cphi, *slam, *clam, *lat, *lon, *rot;
    double *scal, *ned, *ecef, *eci;
} wmm_el_job;

/* One block of EL_LANES points (the last one padded with its last point): every step is a
 * loop over the lanes, with selects instead of branches, so the compiler vectorises it. */
#define EL_LANES 32
#define EL_LANE for (int j = 0; j < EL_LANES; j++)
ENVCORE_CLONES static void
wmm_el_block(const wmm_el_job *job, Py_ssize_t first, int count)
{
    const Py_ssize_t m = job->m, n = job->n;
    const double e2p = job->e2 / (1.0 - job->e2);
    double x[EL_LANES], y[EL_LANES], z[EL_LANES], dx[EL_LANES], dy[EL_LANES], dz[EL_LANES];
    double dt[EL_LANES];
    double sp[EL_LANES], cp[EL_LANES], sl[EL_LANES], cl[EL_LANES], lat[EL_LANES], lon[EL_LANES];
    double o[WMM_NSCAL][EL_LANES], v[6][EL_LANES];

    const int with_sv = job->rates || job->dt != NULL;
    const double *b = job->b;
    if (count == EL_LANES) {                            /* load (vectorised) */
        const Py_ssize_t f = first;
        EL_LANE {
            x[j] = b[f + j];
            y[j] = b[m + f + j];
            z[j] = b[2 * m + f + j];
            sp[j] = job->sphi[f + j];
            cp[j] = job->cphi[f + j];
            sl[j] = job->slam[f + j];
            cl[j] = job->clam[f + j];
            lat[j] = job->lat[f + j];
            lon[j] = job->lon[f + j];
        }
        if (with_sv)
            EL_LANE {
                dx[j] = b[3 * m + f + j];
                dy[j] = b[4 * m + f + j];
                dz[j] = b[5 * m + f + j];
            }
        if (job->dt)
            EL_LANE dt[j] = job->dt[f + j];
    } else {                                            /* the last block: pad */
        for (int j = 0; j < EL_LANES; j++) {
            const Py_ssize_t i = first + (j < count ? j : count - 1);
            x[j] = b[i];
            y[j] = b[m + i];
            z[j] = b[2 * m + i];
            dx[j] = with_sv ? b[3 * m + i] : 0.0;
            dy[j] = with_sv ? b[4 * m + i] : 0.0;
            dz[j] = with_sv ? b[5 * m + i] : 0.0;
            dt[j] = job->dt ? job->dt[i] : 0.0;
            sp[j] = job->sphi[i];
            cp[j] = job->cphi[i];
            sl[j] = job->slam[i];
            cl[j] = job->clam[i];
            lat[j] = job->lat[i];
            lon[j] = job->lon[i];
        }
    }
    if (job->dt)                                        /* B(t0) + (t - t0) dB/dt */
        EL_LANE {
            x[j] = x[j] + dt[j] * dx[j];
            y[j] = y[j] + dt[j] * dy[j];
            z[j] = z[j] + dt[j] * dz[j];
        }
    EL_LANE {
        const double h2 = x[j] * x[j] + y[j] * y[j], hor = sqrt(h2);
        o[3][j] = hor;
        o[4][j] = sqrt(h2 + z[j] * z[j]);
        o[5][j] = wmm_atan2(z[j], hor) * WMM_DEG;
        o[6][j] = wmm_atan2(y[j], x[j]) * WMM_DEG;
    }
    /* grid variation (NOAA MAG_CalculateGridVariation; the series: magnetic/__init__.py,
     * _grid_variation) */
    EL_LANE {
        const double decl = o[6][j];
        const double lo = wmm_mod360(lon[j] + 180.0) - 180.0;
        const double zone = floor((lo + 180.0) / 6.0) + 1.0;
        const double dl = (lo - (6.0 * zone - 183.0)) * WMM_RAD;
        const double c2 = cp[j] * cp[j];
        const double eta2 = e2p * c2;
        const double t2 = sp[j] * sp[j] / (c2 > 1e-30 ? c2 : 1e-30);
        const double x2 = dl * dl * c2;
        const double gamma = dl * sp[j] * (1.0 + x2 / 3.0 * (1.0 + 3.0 * eta2
                                                             + 2.0 * eta2 * eta2)
                                           + x2 * x2 / 15.0 * (2.0 - t2)) * WMM_DEG;
        const double gv_n = decl - lo, gv_s = decl + lo, gv_utm = decl - gamma;
        const double gv = lat[j] >= WMM_POLAR_LAT ? gv_n
                          : lat[j] <= -WMM_POLAR_LAT ? gv_s : gv_utm;
        o[7][j] = 180.0 - wmm_mod360(180.0 - gv);
    }
    EL_LANE {                                           /* ECEF = N x + E y + D z */
        const double u = sp[j] * x[j] + cp[j] * z[j];
        v[0][j] = -u * cl[j] - sl[j] * y[j];
        v[1][j] = -u * sl[j] + cl[j] * y[j];
        v[2][j] = cp[j] * x[j] - sp[j] * z[j];
    }
    if (job->rates)
        EL_LANE {
            const double hor = o[3][j], tot = o[4][j];
            const double dh = (x[j] * dx[j] + y[j] * dy[j]) / hor;
            o[8][j] = dx[j];
            o[9][j] = dy[j];
            o[10][j] = dz[j];
            o[11][j] = dh;
            o[12][j] = (x[j] * dx[j] + y[j] * dy[j] + z[j] * dz[j]) / tot;
            o[13][j] = (hor * dz[j] - z[j] * dh) / (tot * tot) * WMM_DEG;
            o[14][j] = (x[j] * dy[j] - y[j] * dx[j]) / (x[j] * x[j] + y[j] * y[j]) * WMM_DEG;
        }
    if (job->rot) {
        const double *r = job->rot;
        EL_LANE {
            v[3][j] = r[0] * v[0][j] + r[1] * v[1][j] + r[2] * v[2][j];
            v[4][j] = r[3] * v[0][j] + r[4] * v[1][j] + r[5] * v[2][j];
            v[5][j] = r[6] * v[0][j] + r[7] * v[1][j] + r[8] * v[2][j];
        }
    }
    const int k = job->rates ? WMM_NSCAL : 8;
    double *out = job->scal + job->first + first;
    for (int j = 0; j < count; j++) {
        out[j] = x[j];
        out[n + j] = y[j];
        out[2 * n + j] = z[j];
    }
    for (int row = 3; row < k; row++)
        for (int j = 0; j < count; j++)
            out[row * n + j] = o[row][j];
    double *ned = job->ned + 3 * (job->first + first);
    double *ecef = job->ecef + 3 * (job->first + first);
    for (int j = 0; j < count; j++) {
        ned[3 * j] = x[j];
        ned[3 * j + 1] = y[j];
        ned[3 * j + 2] = z[j];
        ecef[3 * j] = v[0][j];
        ecef[3 * j + 1] = v[1][j];
        ecef[3 * j + 2] = v[2][j];
    }
    if (job->rot) {
        double *eci = job->eci + 3 * (job->first + first);
        for (int j = 0; j < count; j++) {
            eci[3 * j] = v[3][j];
            eci[3 * j + 1] = v[4][j];
            eci[3 * j + 2] = v[5][j];
        }
    }
}

PyDoc_STRVAR(wmm_elements_doc,
"wmm_elements(b, dt, sphi, cphi, slam, clam, lat_deg, lon_deg, e2, rates, first, scal, ned,\n"
"             ecef, rot, eci)\n"
"--\n\n"
"Derived elements of the WMM field at m points (one chunk), written at points\n"
"first..first+m-1 of the outputs.\n\n"
"b: float64 buffer (nsets, 3, m): the north/east/down field (nT) and, with nsets = 2, its\n"
"secular variation (nT/yr). dt: None, or m values t - t0 (yr): the field is then\n"
"b[0] + dt b[1] (per-point epochs; needs nsets = 2). sphi, cphi, slam, clam, lat_deg,\n"
"lon_deg: m values each (geodetic latitude and longitude); e2: the ellipsoid's first\n"
"eccentricity squared (grid variation). rates: 0 or 1 (needs nsets = 2). scal: writable\n"
"buffer (k, n), n >= first + m, rows X, Y, Z, H, F, I, D, GV (k = 8) and with the rates dX,\n"
"dY, dZ, dH, dF, dI, dD (k = 15); nT, nT/yr, degrees, degrees/yr. ned, ecef: writable\n"
"buffers (n, 3): the field vector in the NED frame and in ECEF. rot, eci: None, or a 3 x 3\n"
"rotation matrix (row-major) and a writable buffer (n, 3) for rot @ (ECEF vector), e.g. the\n"
"vector in ECI at one epoch. The GIL is released while it runs.");

static PyObject *
wmm_elements(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *objs[13];
    double e2;
    int rates;
    Py_ssize_t first;
    static const char *names[13] = {"b", "dt", "sphi", "cphi", "slam", "clam", "lat_deg",
                                    "lon_deg", "scal", "ned", "ecef", "rot", "eci"};
    if (!PyArg_ParseTuple(args, "OOOOOOOOdpnOOOOO:wmm_elements", &objs[0], &objs[1],
                          &objs[2], &objs[3], &objs[4], &objs[5], &objs[6], &objs[7], &e2,
                          &rates, &first, &objs[8], &objs[9], &objs[10], &objs[11], &objs[12]))
        return NULL;
    Py_buffer v[13];
    int got[13] = {0};
    PyObject *result = NULL;
    const int with_dt = objs[1] != Py_None, with_rot = objs[11] != Py_None;
    if (with_rot != (objs[12] != Py_None)) {
        PyErr_SetString(PyExc_ValueError, "give both rot and eci, or neither");
        return NULL;
    }
    for (int j = 0; j < 13; j++) {
        if ((j == 1 && !with_dt) || (j >= 11 && !with_rot))
            continue;
        if (get_f64(objs[j], &v[j], j >= 8 && j != 11, names[j]) < 0)
            goto done;
        got[j] = 1;
    }
    const Py_ssize_t m = v[2].len / 8;
    for (int j = 3; j < 8; j++)
        if (v[j].len != v[2].len) {
            PyErr_Format(PyExc_ValueError, "%s has %zd values, sphi has %zd", names[j],
                         v[j].len / 8, m);
            goto done;
        }
    if (with_dt && v[1].len != v[2].len) {
        PyErr_Format(PyExc_ValueError, "dt has %zd values, sphi has %zd", v[1].len / 8, m);
        goto done;
    }
    const Py_ssize_t nb = v[0].len / 8;
    if (!(nb == 3 * m || nb == 6 * m) || ((with_dt || rates) && nb != 6 * m)) {
        PyErr_Format(PyExc_ValueError, "b must hold 3 m (field) or 6 m (field and secular "
                     "variation; needed with dt or rates) values for m = %zd points; got %zd",
                     m, nb);
        goto done;
    }
    const int k = rates ? WMM_NSCAL : 8;
    const Py_ssize_t n = v[9].len / 8 / 3;
    if (v[9].len / 8 != 3 * n || v[10].len != v[9].len) {
        PyErr_Format(PyExc_ValueError, "ned and ecef must each hold 3 n values; got %zd and %zd",
                     v[9].len / 8, v[10].len / 8);
        goto done;
    }
    if (v[8].len / 8 != (Py_ssize_t)k * n) {
        PyErr_Format(PyExc_ValueError, "scal must hold %d x n = %zd values (%s rates); got %zd",
                     k, (Py_ssize_t)k * n, rates ? "with" : "no", v[8].len / 8);
        goto done;
    }
    if (with_rot && (v[11].len != 9 * 8 || v[12].len != v[9].len)) {
        PyErr_Format(PyExc_ValueError, "rot must hold 9 values and eci 3 n = %zd; got %zd and "
                     "%zd", 3 * n, v[11].len / 8, v[12].len / 8);
        goto done;
    }
    if (first < 0 || first + m > n) {
        PyErr_Format(PyExc_ValueError, "points first..first+m-1 = %zd..%zd are outside the "
                     "outputs' n = %zd", first, first + m - 1, n);
        goto done;
    }
    wmm_el_job job = {m, n, first, rates, e2, v[0].buf, with_dt ? v[1].buf : NULL, v[2].buf,
                      v[3].buf, v[4].buf, v[5].buf, v[6].buf, v[7].buf,
                      with_rot ? v[11].buf : NULL, v[8].buf, v[9].buf, v[10].buf,
                      with_rot ? v[12].buf : NULL};
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < m; i += EL_LANES)
        wmm_el_block(&job, i, m - i < EL_LANES ? (int)(m - i) : EL_LANES);
    Py_END_ALLOW_THREADS
    result = Py_NewRef(Py_None);
done:
    for (int j = 0; j < 13; j++)
        if (got[j])
            PyBuffer_Release(&v[j]);
    return result;
}

/* -------------------------------------------------------------- spherical-harmonic gravity
 *
 * Reference: the V/W recursion of Cunningham (1970) as given by Montenbruck & Gill, Satellite
 * Orbits (2000), sec. 3.2.4-3.2.5, eqs. 3.29-3.33, for fully normalised coefficients (the
 * normalised recursion coefficients are those of the standard forward-column recursion,
 * Holmes & Featherstone 2002, eqs. 11-12). The derivation, the coefficient tables and the
 * numpy implementation (the fallback) are in envcore/gravity/_harmonics.py; this kernel
 * evaluates the same sums in the same order. With the positions divided by the reference
 * radius R and rho = 1/r^2:
 *
 *   Z(0, 0) = 1/r,  Z(m, m) = c_m (x + i y) rho Z(m-1, m-1)       (sectoral, complex)
 *   Z(n, m) = Z(m, m) L(n, m),  L(m, m) = 1,  L(m+1, m) = a(m+1, m) z rho,
 *   L(n, m) = a(n, m) z rho L(n-1, m) - b(n, m) rho L(n-2, m)      (real, per column m)
 *
 * Per column k the kernel sums fixed coefficients times L(j, k) over the rows j (the real and
 * imaginary parts of A, B, Cz and optionally U of M&G eq. 3.33, with the normalisation ratios
 * folded in), multiplies the sums by Z(k, k) and accumulates them. Only x, y, z and r appear
 * (no latitude, no 1/cos(phi)): no singularity at the poles or on the axis. The acceleration
 * is GM/R^2 (Re(A + B), Im(A - B), Re(Cz)), the potential GM/R Re(U).
 *
 * Points go in blocks of `lanes`: every step is a short loop over the lanes, which the
 * compiler vectorises; the column recursion and its sums are fused in one loop, so a block's
 * rows stay in registers or L1 while the coefficient table streams once per block. 16 lanes
 * by default (the accumulators in L1: the loop is bound by its stores); on x86-64 with
 * AVX-512, 8 lanes in one 512-bit register each, which keeps the accumulators in registers
 * (1.2-1.3x faster here). No FMA (-ffp-contract=off): every version gives the same bits.
 */

#define SH_NSUM_MAX 8                 /* A, B, Cz (real, imaginary) and U */
#define SH_MAX_LANES 16
#define SH_LANES 16                   /* baseline and AVX2 */
#define SH_LANES_WIDE 8               /* AVX-512 */
#define SH_LANE for (int i = 0; i < lanes; i++)
#if defined(__GNUC__)
#define SH_INLINE static inline __attribute__((always_inline))
#define SH_UNROLL _Pragma("GCC unroll 8")
#else
#define SH_INLINE static inline
#define SH_UNROLL
#endif
#if defined(ENVCORE_CLONES_ON)
#define SH_WIDE 1
#define SH_WIDE_TARGET __attribute__((target("avx512f")))
#else
#define SH_WIDE 0
#endif

typedef struct {
    int kcols;
    Py_ssize_t npts;
    const double *tab;        /* per column k, rows j = k..jrows-1: a(j,k), b(j,k), nsum sums */
    const Py_ssize_t *coff;   /* first row of column k in tab */
    const int *jend;          /* rows j >= jend[k] of column k have only zero sum coefficients */
    const double *sect;       /* sectoral factors c_k */
    double radius, gm_r2, gm_r;
    const double *r;          /* [point][3], metres */
    double *acc, *pot;        /* [point][3] m/s^2; [point] m^2/s^2 or NULL */
} sh_job;

SH_INLINE void
sh_block(const sh_job *job, Py_ssize_t first, int count, const int nsum, const int lanes)
{
    const int half = nsum / 2, w = 2 + nsum;
    double zr[SH_MAX_LANES], q[SH_MAX_LANES], xr[SH_MAX_LANES], yr[SH_MAX_LANES];
    double zre[SH_MAX_LANES], zim[SH_MAX_LANES], l0[SH_MAX_LANES], l1[SH_MAX_LANES];
    double t[SH_NSUM_MAX][SH_MAX_LANES];
    double sre[SH_NSUM_MAX / 2][SH_MAX_LANES], sim[SH_NSUM_MAX / 2][SH_MAX_LANES];

    SH_LANE {                                         /* the last block repeats its last point */
        const Py_ssize_t p = first + (i < count ? i : count - 1);
        const double x = job->r[3 * p] / job->radius, y = job->r[3 * p + 1] / job->radius;
        const double z = job->r[3 * p + 2] / job->radius;
        const double rho = 1.0 / (x * x + y * y + z * z);
        zr[i] = z * rho;
        q[i] = rho;
        xr[i] = x * rho;
        yr[i] = y * rho;
        zre[i] = sqrt(rho);                           /* Z(0, 0) = 1/r */
        zim[i] = 0.0;
        l0[i] = l1[i] = 0.0;
    }
    for (int s = 0; s < half; s++)
        SH_LANE sre[s][i] = sim[s][i] = 0.0;
    for (int k = 0; k < job->kcols; k++) {
        const double *row = job->tab + (size_t)job->coff[k] * w;       /* row j = k */
        const int je = job->jend[k];
        if (k > 0) {                                  /* Z(k, k) = c_k (x + i y) rho Z(k-1, k-1) */
            const double c = job->sect[k];
            SH_LANE {
                const double re = zre[i] * xr[i] - zim[i] * yr[i];
                const double im = zre[i] * yr[i] + zim[i] * xr[i];
                zre[i] = c * re;
                zim[i] = c * im;
            }
        }
        for (int s = 0; s < nsum; s++)                /* L(k, k) = 1 */
            SH_LANE t[s][i] = row[2 + s];
        if (k + 1 < je) {                             /* L(k+1, k) = a z rho */
            row += w;
            const double a1 = row[0];
            SH_LANE {
                l0[i] = 1.0;
                l1[i] = a1 * zr[i];
            }
            for (int s = 0; s < nsum; s++) {
                const double cs = row[2 + s];
                SH_LANE t[s][i] += cs * l1[i];
            }
        }
        for (int j = k + 2; j < je; j++) {            /* L(j, k), fused with the sums */
            row += w;
            const double aj = row[0], bj = row[1];
            SH_LANE {
                const double l2 = aj * zr[i] * l1[i] - bj * q[i] * l0[i];
                l0[i] = l1[i];
                l1[i] = l2;
                SH_UNROLL
                for (int s = 0; s < nsum; s++)
                    t[s][i] += row[2 + s] * l2;
            }
        }
        for (int s = 0; s < half; s++)                /* (sums) x Z(k, k) */
            SH_LANE {
                sre[s][i] += t[s][i] * zre[i] - t[s + half][i] * zim[i];
                sim[s][i] += t[s][i] * zim[i] + t[s + half][i] * zre[i];
            }
    }
    for (int i = 0; i < count; i++) {
        const Py_ssize_t p = first + i;
        job->acc[3 * p] = job->gm_r2 * (sre[0][i] + sre[1][i]);
        job->acc[3 * p + 1] = job->gm_r2 * (sim[0][i] - sim[1][i]);
        job->acc[3 * p + 2] = job->gm_r2 * sre[2][i];
        if (nsum == 8)
            job->pot[p] = job->gm_r * sre[3][i];
    }
}

typedef void (*sh_block_fn)(const sh_job *, Py_ssize_t, int);

ENVCORE_CLONES static void
sh_block_acc(const sh_job *job, Py_ssize_t first, int count)
{
    sh_block(job, first, count, 6, SH_LANES);
}

ENVCORE_CLONES static void
sh_block_pot(const sh_job *job, Py_ssize_t first, int count)
{
    sh_block(job, first, count, 8, SH_LANES);
}

#if SH_WIDE
SH_WIDE_TARGET static void
sh_block_acc_wide(const sh_job *job, Py_ssize_t first, int count)
{
    sh_block(job, first, count, 6, SH_LANES_WIDE);
}

SH_WIDE_TARGET static void
sh_block_pot_wide(const sh_job *job, Py_ssize_t first, int count)
{
    sh_block(job, first, count, 8, SH_LANES_WIDE);
}
#endif

#if SH_WIDE
static int sh_use_wide;               /* set at import: the CPU and the OS support AVX-512 */
#endif

static void
sh_run(const sh_job *job)
{
    sh_block_fn block = job->pot ? sh_block_pot : sh_block_acc;
    int lanes = SH_LANES;
#if SH_WIDE
    if (sh_use_wide) {
        block = job->pot ? sh_block_pot_wide : sh_block_acc_wide;
        lanes = SH_LANES_WIDE;
    }
#endif
    for (Py_ssize_t i = 0; i < job->npts; i += lanes)
        block(job, i, job->npts - i < lanes ? (int)(job->npts - i) : lanes);
}

PyDoc_STRVAR(sh_gravity_doc,
"sh_gravity(table, sect, jrows, kcols, radius_m, gm_m3_s2, r_m, acc, pot)\n"
"--\n\n"
"Gravitational acceleration (and potential) of a fully normalised spherical-harmonic field\n"
"at points, by the normalised Cunningham recursion (see envcore/gravity/_harmonics.py).\n\n"
"table: float64 buffer holding, for each column k = 0..kcols-1 and row j = k..jrows-1 in\n"
"that order, the recursion coefficients a(j, k), b(j, k) and the nsum sum coefficients (6:\n"
"A, B, Cz real then imaginary parts; 8: A, B, Cz, U real then imaginary parts): kcols *\n"
"(2 jrows - kcols + 1) / 2 rows of 2 + nsum values. sect: the kcols sectoral factors.\n"
"r_m: float64 buffer of 3 n ECEF coordinates (m); acc: writable float64 buffer of 3 n\n"
"values (m/s^2, ECEF); pot: writable float64 buffer of n values (m^2/s^2; nsum = 8) or None\n"
"(nsum = 6). The GIL is released while it runs.");

static PyObject *
sh_gravity(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *objs[5];
    int jrows, kcols;
    double radius, gm;
    static const char *names[5] = {"table", "sect", "r_m", "acc", "pot"};
    if (!PyArg_ParseTuple(args, "OOiiddOOO:sh_gravity", &objs[0], &objs[1], &jrows, &kcols,
                          &radius, &gm, &objs[2], &objs[3], &objs[4]))
        return NULL;
    if (kcols < 1 || jrows < kcols) {
        PyErr_Format(PyExc_ValueError, "need 1 <= kcols <= jrows; got kcols = %d, jrows = %d",
                     kcols, jrows);
        return NULL;
    }
    if (!(radius > 0.0) || !isfinite(radius) || !isfinite(gm)) {
        PyErr_SetString(PyExc_ValueError, "radius_m must be positive and gm_m3_s2 finite");
        return NULL;
    }
    const int with_pot = objs[4] != Py_None, nbuf = with_pot ? 5 : 4;
    const int nsum = with_pot ? 8 : 6, w = 2 + nsum;
    Py_buffer v[5];
    int got = 0;
    PyObject *result = NULL;
    Py_ssize_t *coff = NULL;
    int *jend = NULL;
    for (; got < nbuf; got++)
        if (get_f64(objs[got], &v[got], got >= 3, names[got]) < 0)
            goto done;
    const Py_ssize_t nrows = (Py_ssize_t)kcols * (2 * (Py_ssize_t)jrows - kcols + 1) / 2;
    if (v[0].len / 8 != nrows * w) {
        PyErr_Format(PyExc_ValueError, "table must hold %zd rows of %d values (jrows = %d, "
                     "kcols = %d, %s); got %zd values", nrows, w, jrows, kcols,
                     with_pot ? "with pot" : "pot = None", v[0].len / 8);
        goto done;
    }
    if (v[1].len / 8 != kcols) {
        PyErr_Format(PyExc_ValueError, "sect must hold kcols = %d values; got %zd", kcols,
                     v[1].len / 8);
        goto done;
    }
    const Py_ssize_t npts = v[2].len / 8 / 3;
    if (v[2].len / 8 != 3 * npts) {
        PyErr_Format(PyExc_ValueError, "r_m must hold 3 n values; got %zd", v[2].len / 8);
        goto done;
    }
    if (v[3].len != v[2].len) {
        PyErr_Format(PyExc_ValueError, "acc must hold 3 n = %zd values; got %zd", 3 * npts,
                     v[3].len / 8);
        goto done;
    }
    if (with_pot && v[4].len / 8 != npts) {
        PyErr_Format(PyExc_ValueError, "pot must hold n = %zd values; got %zd", npts,
                     v[4].len / 8);
        goto done;
    }
    coff = PyMem_Malloc(sizeof(Py_ssize_t) * (size_t)kcols);
    jend = PyMem_Malloc(sizeof(int) * (size_t)kcols);
    if (coff == NULL || jend == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    /* Column offsets, and per column the row after its last non-zero sum coefficient: the
     * rows past it add exact zeros (e.g. the high columns of an order-truncated field). */
    const double *tab = v[0].buf;
    Py_ssize_t off = 0;
    for (int k = 0; k < kcols; k++) {
        coff[k] = off;
        jend[k] = k + 1;
        for (int j = k; j < jrows; j++)
            for (int s = 0; s < nsum; s++)
                if (tab[(size_t)(off + j - k) * w + 2 + s] != 0.0)
                    jend[k] = j + 1;
        off += jrows - k;
    }
    sh_job job = {kcols, npts, tab, coff, jend, v[1].buf, radius, gm / (radius * radius),
                  gm / radius, v[2].buf, v[3].buf, with_pot ? v[4].buf : NULL};
    Py_BEGIN_ALLOW_THREADS
    sh_run(&job);
    Py_END_ALLOW_THREADS
    result = Py_NewRef(Py_None);
done:
    PyMem_Free(coff);
    PyMem_Free(jend);
    for (int j = 0; j < got; j++)
        PyBuffer_Release(&v[j]);
    return result;
}

/* ------------------------------------------------------------ JPL ephemeris Chebyshev series
 *
 * Reference: the JPL planetary ephemeris format (Standish 1998, JPL IOM 312.F-98-048, and the
 * layout of the arrays read by jplephem, B. Rhodes): a body's coordinates are, in granule i
 * (days [t0 + i span, t0 + (i + 1) span)), Chebyshev series of degree ncoef - 1 in the
 * normalised time s = 2 (t - t0 - i span) / span - 1 in [-1, 1]:
 *     x_a(t) = sum_k c[i][a][k] T_k(s),   dx_a/dt = (2 / span) sum_k c[i][a][k] T'_k(s),
 *     T_0 = 1, T_1 = s, T_k = 2 s T_(k-1) - T_(k-2),
 *     T'_0 = 0, T'_1 = 1, T'_k = 2 s T'_(k-1) - T'_(k-2) + 2 T_(k-1).
 * The time t arrives as two parts (tdb1 + tdb2): the granule offset is formed as
 * ((tdb1 - t0) - i span) + tdb2, which is exact but for the last addition when tdb1 and t0 are
 * whole or half days, so the normalised time keeps the precision of tdb2 (about 1e-15 day).
 * An epoch at or beyond the end of the last granule uses the last one (as jplephem does), one
 * before the first (or NaN) the first; the caller checks the span. The numpy fallback (envcore/ephemeris/jpl.py, _cheb_numpy) computes
 * the same operations. */

#define CHEB_MAX_COEF 64

typedef struct {
    Py_ssize_t n, nsets;
    int ncoef;
    double t0, span, scale, vscale, factor;
    const double *coef, *tdb1, *tdb2, *add, *add_v;
    double *out, *vel;
} cheb_job;

static void
cheb_run(const cheb_job *job)
{
    const int nc = job->ncoef;
    const double span = job->span, last = (double)(job->nsets - 1);
    double T[CHEB_MAX_COEF], dT[CHEB_MAX_COEF];
    for (Py_ssize_t i = 0; i < job->n; i++) {
        const double w = job->tdb1[i] - job->t0;
        double g = floor((w + job->tdb2[i]) / span);
        g = g > last ? last : g;
        g = g >= 0.0 ? g : 0.0;                 /* also NaN: no read outside the table */
        const double s = 2.0 * ((w - g * span) + job->tdb2[i]) / span - 1.0;
        const double s2 = s + s;
        const double *c = job->coef + (size_t)g * 3 * (size_t)nc;
        T[0] = 1.0;
        T[1] = s;
        for (int k = 2; k < nc; k++)
            T[k] = s2 * T[k - 1] - T[k - 2];
        for (int a = 0; a < 3; a++) {
            const double *ca = c + (size_t)a * nc;
            double sum = 0.0;
            for (int k = 0; k < nc; k++)
                sum += ca[k] * T[k];
            double x = job->scale * sum;
            if (job->add != NULL)
                x += job->factor * job->add[3 * i + a];
            job->out[3 * i + a] = x;
        }
        if (job->vel == NULL)
            continue;
        dT[0] = 0.0;
        dT[1] = 1.0;
        for (int k = 2; k < nc; k++)
            dT[k] = s2 * dT[k - 1] - dT[k - 2] + 2.0 * T[k - 1];
        for (int a = 0; a < 3; a++) {
            const double *ca = c + (size_t)a * nc;
            double sum = 0.0;
            for (int k = 1; k < nc; k++)
                sum += ca[k] * dT[k];
            double x = job->vscale * sum;
            if (job->add_v != NULL)
                x += job->factor * job->add_v[3 * i + a];
            job->vel[3 * i + a] = x;
        }
    }
}

PyDoc_STRVAR(cheb_position_doc,
"cheb_position(coef, ncoef, t0, span, tdb1, tdb2, scale, out, vscale, vel, factor, add,\n"
"              add_v)\n"
"--\n\n"
"Position (and velocity) from a JPL ephemeris Chebyshev series at epochs (see\n"
"envcore/ephemeris/jpl.py).\n\n"
"coef: float64 buffer of nsets * 3 * ncoef coefficients indexed [granule][axis][k] (a\n"
"jplephem coefficient array); t0: start of the first granule (JD); span: granule length\n"
"(days). tdb1, tdb2: float64 buffers of n values (two-part TDB Julian dates). out: writable\n"
"float64 buffer of 3 n values, out[i][a] = scale x_a(t_i) + factor add[i][a] (add may be\n"
"None). vel: None or a writable buffer of 3 n values, vel[i][a] = vscale sum_k c T'_k(s)\n"
"+ factor add_v[i][a] (vscale = scale * 2 / span per day). The GIL is released while it runs.");

static PyObject *
cheb_position(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *objs[7];
    int ncoef;
    double t0, span, scale, vscale, factor;
    static const char *names[7] = {"coef", "tdb1", "tdb2", "out", "vel", "add", "add_v"};
    if (!PyArg_ParseTuple(args, "OiddOOdOdOdOO:cheb_position", &objs[0], &ncoef, &t0, &span,
                          &objs[1], &objs[2], &scale, &objs[3], &vscale, &objs[4], &factor,
                          &objs[5], &objs[6]))
        return NULL;
    if (ncoef < 2 || ncoef > CHEB_MAX_COEF) {
        PyErr_Format(PyExc_ValueError, "ncoef must be within [2, %d]; got %d", CHEB_MAX_COEF,
                     ncoef);
        return NULL;
    }
    if (!(span > 0.0) || !isfinite(span) || !isfinite(t0)) {
        PyErr_SetString(PyExc_ValueError, "span must be positive and t0 finite");
        return NULL;
    }
    Py_buffer v[7];
    int have[7] = {0};
    PyObject *result = NULL;
    for (int j = 0; j < 7; j++) {
        if (j >= 4 && objs[j] == Py_None)
            continue;
        if (get_f64(objs[j], &v[j], j == 3 || j == 4, names[j]) < 0)
            goto done;
        have[j] = 1;
    }
    const Py_ssize_t nsets = v[0].len / 8 / (3 * (Py_ssize_t)ncoef);
    if (nsets < 1 || v[0].len / 8 != nsets * 3 * ncoef) {
        PyErr_Format(PyExc_ValueError, "coef must hold nsets * 3 * ncoef values (ncoef = %d); "
                     "got %zd", ncoef, v[0].len / 8);
        goto done;
    }
    const Py_ssize_t n = v[1].len / 8;
    if (v[2].len != v[1].len) {
        PyErr_Format(PyExc_ValueError, "tdb2 must hold n = %zd values like tdb1; got %zd", n,
                     v[2].len / 8);
        goto done;
    }
    for (int j = 3; j < 7; j++)
        if (have[j] && v[j].len / 8 != 3 * n) {
            PyErr_Format(PyExc_ValueError, "%s must hold 3 n = %zd values; got %zd", names[j],
                         3 * n, v[j].len / 8);
            goto done;
        }
    if (have[6] && !have[4]) {
        PyErr_SetString(PyExc_ValueError, "add_v needs vel");
        goto done;
    }
    cheb_job job = {n, nsets, ncoef, t0, span, scale, vscale, factor, v[0].buf, v[1].buf,
                    v[2].buf, have[5] ? v[5].buf : NULL, have[6] ? v[6].buf : NULL, v[3].buf,
                    have[4] ? v[4].buf : NULL};
    Py_BEGIN_ALLOW_THREADS
    cheb_run(&job);
    Py_END_ALLOW_THREADS
    result = Py_NewRef(Py_None);
done:
    for (int j = 0; j < 7; j++)
        if (have[j])
            PyBuffer_Release(&v[j]);
    return result;
}

/* ------------------------------------------------- low-precision Sun and Moon (analytic series)
 *
 * Reference: T. C. van Flandern & K. F. Pulkkinen, "Low-precision formulae for planetary
 * positions", ApJS 41, 391 (1979), the series for the geocentric ecliptic longitude, latitude
 * and distance of the Moon and the Sun; the mean obliquity as in envcore/ephemeris/analytic.py
 * (whose program also carries the removal of the principal nutation in longitude); IAU 1976
 * precession to J2000 (Lieske et al. 1977, A&A 58, 1).
 *
 * Each series term is c sin(m . a) or c cos(m . a), with a the fundamental arguments (linear
 * in the days d from J2000.0) and m a vector of small integers. Instead of one sine per term,
 * the kernel evaluates cos and sin of each fundamental argument once and builds every term's
 * angle by angle addition, i.e. complex multiplication:
 *     e^{i (m + n) . a} = e^{i m . a} e^{i n . a},
 *     e^{i (m - n) . a} = e^{i m . a} conj(e^{i n . a}).
 * The program (which slots to multiply, which slot feeds which series with which coefficient)
 * is built once in Python from the published term tables (analytic._Plan); the numpy fallback
 * (_Plan.evaluate_numpy) runs the same program. Slots 0..nargs-1 hold e^{i a_j}; slot
 * nargs + k is made by op k from two earlier slots.
 *
 * The few sines and cosines (fundamental arguments, longitude, latitude, obliquity, the three
 * precession angles) are evaluated from angles in revolutions: r - floor(r), the nearest
 * quarter turn q/4 taken out exactly, and the Taylor series of sin and cos on the remaining
 * |x| <= pi/4 to x^15 and x^16 (truncation below 5e-17), then the quarter-turn rotation. This
 * has no branch, so the blocks of VFP_LANES epochs vectorise; its error is a few 1e-16, the
 * level of the libm functions the numpy fallback calls. Blocks of 16 epochs (two AVX-512
 * vectors per step) measured 1.3-1.5x faster than 8 here; the slots of a block (~100 complex
 * values per epoch for the Moon) stay in L1 cache.
 *
 * Series: 0 longitude (arcsec, added to the base mean longitude), 1 longitude rate with V&P's
 * T (arcsec per century from 1900), 2 latitude (arcsec), 3 distance (in units of unit_m). */

#define VFP_MAX_SLOTS 1024
#define VFP_NSERIES 4
#define VFP_REV_PER_ARCSEC (1.0 / 1296000.0)
#ifndef VFP_LANES
#define VFP_LANES 16
#endif
#define VLANE for (int j = 0; j < VFP_LANES; j++)

typedef struct {
    int nargs, nops, nacc, base;
    Py_ssize_t n;
    double unit;
    const double *a0, *a1, *consts;
    const int *ops;                 /* [op][p, q, conjugate q] */
    const int *acc_slot, *acc_series, *acc_imag;
    const double *acc_coef;
    const double *days;
    double *out;
    double *zr, *zi;                /* scratch: [slot][lane] */
} vfp_job;

#if defined(__GNUC__)
#define VFP_INLINE static inline __attribute__((always_inline))
#else
#define VFP_INLINE static inline
#endif

/* sin and cos of 2 pi r over the lanes (r in revolutions, any finite value); always inlined,
 * so that it is compiled (and vectorised) for each target of vfp_block. */
VFP_INLINE void
sincos_rev(const double *restrict r, double *restrict s, double *restrict c)
{
    VLANE {
        double x = r[j] - floor(r[j]);                      /* [0, 1) */
        double q = floor(4.0 * x + 0.5);                    /* nearest quarter: 0..4 */
        double f = (x - 0.25 * q) * 6.283185307179586;      /* [-pi/4, pi/4] */
        double f2 = f * f;
        double sp = f + f * f2 * (-1.0 / 6.0 + f2 * (1.0 / 120.0 + f2 * (-1.0 / 5040.0
                    + f2 * (1.0 / 362880.0 + f2 * (-1.0 / 39916800.0 + f2 * (1.0 / 6227020800.0
                    + f2 * (-1.0 / 1307674368000.0)))))));
        double cp = 1.0 + f2 * (-0.5 + f2 * (1.0 / 24.0 + f2 * (-1.0 / 720.0
                    + f2 * (1.0 / 40320.0 + f2 * (-1.0 / 3628800.0 + f2 * (1.0 / 479001600.0
                    + f2 * (-1.0 / 87178291200.0 + f2 * (1.0 / 20922789888000.0))))))));
        double qm = q - 4.0 * floor(0.25 * q);              /* quarter turns mod 4 */
        double odd = qm - 2.0 * floor(0.5 * qm);            /* 1 for q = 1, 3 */
        double ss = odd != 0.0 ? cp : sp;                   /* sin(f + q pi/2) */
        double cc = odd != 0.0 ? sp : cp;
        s[j] = qm >= 2.0 ? -ss : ss;
        c[j] = (qm == 1.0 || qm == 2.0) ? -cc : cc;
    }
}

/* One slot from two (restrict: the new slot is distinct from its sources; the sources may be
 * the same slot, which is only read): o = p q, or p conj(q). */
VFP_INLINE void
cmul_lanes(double *restrict or_, double *restrict oi, const double *restrict pr,
           const double *restrict pi, const double *restrict qr, const double *restrict qi,
           int conj)
{
    if (conj) {
        VLANE {
            or_[j] = pr[j] * qr[j] + pi[j] * qi[j];
            oi[j] = pi[j] * qr[j] - pr[j] * qi[j];
        }
    } else {
        VLANE {
            or_[j] = pr[j] * qr[j] - pi[j] * qi[j];
            oi[j] = pi[j] * qr[j] + pr[j] * qi[j];
        }
    }
}

ENVCORE_CLONES static void
vfp_block(const vfp_job *job, Py_ssize_t first, int count)
{
    double d[VFP_LANES], rev[VFP_LANES], rb[VFP_LANES], S[VFP_NSERIES][VFP_LANES];
    double *zr = job->zr, *zi = job->zi;
    VLANE d[j] = job->days[first + (j < count ? j : count - 1)];
    for (int a = 0; a < job->nargs; a++) {
        VLANE {
            double r = job->a0[a] + d[j] * job->a1[a];
            rev[j] = r - floor(r);
        }
        if (a == job->base)
            VLANE rb[j] = rev[j];
        sincos_rev(rev, zi + (size_t)a * VFP_LANES, zr + (size_t)a * VFP_LANES);
    }
    for (int k = 0; k < job->nops; k++) {
        const int *op = job->ops + 3 * k;
        cmul_lanes(zr + (size_t)(job->nargs + k) * VFP_LANES,
                   zi + (size_t)(job->nargs + k) * VFP_LANES, zr + (size_t)op[0] * VFP_LANES,
                   zi + (size_t)op[0] * VFP_LANES, zr + (size_t)op[1] * VFP_LANES,
                   zi + (size_t)op[1] * VFP_LANES, op[2]);
    }
    for (int s = 0; s < VFP_NSERIES; s++)
        VLANE S[s][j] = job->consts[s];
    for (int e = 0; e < job->nacc; e++) {
        const double *z = (job->acc_imag[e] ? zi : zr) + (size_t)job->acc_slot[e] * VFP_LANES;
        double *restrict sum = S[job->acc_series[e]];
        const double cf = job->acc_coef[e];
        VLANE sum[j] += cf * z[j];
    }
    /* Geometry, as analytic._direct: ecliptic of date -> mean equator of date (mean obliquity
     * eps = 84428" - 47" T, T centuries from 1900) -> J2000 by P^T = R3(zeta) R2(-theta) R3(z),
     * Lieske et al. 1977: zeta = 2306.2181" t + 0.30188" t^2 + 0.017998" t^3, z = 2306.2181" t
     * + 1.09468" t^2 + 0.018203" t^3, theta = 2004.3109" t - 0.42665" t^2 - 0.041833" t^3. */
    double lon[VFP_LANES], lat[VFP_LANES], eps[VFP_LANES];
    double zeta[VFP_LANES], zz[VFP_LANES], th[VFP_LANES];
    double sl[VFP_LANES], cl[VFP_LANES], sb[VFP_LANES], cb[VFP_LANES];
    double se[VFP_LANES], ce[VFP_LANES], sq[VFP_LANES], cq[VFP_LANES];
    double sz[VFP_LANES], cz[VFP_LANES], st[VFP_LANES], ct[VFP_LANES];
    VLANE {
        double tc = d[j] / 36525.0, t1900 = tc + 1.0;
        lon[j] = rb[j] + (S[0][j] + t1900 * S[1][j]) * VFP_REV_PER_ARCSEC;
        lat[j] = S[2][j] * VFP_REV_PER_ARCSEC;
        eps[j] = (84428.0 - 47.0 * t1900) * VFP_REV_PER_ARCSEC;
        zeta[j] = (2306.2181 + (0.30188 + 0.017998 * tc) * tc) * tc * VFP_REV_PER_ARCSEC;
        zz[j] = (2306.2181 + (1.09468 + 0.018203 * tc) * tc) * tc * VFP_REV_PER_ARCSEC;
        th[j] = (2004.3109 - (0.42665 + 0.041833 * tc) * tc) * tc * VFP_REV_PER_ARCSEC;
    }
    sincos_rev(lon, sl, cl);
    sincos_rev(lat, sb, cb);
    sincos_rev(eps, se, ce);
    sincos_rev(zeta, sq, cq);
    sincos_rev(zz, sz, cz);
    sincos_rev(th, st, ct);
    double ox[VFP_LANES], oy[VFP_LANES], oz[VFP_LANES];
    VLANE {
        double dist = S[3][j] * job->unit;
        double xe = cb[j] * cl[j], ye = cb[j] * sl[j], ze = sb[j];
        double x = xe * dist, y = (ce[j] * ye - se[j] * ze) * dist;
        double w = (se[j] * ye + ce[j] * ze) * dist;
        double x1 = cz[j] * x + sz[j] * y, y1 = -sz[j] * x + cz[j] * y;
        double x2 = ct[j] * x1 + st[j] * w, w2 = -st[j] * x1 + ct[j] * w;
        ox[j] = cq[j] * x2 + sq[j] * y1;
        oy[j] = -sq[j] * x2 + cq[j] * y1;
        oz[j] = w2;
    }
    for (int j = 0; j < count; j++) {
        job->out[3 * (first + j)] = ox[j];
        job->out[3 * (first + j) + 1] = oy[j];
        job->out[3 * (first + j) + 2] = oz[j];
    }
}

PyDoc_STRVAR(vfp_position_doc,
"vfp_position(a0, a1, ops, acc, consts, base, unit_m, days, out)\n"
"--\n\n"
"Geocentric position (m, J2000 mean equator ~ GCRS) of the Sun or the Moon from the van\n"
"Flandern & Pulkkinen (1979) series, run as the angle-addition program of\n"
"envcore/ephemeris/analytic.py (_Plan).\n\n"
"a0, a1: float64 buffers of nargs fundamental arguments (revolutions at J2000.0, per day);\n"
"ops: float64 buffer of 3 nops values (p, q, conjugate): slot nargs + k = slot p * slot q\n"
"(or * conj(slot q)); acc: float64 buffer of 4 nacc values (slot, series 0..3, part 0 = cos\n"
"/ 1 = sin, coefficient); consts: the 4 series' constants; base: the argument that is the\n"
"mean longitude; unit_m: metres per distance unit. days: float64 buffer of n TT days from\n"
"J2000.0; out: writable float64 buffer of 3 n values. The GIL is released while it runs.");

static PyObject *
vfp_position(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *objs[7];
    int base;
    double unit;
    static const char *names[7] = {"a0", "a1", "ops", "acc", "consts", "days", "out"};
    if (!PyArg_ParseTuple(args, "OOOOOidOO:vfp_position", &objs[0], &objs[1], &objs[2],
                          &objs[3], &objs[4], &base, &unit, &objs[5], &objs[6]))
        return NULL;
    Py_buffer v[7];
    int got = 0;
    PyObject *result = NULL;
    int *ints = NULL;
    double *scratch = NULL, *coef = NULL;
    for (; got < 7; got++)
        if (get_f64(objs[got], &v[got], got == 6, names[got]) < 0)
            goto done;
    const Py_ssize_t nargs = v[0].len / 8, nops = v[2].len / 8 / 3, nacc = v[3].len / 8 / 4;
    const Py_ssize_t nslots = nargs + nops, n = v[5].len / 8;
    if (nargs < 1 || v[1].len != v[0].len || base < 0 || base >= nargs) {
        PyErr_SetString(PyExc_ValueError, "a0 and a1 must hold the same nargs >= 1 values and "
                        "0 <= base < nargs");
        goto done;
    }
    if (v[2].len / 8 != 3 * nops || v[3].len / 8 != 4 * nacc || v[4].len / 8 != VFP_NSERIES
        || nslots > VFP_MAX_SLOTS) {
        PyErr_Format(PyExc_ValueError, "ops must hold 3 values per op, acc 4 per entry, consts "
                     "%d values, and nargs + nops <= %d", VFP_NSERIES, VFP_MAX_SLOTS);
        goto done;
    }
    if (v[6].len / 8 != 3 * n) {
        PyErr_Format(PyExc_ValueError, "out must hold 3 n = %zd values; got %zd", 3 * n,
                     v[6].len / 8);
        goto done;
    }
    ints = PyMem_Malloc(sizeof(int) * (size_t)(3 * nops + 3 * nacc + 1));
    scratch = PyMem_Malloc(sizeof(double) * (size_t)(2 * nslots * VFP_LANES));
    coef = PyMem_Malloc(sizeof(double) * (size_t)(nacc + 1));
    if (ints == NULL || scratch == NULL || coef == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    const double *opv = v[2].buf, *accv = v[3].buf;
    for (Py_ssize_t k = 0; k < nops; k++) {
        for (int e = 0; e < 3; e++) {
            double x = opv[3 * k + e];
            double hi = e < 2 ? (double)(nargs + k) : 2.0;   /* sources precede the slot */
            if (!(x >= 0.0 && x < hi) || x != floor(x)) {
                PyErr_Format(PyExc_ValueError, "ops[%zd] must name two earlier slots and a "
                             "0/1 conjugate flag", k);
                goto done;
            }
            ints[3 * k + e] = (int)x;
        }
    }
    int *slot = ints + 3 * nops, *series = slot + nacc, *imag = series + nacc;
    for (Py_ssize_t e = 0; e < nacc; e++) {
        double sl_ = accv[4 * e], se_ = accv[4 * e + 1], im_ = accv[4 * e + 2];
        if (!(sl_ >= 0.0 && sl_ < (double)nslots) || sl_ != floor(sl_)
            || !(se_ >= 0.0 && se_ < VFP_NSERIES) || se_ != floor(se_)
            || !(im_ == 0.0 || im_ == 1.0)) {
            PyErr_Format(PyExc_ValueError, "acc[%zd] must name a slot, a series 0..%d and a "
                         "0/1 part", e, VFP_NSERIES - 1);
            goto done;
        }
        slot[e] = (int)sl_;
        series[e] = (int)se_;
        imag[e] = (int)im_;
        coef[e] = accv[4 * e + 3];
    }
    vfp_job job = {(int)nargs, (int)nops, (int)nacc, base, n, unit, v[0].buf, v[1].buf,
                   v[4].buf, ints, slot, series, imag, coef, v[5].buf, v[6].buf, scratch,
                   scratch + nslots * VFP_LANES};
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i += VFP_LANES)
        vfp_block(&job, i, n - i < VFP_LANES ? (int)(n - i) : VFP_LANES);
    Py_END_ALLOW_THREADS
    result = Py_NewRef(Py_None);
done:
    PyMem_Free(ints);
    PyMem_Free(scratch);
    PyMem_Free(coef);
    for (int j = 0; j < got; j++)
        PyBuffer_Release(&v[j]);
    return result;
}

/* --------------------------------------------------------------------------------- module */

static PyMethodDef methods[] = {
    {"wmm_synthesis", wmm_synthesis, METH_VARARGS, wmm_synthesis_doc},
    {"wmm_elements", wmm_elements, METH_VARARGS, wmm_elements_doc},
    {"sh_gravity", sh_gravity, METH_VARARGS, sh_gravity_doc},
    {"cheb_position", cheb_position, METH_VARARGS, cheb_position_doc},
    {"vfp_position", vfp_position, METH_VARARGS, vfp_position_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "envcore._ckernels",
    "Compiled kernels for envcore's hot paths (C99, buffer protocol, GIL released); each has a "
    "numpy fallback. See envcore/_ckernels.c.",
    -1, methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC
PyInit__ckernels(void)
{
    wmm_tables();
#if SH_WIDE
    __builtin_cpu_init();
    sh_use_wide = __builtin_cpu_supports("avx512f");
#endif
    return PyModule_Create(&module);
}
