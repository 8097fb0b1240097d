/* Polyphase kernel of subdiv's fast engine: the only compiled code.
 *
 * One call applies a precomputed polyphase weight table (the fused mask of
 * one or more subdivision levels, built in Python from unit impulses) to
 * segments of a point buffer:
 *
 *     out[orow + q*P + r, c] = sum_m W[m, r] * X[xb + q + m, c]
 *
 * for every segment (xb, nq, orow), q in [0, nq), r in [0, P), c in [0, d).
 * The Python layer (subdiv.engine.fast) validates everything once; this file
 * still checks every index against the buffer sizes, because a wrong plan
 * must raise, never write out of bounds.
 *
 * Why this layout: consecutive phases r are consecutive output rows, so with
 * the table interleaved like the output (see VSEG) a block of phases is a
 * run of whole vectors of both, and the kernel is loads, FMAs and stores.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define RB 16 /* phase padding of a table row: the widest vector block */
/* Outputs larger than this bypass the cache.  Measured on the development
 * machine (4 MB L2, large shared L3): no gain at 16 MB, 2x at 160 MB. */
#define STREAM_BYTES (32 << 20)

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
/* Runtime dispatch (glibc ifunc) between x86-64-v3 (AVX2+FMA) and baseline
 * x86-64 code; dispatch is by ISA level, not CPU model ("arch=haswell" would
 * test for that exact model and miss newer CPUs),
 * so one build is fast on new machines and still runs on old ones. */
#define SUBDIV_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SUBDIV_CLONES
#endif

#if defined(__GNUC__) || defined(__clang__)
/* Four doubles; the compiler maps it to one AVX register or two SSE2 ones.
 * aligned(8): output rows are only guaranteed 8-byte aligned. */
typedef double v4d __attribute__((vector_size(32), aligned(8)));
#define HAVE_V4D 1
#endif

/* Scalar reference loop: any d, any phase count (used for small stages and
 * for compilers without vector extensions). */
static void segment_scalar(const double *X, Py_ssize_t d, const double *W, Py_ssize_t T,
                           Py_ssize_t P, Py_ssize_t S, Py_ssize_t nq, double *out)
{
    for (Py_ssize_t q = 0; q < nq; q++)
        for (Py_ssize_t r = 0; r < P; r++)
            for (Py_ssize_t c = 0; c < d; c++) {
                double acc = 0.0;
                for (Py_ssize_t m = 0; m < T; m++) acc += W[m * S + r * d + c] * X[(q + m) * d + c];
                out[(q * P + r) * d + c] = acc;
            }
}

#ifdef HAVE_V4D
#if defined(__SSE2__)
#include <emmintrin.h>
/* Output that does not fit in cache is written with non-temporal stores:
 * a normal store first reads the line it writes (for ownership), doubling
 * the memory traffic of a kernel whose floor is one pass over the output.
 * Enabled only for large outputs and 16-byte aligned segments. */
#define PUT4(p, val)                                                                  \
    do {                                                                              \
        const v4d t_ = (val);                                                         \
        if (stream) {                                                                 \
            _mm_stream_pd((p), (__m128d){t_[0], t_[1]});                              \
            _mm_stream_pd((p) + 2, (__m128d){t_[2], t_[3]});                          \
        } else {                                                                      \
            *(v4d *)(p) = t_;                                                         \
        }                                                                             \
    } while (0)
#define FENCE() _mm_sfence()
#else
#define PUT4(p, val) (*(v4d *)(p) = (val))
#define FENCE() ((void)0)
#endif

/* One block of NB consecutive phases for D coordinates, in output layout.
 *
 * The table is interleaved, Wd[m, r*D + c] = W[m, r], so that NB phases of
 * D coordinates are NB*D consecutive doubles of both the table row and the
 * output: the accumulators are the output vectors themselves (no shuffles
 * before the store).  The input point is broadcast as a pattern vector
 * (x0 x1 x0 x1 for D = 2, x0 x1 x2 x0 / x1 x2 x0 x1 / x2 x0 x1 x2 for D = 3).
 * NB*D/4 accumulators stay in registers (8 of the 16 AVX registers). */
#define NACC(D, NB) ((NB) * (D) / 4)
#define NPAT(D) ((D) == 3 ? 3 : 1)
#define VSEG(NAME, D, NB)                                                               \
    SUBDIV_CLONES static void NAME(const double *restrict X, const double *restrict W,  \
                                   Py_ssize_t T, Py_ssize_t P, Py_ssize_t S,            \
                                   Py_ssize_t nq, double *restrict out, int stream)     \
    {                                                                                   \
        for (Py_ssize_t q = 0; q < nq; q++) {                                           \
            for (Py_ssize_t r0 = 0; r0 < P; r0 += (NB)) {                               \
                v4d acc[NACC(D, NB)];                                                   \
                for (int v = 0; v < NACC(D, NB); v++) acc[v] = (v4d){0, 0, 0, 0};       \
                const double *x = X + q * 4 * NPAT(D);                                  \
                const double *w = W + r0 * (D);                                         \
                for (Py_ssize_t m = 0; m < T; m++, x += 4 * NPAT(D), w += S)            \
                    for (int v = 0; v < NACC(D, NB); v++)                               \
                        acc[v] += *(const v4d *)(w + 4 * v) *                           \
                                  *(const v4d *)(x + 4 * (v % NPAT(D)));                \
                double *o = out + (q * P + r0) * (D);                                   \
                if (r0 + (NB) <= P) {                                                   \
                    for (int v = 0; v < NACC(D, NB); v++) PUT4(o + 4 * v, acc[v]);      \
                } else { /* last, partial block: padding phases are not stored */       \
                    double tmp[4 * NACC(D, NB)];                                        \
                    for (int v = 0; v < NACC(D, NB); v++) *(v4d *)(tmp + 4 * v) = acc[v]; \
                    memcpy(o, tmp, sizeof(double) * (size_t)((P - r0) * (D)));          \
                }                                                                       \
            }                                                                           \
        }                                                                               \
    }

VSEG(segment_d1, 1, 16)
VSEG(segment_d2, 2, 16)
VSEG(segment_d3, 3, 8)
VSEG(segment_d4, 4, 8)

/* Pattern vectors of rows [0, rows) of X: 4*NPAT(d) doubles per point. */
static void expand(const double *X, Py_ssize_t d, Py_ssize_t rows, double *pat)
{
    const int np = NPAT(d);
    for (Py_ssize_t j = 0; j < rows; j++)
        for (int k = 0; k < 4 * np; k++) pat[j * 4 * np + k] = X[j * d + k % d];
}
#endif

/* A C-contiguous buffer of 8-byte items: float64 if `integer` is 0, else int64. */
static int get_buffer(PyObject *obj, Py_buffer *view, int writable, int integer, const char *what)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) return -1;
    const char *f = view->format ? view->format : "B";
    if (*f == '<' || *f == '=' || *f == '@') f++;
    int ok = view->itemsize == 8 && (integer ? (strcmp(f, "q") == 0 || strcmp(f, "l") == 0)
                                             : strcmp(f, "d") == 0);
    if (!ok) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous %s buffer", what,
                     integer ? "int64" : "float64");
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

PyDoc_STRVAR(polyphase_doc,
"polyphase(X, d, W, P, segs, out, streaming=True)\n--\n\n"
"out[orow + q*P + r, :] = sum_m W[m, r] * X[xb + q + m, :] for every segment\n"
"(xb, nq, orow) of the int64 array segs (shape (k, 3)).  X and out are\n"
"C-contiguous float64 with d columns; W is the interleaved float64 table\n"
"(T, Ppad*d), W[m, r*d + c] = weight of tap m for phase r, Ppad a multiple\n"
"of 16 and P <= Ppad phases used.  Indices are checked.  With\n"
"streaming, outputs over 32 MB bypass the cache (non-temporal stores).");

static PyObject *polyphase(PyObject *self, PyObject *args)
{
    PyObject *xo, *wo, *so, *oo;
    Py_ssize_t d, P;
    int streaming = 1;
    if (!PyArg_ParseTuple(args, "OnOnOO|p", &xo, &d, &wo, &P, &so, &oo, &streaming)) return NULL;
    if (d < 1 || P < 1) {
        PyErr_SetString(PyExc_ValueError, "polyphase: d and P must be positive");
        return NULL;
    }
    Py_buffer xv, wv, sv, ov;
    if (get_buffer(xo, &xv, 0, 0, "X") < 0) return NULL;
    if (get_buffer(wo, &wv, 0, 0, "W") < 0) { PyBuffer_Release(&xv); return NULL; }
    if (get_buffer(so, &sv, 0, 1, "segs") < 0) { PyBuffer_Release(&xv); PyBuffer_Release(&wv); return NULL; }
    if (get_buffer(oo, &ov, 1, 0, "out") < 0) {
        PyBuffer_Release(&xv); PyBuffer_Release(&wv); PyBuffer_Release(&sv); return NULL;
    }
    PyObject *result = NULL;
    const double *X = (const double *)xv.buf;
    const double *W = (const double *)wv.buf;
    const int64_t *SG = (const int64_t *)sv.buf;
    double *out = (double *)ov.buf;
    Py_ssize_t nx = xv.len / 8, nw = wv.len / 8, ns = sv.len / 8, no = ov.len / 8;
    if (wv.ndim != 2 || wv.shape[1] % (RB * d) != 0 || wv.shape[1] / d < P) {
        PyErr_SetString(PyExc_ValueError, "polyphase: W must have shape (T, Ppad*d), Ppad % 16 == 0, Ppad >= P");
        goto done;
    }
    Py_ssize_t T = wv.shape[0], S = wv.shape[1];
    (void)nw;
    if (ns % 3 != 0 || nx % d != 0 || no % d != 0) {
        PyErr_SetString(PyExc_ValueError, "polyphase: segs must be (k, 3); X and out must have d columns");
        goto done;
    }
    Py_ssize_t rows_x = nx / d, rows_o = no / d, k = ns / 3;
    for (Py_ssize_t s = 0; s < k; s++) {
        int64_t xb = SG[3 * s], nq = SG[3 * s + 1], orow = SG[3 * s + 2];
        if (nq < 0 || xb < 0 || orow < 0 || (nq > 0 && (xb + nq - 1 + T > rows_x || orow + nq * P > rows_o))) {
            PyErr_Format(PyExc_IndexError, "polyphase: segment %zd out of bounds", s);
            goto done;
        }
    }
    /* Stream when the output is far larger than a typical L2 and every
     * 4-double store lands on a 16-byte boundary (d even, base aligned). */
    int stream = streaming && rows_o * d * 8 > STREAM_BYTES;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t s = 0; s < k; s++) {
        int64_t xb = SG[3 * s], nq = SG[3 * s + 1], orow = SG[3 * s + 2];
        const double *xs = X + xb * d;
        double *os = out + orow * d;
        /* Non-temporal stores need 16-byte aligned rows (every block start
         * is, if the segment's is, except a partial last block: memcpy). */
#ifdef HAVE_V4D
        if (d <= 4 && nq > 0) {
            int st = stream && ((uintptr_t)os) % 16 == 0;
            Py_ssize_t rows = nq + T - 1;
            double *pat = (double *)malloc(sizeof(double) * 4 * NPAT(d) * rows);
            if (pat != NULL) {
                expand(xs, d, rows, pat);
                switch (d) {
                case 1: segment_d1(pat, W, T, P, S, nq, os, st); break;
                case 2: segment_d2(pat, W, T, P, S, nq, os, st); break;
                case 3: segment_d3(pat, W, T, P, S, nq, os, st); break;
                default: segment_d4(pat, W, T, P, S, nq, os, st); break;
                }
                free(pat);
                continue;
            }
        }
#endif
        segment_scalar(xs, d, W, T, P, S, nq, os);
    }
#ifdef HAVE_V4D
    if (stream) FENCE();
#endif
    Py_END_ALLOW_THREADS
    result = Py_None;
    Py_INCREF(result);
done:
    PyBuffer_Release(&xv); PyBuffer_Release(&wv); PyBuffer_Release(&sv); PyBuffer_Release(&ov);
    return result;
}

static PyMethodDef methods[] = {
    {"polyphase", polyphase, METH_VARARGS, polyphase_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_kernel",
    "Compiled polyphase kernel of subdiv.engine.fast (see docs/performance.md).", -1, methods,
};

PyMODINIT_FUNC PyInit__kernel(void) { return PyModule_Create(&module); }
