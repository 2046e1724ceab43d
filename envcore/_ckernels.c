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
 *                  geodetic north/east/down frame (the World Magnetic Model), see below.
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

/* On x86-64 with GCC and glibc the block is also compiled for AVX2 and the loader picks the
 * version the CPU runs (target_clones, an ifunc): 1.4-1.5x faster here. AVX2 without FMA:
 * the same IEEE operations lane by lane, so both versions give bit-identical results.
 * Build with -DENVCORE_NO_CLONES to compile the baseline version only. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__GLIBC__) \
    && !defined(ENVCORE_NO_CLONES)
#define ENVCORE_CLONES __attribute__((target_clones("avx2", "default")))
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

/* --------------------------------------------------------------------------------- module */

static PyMethodDef methods[] = {
    {"wmm_synthesis", wmm_synthesis, METH_VARARGS, wmm_synthesis_doc},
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
    return PyModule_Create(&module);
}
