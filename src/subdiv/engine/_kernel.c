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
 * Why this loop order: a weight W[m, r] is loaded once and used for all d
 * coordinates, and consecutive phases r are consecutive output rows, so the
 * r loop vectorises with the input coordinate broadcast.  Outputs are
 * accumulated in a small block on the stack and then stored interleaved.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>

#define RB 16 /* phases per register block */

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
/* Runtime dispatch between AVX2+FMA and baseline x86-64 code (glibc ifunc). */
#define SUBDIV_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SUBDIV_CLONES
#endif

/* One register block of up to RB phases for a fixed coordinate count D. */
#define BLOCK_BODY(D)                                                          \
    do {                                                                       \
        double acc[D][RB];                                                     \
        for (int c = 0; c < (D); c++)                                          \
            for (int k = 0; k < RB; k++) acc[c][k] = 0.0;                      \
        for (Py_ssize_t m = 0; m < T; m++) {                                   \
            const double *w = W + m * Ps + r0;                                  \
            const double *x = xq + m * (D);                                    \
            for (int c = 0; c < (D); c++) {                                    \
                const double xc = x[c];                                        \
                for (int k = 0; k < RB; k++) acc[c][k] += w[k] * xc;           \
            }                                                                  \
        }                                                                      \
        double *o = oq + r0 * (D);                                             \
        for (int k = 0; k < nb; k++)                                           \
            for (int c = 0; c < (D); c++) o[k * (D) + c] = acc[c][k];          \
    } while (0)

#define SEGMENT_FN(NAME, D)                                                    \
    SUBDIV_CLONES static void NAME(const double *X, const double *W,           \
                                   Py_ssize_t T, Py_ssize_t P, Py_ssize_t Ps,  \
                                   Py_ssize_t nq, double *out)                 \
    {                                                                          \
        for (Py_ssize_t q = 0; q < nq; q++) {                                  \
            const double *xq = X + q * (D);                                    \
            double *oq = out + q * P * (D);                                    \
            for (Py_ssize_t r0 = 0; r0 < P; r0 += RB) {                        \
                int nb = (int)(P - r0 < RB ? P - r0 : RB);                     \
                BLOCK_BODY(D);                                                 \
            }                                                                  \
        }                                                                      \
    }

/* The weight table is padded to a multiple of RB phases (zeros), so a
 * full-width block never reads past a row; only nb results are stored. */
SEGMENT_FN(segment_d1, 1)
SEGMENT_FN(segment_d2, 2)
SEGMENT_FN(segment_d3, 3)
SEGMENT_FN(segment_d4, 4)

/* Any other dimension: one coordinate at a time (strided input, still
 * vectorised over phases). */
SUBDIV_CLONES static void segment_any(const double *X, Py_ssize_t d, const double *W, Py_ssize_t T,
                                      Py_ssize_t P, Py_ssize_t Ps, Py_ssize_t nq, double *out)
{
    for (Py_ssize_t q = 0; q < nq; q++) {
        const double *xq = X + q * d;
        double *oq = out + q * P * d;
        for (Py_ssize_t c = 0; c < d; c++) {
            for (Py_ssize_t r0 = 0; r0 < P; r0 += RB) {
                int nb = (int)(P - r0 < RB ? P - r0 : RB);
                double acc[RB];
                for (int k = 0; k < RB; k++) acc[k] = 0.0;
                for (Py_ssize_t m = 0; m < T; m++) {
                    const double *w = W + m * Ps + r0;
                    const double xc = xq[m * d + c];
                    for (int k = 0; k < RB; k++) acc[k] += w[k] * xc;
                }
                for (int k = 0; k < nb; k++) oq[(r0 + k) * d + c] = acc[k];
            }
        }
    }
}

static int get_buffer(PyObject *obj, Py_buffer *view, int writable, const char *what)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) return -1;
    if (view->itemsize != 8 || view->format == NULL ||
        (strcmp(view->format, "d") != 0 && strcmp(view->format, "<d") != 0 &&
         strcmp(view->format, "=d") != 0 && strcmp(view->format, "q") != 0 &&
         strcmp(view->format, "l") != 0 && strcmp(view->format, "<q") != 0 &&
         strcmp(view->format, "<l") != 0)) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous float64/int64 buffer", what);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

PyDoc_STRVAR(polyphase_doc,
"polyphase(X, d, W, P, segs, out)\n--\n\n"
"out[orow + q*P + r, :] = sum_m W[m, r] * X[xb + q + m, :] for every segment\n"
"(xb, nq, orow) of the int64 array segs (shape (k, 3)).  X and out are\n"
"C-contiguous float64 with d columns, W is float64 (T, Ppad) with Ppad a\n"
"multiple of 16 and P <= Ppad phases used.  Indices are checked.");

static PyObject *polyphase(PyObject *self, PyObject *args)
{
    PyObject *xo, *wo, *so, *oo;
    Py_ssize_t d, P;
    if (!PyArg_ParseTuple(args, "OnOnOO", &xo, &d, &wo, &P, &so, &oo)) return NULL;
    if (d < 1 || P < 1) {
        PyErr_SetString(PyExc_ValueError, "polyphase: d and P must be positive");
        return NULL;
    }
    Py_buffer xv, wv, sv, ov;
    if (get_buffer(xo, &xv, 0, "X") < 0) return NULL;
    if (get_buffer(wo, &wv, 0, "W") < 0) { PyBuffer_Release(&xv); return NULL; }
    if (get_buffer(so, &sv, 0, "segs") < 0) { PyBuffer_Release(&xv); PyBuffer_Release(&wv); return NULL; }
    if (get_buffer(oo, &ov, 1, "out") < 0) {
        PyBuffer_Release(&xv); PyBuffer_Release(&wv); PyBuffer_Release(&sv); return NULL;
    }
    PyObject *result = NULL;
    const double *X = (const double *)xv.buf;
    const double *W = (const double *)wv.buf;
    const int64_t *S = (const int64_t *)sv.buf;
    double *out = (double *)ov.buf;
    Py_ssize_t nx = xv.len / 8, nw = wv.len / 8, ns = sv.len / 8, no = ov.len / 8;
    if (wv.ndim != 2 || wv.shape[1] % RB != 0 || wv.shape[1] < P) {
        PyErr_SetString(PyExc_ValueError, "polyphase: W must have shape (T, Ppad), Ppad % 16 == 0, Ppad >= P");
        goto done;
    }
    Py_ssize_t T = wv.shape[0], Ppad = wv.shape[1];
    (void)nw;
    if (ns % 3 != 0 || nx % d != 0 || no % d != 0) {
        PyErr_SetString(PyExc_ValueError, "polyphase: segs must be (k, 3); X and out must have d columns");
        goto done;
    }
    Py_ssize_t rows_x = nx / d, rows_o = no / d, k = ns / 3;
    for (Py_ssize_t s = 0; s < k; s++) {
        int64_t xb = S[3 * s], nq = S[3 * s + 1], orow = S[3 * s + 2];
        if (nq < 0 || xb < 0 || orow < 0 || (nq > 0 && (xb + nq - 1 + T > rows_x || orow + nq * P > rows_o))) {
            PyErr_Format(PyExc_IndexError, "polyphase: segment %zd out of bounds", s);
            goto done;
        }
    }
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t s = 0; s < k; s++) {
        int64_t xb = S[3 * s], nq = S[3 * s + 1], orow = S[3 * s + 2];
        const double *xs = X + xb * d;
        double *os = out + orow * d;
        /* W rows have stride Ppad >= P; a block may compute padding phases
         * (zero weights) but stores only the P real ones. */
        switch (d) {
        case 1: segment_d1(xs, W, T, P, Ppad, nq, os); break;
        case 2: segment_d2(xs, W, T, P, Ppad, nq, os); break;
        case 3: segment_d3(xs, W, T, P, Ppad, nq, os); break;
        case 4: segment_d4(xs, W, T, P, Ppad, nq, os); break;
        default: segment_any(xs, d, W, T, P, Ppad, nq, os); break;
        }
    }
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
