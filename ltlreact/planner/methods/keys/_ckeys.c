/*
 * The key abstraction's search in C: ltlreact.planner.methods.keys._ckeys.
 *
 * explore() and cycle() compute exactly what the numba kernels
 * (_kernels.explore_kernel, _kernels.cycle_kernel) compute, in the same
 * order: the same nodes in the same discovery order, the same edges by
 * source, the same cheapest accepting cycle with the same tie-breaks. They
 * read the flat tables of tables.py through the buffer protocol (array.array
 * or numpy arrays: int64 columns, step_ok one byte or int64 a cell, fars
 * float64) and return array.array('q') columns. Every table is checked at
 * entry (lengths, index ranges, monotone pointers): a malformed one raises
 * ValueError naming the column, never reads out of bounds. Buffers grow with
 * overflow checks (MemoryError); Ctrl-C is honoured every few thousand pops.
 *
 * Plain C99 against the CPython C API: no numpy, no other dependency.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef int64_t i64;

/* costs above this are refused: path sums stay exact in int64 and in float64 */
#define COST_MAX ((i64)1 << 31)
/* d0 and pending above this are refused (compared as float64, like numba) */
#define EXACT_MAX ((i64)1 << 53)
#define KEY_LIMIT ((i64)1 << 62)
/* robots a search may hold: sums over robots of validated columns stay far from overflow */
#define MAX_ROBOTS (1 << 16)
#define SIGNAL_EVERY 4095
#define MAX_BUFS 32

static PyObject *array_type = NULL; /* array.array */

/* ---------------------------------------------------------------- buffers */

typedef struct {
    Py_buffer b[MAX_BUFS];
    int n;
} Bufs;

static void bufs_release(Bufs *bs)
{
    for (int i = 0; i < bs->n; i++)
        PyBuffer_Release(&bs->b[i]);
    bs->n = 0;
}

typedef struct {
    const i64 *p;
    Py_ssize_t len;
} Col;

typedef struct {
    const unsigned char *p8; /* one byte a cell, or */
    const i64 *p64;          /* int64 a cell */
    Py_ssize_t len;
} Flags;

typedef struct {
    const double *p;
    Py_ssize_t len;
} DCol;

/* the element kind of a buffer format: 'i' int64, 'd' float64, 'b' one byte, 0 other */
static int fmt_kind(const char *f, Py_ssize_t itemsize)
{
    if (f == NULL)
        return itemsize == 1 ? 'b' : 0;
    if (*f == '@' || *f == '=' || *f == '<') {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
        if (*f == '<')
            return 0;
#endif
        f++;
    }
    if (f[0] == '\0' || f[1] != '\0')
        return 0;
    switch (f[0]) {
    case 'q':
    case 'l':
        return itemsize == 8 ? 'i' : 0;
    case 'd':
        return itemsize == 8 ? 'd' : 0;
    case '?':
    case 'b':
    case 'B':
    case 'c':
        return itemsize == 1 ? 'b' : 0;
    default:
        return 0;
    }
}

static Py_buffer *get_buf(Bufs *bs, PyObject *obj, const char *name)
{
    if (bs->n >= MAX_BUFS) {
        PyErr_SetString(PyExc_SystemError, "_ckeys: too many buffers");
        return NULL;
    }
    Py_buffer *b = &bs->b[bs->n];
    if (PyObject_GetBuffer(obj, b, PyBUF_FORMAT | PyBUF_C_CONTIGUOUS) < 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError,
                     "%s: expected a C-contiguous buffer (array.array or numpy array), got %.80s",
                     name, Py_TYPE(obj)->tp_name);
        return NULL;
    }
    bs->n++;
    return b;
}

static int get_col(Bufs *bs, PyObject *obj, const char *name, Col *out)
{
    Py_buffer *b = get_buf(bs, obj, name);
    if (b == NULL)
        return -1;
    if (fmt_kind(b->format, b->itemsize) != 'i') {
        PyErr_Format(PyExc_ValueError, "%s: expected int64 elements (format 'q'), got '%s'",
                     name, b->format ? b->format : "B");
        return -1;
    }
    out->p = (const i64 *)b->buf;
    out->len = b->len / 8;
    return 0;
}

static int get_flags(Bufs *bs, PyObject *obj, const char *name, Flags *out)
{
    Py_buffer *b = get_buf(bs, obj, name);
    if (b == NULL)
        return -1;
    int k = fmt_kind(b->format, b->itemsize);
    out->p8 = NULL;
    out->p64 = NULL;
    if (k == 'b') {
        out->p8 = (const unsigned char *)b->buf;
        out->len = b->len;
    } else if (k == 'i') {
        out->p64 = (const i64 *)b->buf;
        out->len = b->len / 8;
    } else {
        PyErr_Format(PyExc_ValueError, "%s: expected bytes or int64 elements, got '%s'", name,
                     b->format ? b->format : "B");
        return -1;
    }
    return 0;
}

static int get_dcol(Bufs *bs, PyObject *obj, const char *name, DCol *out)
{
    Py_buffer *b = get_buf(bs, obj, name);
    if (b == NULL)
        return -1;
    if (fmt_kind(b->format, b->itemsize) != 'd') {
        PyErr_Format(PyExc_ValueError, "%s: expected float64 elements (format 'd'), got '%s'",
                     name, b->format ? b->format : "B");
        return -1;
    }
    out->p = (const double *)b->buf;
    out->len = b->len / 8;
    return 0;
}

static inline int flag(const Flags *f, Py_ssize_t i)
{
    return f->p8 != NULL ? f->p8[i] != 0 : f->p64[i] != 0;
}

static int bad(const char *col, const char *what, Py_ssize_t at, i64 value)
{
    PyErr_Format(PyExc_ValueError, "%s[%zd] = %lld: %s", col, at, (long long)value, what);
    return -1;
}

static int bad_len(const char *col, Py_ssize_t got, Py_ssize_t want)
{
    PyErr_Format(PyExc_ValueError, "%s: length %zd, expected %zd", col, got, want);
    return -1;
}

/* a pointer column: length want+1, starts at 0, never decreases, ends at end (the length
 * of the column it points into, named into) */
static int check_ptr(const char *name, const Col *c, Py_ssize_t want, Py_ssize_t end,
                     const char *into, int nonempty)
{
    if (c->len != want + 1)
        return bad_len(name, c->len, want + 1);
    if (c->p[0] != 0)
        return bad(name, "must start at 0", 0, c->p[0]);
    for (Py_ssize_t i = 0; i < want; i++) {
        i64 lo = c->p[i], hi = c->p[i + 1];
        if (hi < lo || (nonempty && hi == lo))
            return bad(name, nonempty ? "ranges must be non-empty and increasing"
                                      : "must not decrease", i + 1, hi);
    }
    if (c->p[want] != (i64)end) {
        PyErr_Format(PyExc_ValueError, "%s[%zd] = %lld: must end at the length of %s (%zd)",
                     name, want, (long long)c->p[want], into, end);
        return -1;
    }
    return 0;
}

static int check_range(const char *name, const Col *c, i64 lo, i64 hi)
{
    for (Py_ssize_t i = 0; i < c->len; i++)
        if (c->p[i] < lo || c->p[i] >= hi) {
            char what[96];
            snprintf(what, sizeof what, "out of range [%lld, %lld)", (long long)lo,
                     (long long)hi);
            return bad(name, what, i, c->p[i]);
        }
    return 0;
}

/* ------------------------------------------------------------- growth */

/* grow *p (cap elements of size sz) to at least need elements; -1 with MemoryError */
static int grow(void **p, size_t *cap, size_t need, size_t sz)
{
    if (need <= *cap)
        return 0;
    size_t nc = *cap ? *cap : 64;
    while (nc < need) {
        if (nc > SIZE_MAX / 2) {
            PyErr_NoMemory();
            return -1;
        }
        nc *= 2;
    }
    if (nc > (size_t)PY_SSIZE_T_MAX / sz) {
        PyErr_NoMemory();
        return -1;
    }
    void *q = PyMem_Realloc(*p, nc * sz);
    if (q == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    *p = q;
    *cap = nc;
    return 0;
}

/* n elements of size sz, or NULL with MemoryError */
static void *alloc(size_t n, size_t sz)
{
    if (n == 0)
        n = 1;
    if (n > (size_t)PY_SSIZE_T_MAX / sz) {
        PyErr_NoMemory();
        return NULL;
    }
    void *p = PyMem_Malloc(n * sz);
    if (p == NULL)
        PyErr_NoMemory();
    return p;
}

static PyObject *mk_array(const i64 *data, Py_ssize_t n)
{
    PyObject *arr = PyObject_CallFunction(array_type, "s", "q");
    if (arr == NULL || n == 0)
        return arr;
    PyObject *mv = PyMemoryView_FromMemory((char *)data, n * (Py_ssize_t)sizeof(i64), PyBUF_READ);
    if (mv == NULL) {
        Py_DECREF(arr);
        return NULL;
    }
    PyObject *r = PyObject_CallMethod(arr, "frombytes", "O", mv);
    Py_DECREF(mv);
    if (r == NULL) {
        Py_DECREF(arr);
        return NULL;
    }
    Py_DECREF(r);
    return arr;
}

static double monotonic_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* ------------------------------------------------------------- heaps */

/* (d, u) pairs, least first (the order of Python's tuples) */
typedef struct {
    i64 d, u;
} Pair;

typedef struct {
    Pair *a;
    size_t n, cap;
} PairHeap;

static inline int pair_lt(Pair x, Pair y)
{
    return x.d < y.d || (x.d == y.d && x.u < y.u);
}

static int pheap_push(PairHeap *h, i64 d, i64 u)
{
    if (h->n == h->cap && grow((void **)&h->a, &h->cap, h->n + 1, sizeof(Pair)) < 0)
        return -1;
    Pair x = {d, u};
    size_t i = h->n++;
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!pair_lt(x, h->a[p]))
            break;
        h->a[i] = h->a[p];
        i = p;
    }
    h->a[i] = x;
    return 0;
}

static Pair pheap_pop(PairHeap *h)
{
    Pair top = h->a[0];
    Pair x = h->a[--h->n];
    size_t i = 0, n = h->n;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= n)
            break;
        if (c + 1 < n && pair_lt(h->a[c + 1], h->a[c]))
            c++;
        if (!pair_lt(h->a[c], x))
            break;
        h->a[i] = h->a[c];
        i = c;
    }
    if (n > 0)
        h->a[i] = x;
    return top;
}

/* (f, g, u) triples of the A* search, least first */
typedef struct {
    double f;
    i64 g, u;
} Triple;

typedef struct {
    Triple *a;
    size_t n, cap;
} TripleHeap;

static inline int triple_lt(Triple x, Triple y)
{
    if (x.f != y.f)
        return x.f < y.f;
    if (x.g != y.g)
        return x.g < y.g;
    return x.u < y.u;
}

static int theap_push(TripleHeap *h, double f, i64 g, i64 u)
{
    if (h->n == h->cap && grow((void **)&h->a, &h->cap, h->n + 1, sizeof(Triple)) < 0)
        return -1;
    Triple x = {f, g, u};
    size_t i = h->n++;
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!triple_lt(x, h->a[p]))
            break;
        h->a[i] = h->a[p];
        i = p;
    }
    h->a[i] = x;
    return 0;
}

static Triple theap_pop(TripleHeap *h)
{
    Triple top = h->a[0];
    Triple x = h->a[--h->n];
    size_t i = 0, n = h->n;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= n)
            break;
        if (c + 1 < n && triple_lt(h->a[c + 1], h->a[c]))
            c++;
        if (!triple_lt(h->a[c], x))
            break;
        h->a[i] = h->a[c];
        i = c;
    }
    if (n > 0)
        h->a[i] = x;
    return top;
}

/* ------------------------------------------------------------- explore */

/* next combination of sel over [lo, hi) digits (the last fastest); 0 after the last */
static inline int odometer(i64 *sel, const i64 *lo, const i64 *hi, Py_ssize_t n)
{
    for (Py_ssize_t i = n - 1; i >= 0; i--) {
        sel[i]++;
        if (sel[i] < hi[i])
            return 1;
        sel[i] = lo[i];
    }
    return 0;
}

typedef struct {
    /* nodes: positions (n a node), then one column each */
    i64 *pos, *q, *d, *par, *m0, *i0, *m1, *i1, *key, *es, *ee;
    char *done;
    size_t cap;
    /* edges: target, cost, accepting */
    i64 *ev, *ec, *ea;
    size_t ecap;
    /* open addressing: key, node id (-1: empty) */
    i64 *hk, *hv;
    size_t hsize;
} Graph;

static void graph_free(Graph *g)
{
    i64 **cols[] = {&g->pos, &g->q, &g->d, &g->par, &g->m0, &g->i0, &g->m1, &g->i1,
                    &g->key, &g->es, &g->ee, &g->ev, &g->ec, &g->ea, &g->hk, &g->hv};
    for (size_t i = 0; i < sizeof cols / sizeof cols[0]; i++) {
        PyMem_Free(*cols[i]);
        *cols[i] = NULL;
    }
    PyMem_Free(g->done);
    g->done = NULL;
}

static int graph_grow_nodes(Graph *g, size_t need, Py_ssize_t n)
{
    if (need <= g->cap)
        return 0;
    size_t nc = g->cap ? g->cap : 1024;
    while (nc < need) {
        if (nc > SIZE_MAX / 2) {
            PyErr_NoMemory();
            return -1;
        }
        nc *= 2;
    }
    size_t w = n > 0 ? (size_t)n : 1;
    if (nc > (size_t)PY_SSIZE_T_MAX / (sizeof(i64) * w)) {
        PyErr_NoMemory();
        return -1;
    }
    i64 **cols[] = {&g->q, &g->d, &g->par, &g->m0, &g->i0, &g->m1, &g->i1, &g->key,
                    &g->es, &g->ee};
    void *p = PyMem_Realloc(g->pos, nc * w * sizeof(i64));
    if (p == NULL)
        goto nomem;
    g->pos = p;
    for (size_t i = 0; i < sizeof cols / sizeof cols[0]; i++) {
        p = PyMem_Realloc(*cols[i], nc * sizeof(i64));
        if (p == NULL)
            goto nomem;
        *cols[i] = p;
    }
    p = PyMem_Realloc(g->done, nc);
    if (p == NULL)
        goto nomem;
    g->done = p;
    g->cap = nc;
    return 0;
nomem:
    PyErr_NoMemory();
    return -1;
}

static int graph_grow_edges(Graph *g, size_t need)
{
    if (need <= g->ecap)
        return 0;
    size_t nc = g->ecap ? g->ecap : 8192;
    while (nc < need) {
        if (nc > SIZE_MAX / 2) {
            PyErr_NoMemory();
            return -1;
        }
        nc *= 2;
    }
    if (nc > (size_t)PY_SSIZE_T_MAX / sizeof(i64)) {
        PyErr_NoMemory();
        return -1;
    }
    i64 **cols[] = {&g->ev, &g->ec, &g->ea};
    for (size_t i = 0; i < 3; i++) {
        void *p = PyMem_Realloc(*cols[i], nc * sizeof(i64));
        if (p == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        *cols[i] = p;
    }
    g->ecap = nc;
    return 0;
}

static inline size_t slot(const i64 *hk, size_t hsize, i64 key)
{
    size_t h = (size_t)(((uint64_t)key * UINT64_C(0x2545F4914F6CDD1D)) & (hsize - 1));
    while (hk[h] != -1 && hk[h] != key)
        h = (h + 1) & (hsize - 1);
    return h;
}

static int rehash(Graph *g, size_t nn, size_t hsize)
{
    if (hsize > (size_t)PY_SSIZE_T_MAX / sizeof(i64)) {
        PyErr_NoMemory();
        return -1;
    }
    i64 *hk = alloc(hsize, sizeof(i64));
    i64 *hv = hk ? alloc(hsize, sizeof(i64)) : NULL;
    if (hv == NULL) {
        PyMem_Free(hk);
        return -1;
    }
    for (size_t i = 0; i < hsize; i++)
        hk[i] = hv[i] = -1;
    for (size_t w = 0; w < nn; w++) {
        size_t h = slot(hk, hsize, g->key[w]);
        hk[h] = g->key[w];
        hv[h] = (i64)w;
    }
    PyMem_Free(g->hk);
    PyMem_Free(g->hv);
    g->hk = hk;
    g->hv = hv;
    g->hsize = hsize;
    return 0;
}

static void init_node(Graph *g, size_t v, Py_ssize_t n, const i64 *cfg, i64 q2, i64 key)
{
    for (Py_ssize_t i = 0; i < n; i++)
        g->pos[v * (size_t)n + (size_t)i] = cfg[i];
    g->q[v] = q2;
    g->d[v] = -1;
    g->par[v] = -1;
    g->done[v] = 0;
    g->m0[v] = -1;
    g->i0[v] = 0;
    g->m1[v] = -1;
    g->i1[v] = 0;
    g->key[v] = key;
    g->es[v] = 0;
    g->ee[v] = 0;
}

/* drop u's plain edges that an accepting one to the same node costs no more than */
static size_t drop_dominated(Graph *g, i64 u, size_t first, size_t ne)
{
    size_t k = first;
    for (size_t j = first; j < ne; j++) {
        i64 v = g->ev[j];
        if (g->ea[j] == 0 && g->m1[v] == u && g->ec[g->i1[v]] <= g->ec[j])
            continue;
        if (k != j) {
            g->ev[k] = v;
            g->ec[k] = g->ec[j];
            g->ea[k] = g->ea[j];
            if (g->ea[k] == 1)
                g->i1[v] = (i64)k;
        }
        k++;
    }
    return k;
}

enum {
    A_RADIX, A_GBASE, A_GRP_PTR, A_GRP_MASK, A_OPT_PTR, A_O_NEW, A_O_COST, A_O_RS, A_O_READY,
    A_POS_R, A_POS_B, A_POS_TGT, A_POS_PEND, A_LETTERS, A_STEP_OK, A_PL_ROW, A_PL_PRE,
    A_PL_PER, A_PE_PTR, A_PE_Q2, A_PE_ACC, A_PE_T, A_PE_LONG, A_LEFT0, A_INIT_Q, A_NCOLS
};

static const char *const explore_names[A_NCOLS] = {
    "radix", "gbase", "grp_ptr", "grp_mask", "opt_ptr", "o_new", "o_cost", "o_rs", "o_ready",
    "pos_r", "pos_b", "pos_tgt", "pos_pend", "letters", "step_ok", "pl_row", "pl_pre",
    "pl_per", "pe_ptr", "pe_q2", "pe_acc", "pe_t", "pe_long", "left0", "init_q"};

/* check the explore tables; P: global positions */
static int check_explore(Col *c, const Flags *step_ok, i64 nq, Py_ssize_t *P_out)
{
    const Col *radix = &c[A_RADIX];
    Py_ssize_t n = radix->len;
    if (nq < 1) {
        PyErr_Format(PyExc_ValueError, "nq = %lld: at least one automaton state needed",
                     (long long)nq);
        return -1;
    }
    if (n > MAX_ROBOTS) {
        PyErr_Format(PyExc_ValueError, "radix: %zd robots, at most %d", n, MAX_ROBOTS);
        return -1;
    }
    if (c[A_GBASE].len != n)
        return bad_len("gbase", c[A_GBASE].len, n);
    if (c[A_LEFT0].len != n)
        return bad_len("left0", c[A_LEFT0].len, n);
    i64 P = 0, prod = nq;
    for (Py_ssize_t i = 0; i < n; i++) {
        i64 r = radix->p[i];
        if (r < 1 || r >= KEY_LIMIT)
            return bad("radix", "a robot needs at least one position", i, r);
        if (c[A_GBASE].p[i] != P)
            return bad("gbase", "must be the running sum of radix", i, c[A_GBASE].p[i]);
        if (__builtin_add_overflow(P, r, &P) || P >= PY_SSIZE_T_MAX / 16)
            return bad("radix", "too many positions", i, r);
        if (__builtin_mul_overflow(prod, r, &prod) || prod >= KEY_LIMIT)
            return bad("radix", "positions times automaton states must stay below 2**62", i,
                       r);
        if (c[A_LEFT0].p[i] != 0 && c[A_LEFT0].p[i] != 1)
            return bad("left0", "must be 0 or 1", i, c[A_LEFT0].p[i]);
    }
    Py_ssize_t G = c[A_GRP_MASK].len, O = c[A_O_NEW].len;
    if (check_ptr("grp_ptr", &c[A_GRP_PTR], P, G, "grp_mask", 1) < 0)
        return -1;
    if (check_ptr("opt_ptr", &c[A_OPT_PTR], G, O, "o_new", 1) < 0)
        return -1;
    if (c[A_O_COST].len != O)
        return bad_len("o_cost", c[A_O_COST].len, O);
    if (c[A_O_RS].len != O)
        return bad_len("o_rs", c[A_O_RS].len, O);
    if (c[A_O_READY].len != O)
        return bad_len("o_ready", c[A_O_READY].len, O);
    if (c[A_POS_R].len != P)
        return bad_len("pos_r", c[A_POS_R].len, P);
    if (c[A_POS_B].len != P)
        return bad_len("pos_b", c[A_POS_B].len, P);
    if (c[A_POS_TGT].len != P)
        return bad_len("pos_tgt", c[A_POS_TGT].len, P);
    if (c[A_POS_PEND].len != P)
        return bad_len("pos_pend", c[A_POS_PEND].len, P);
    if (check_range("o_cost", &c[A_O_COST], 0, COST_MAX) < 0 ||
        check_range("o_rs", &c[A_O_RS], 0, KEY_LIMIT) < 0 ||
        check_range("pos_r", &c[A_POS_R], 0, KEY_LIMIT) < 0 ||
        check_range("pos_tgt", &c[A_POS_TGT], 0, KEY_LIMIT) < 0 ||
        check_range("pos_pend", &c[A_POS_PEND], 0, EXACT_MAX >> 17) < 0)
        return -1;
    /* every option's positions belong to its robot; travellers' positions too */
    for (Py_ssize_t i = 0; i < n; i++) {
        i64 r = radix->p[i], g0 = c[A_GBASE].p[i];
        for (i64 g = g0; g < g0 + r; g++) {
            i64 b = c[A_POS_B].p[g], rr = c[A_POS_R].p[g];
            if (b < 0 || b >= r)
                return bad("pos_b", "not a position of its robot", g, b);
            if (rr > 0 && rr - 1 >= r - b)
                return bad("pos_r", "hops left run past the robot's positions", g, rr);
            for (i64 k = c[A_GRP_PTR].p[g]; k < c[A_GRP_PTR].p[g + 1]; k++)
                for (i64 o = c[A_OPT_PTR].p[k]; o < c[A_OPT_PTR].p[k + 1]; o++) {
                    if (c[A_O_NEW].p[o] < 0 || c[A_O_NEW].p[o] >= r)
                        return bad("o_new", "not a position of its robot", o, c[A_O_NEW].p[o]);
                    if (c[A_O_READY].p[o] < 0 || c[A_O_READY].p[o] >= r)
                        return bad("o_ready", "not a position of its robot", o,
                                   c[A_O_READY].p[o]);
                }
        }
    }
    const Col *let = &c[A_LETTERS];
    Py_ssize_t nl = let->len;
    if (nl < 1)
        return bad_len("letters", nl, 1);
    for (Py_ssize_t j = 1; j < nl; j++)
        if (let->p[j] <= let->p[j - 1])
            return bad("letters", "must increase strictly", j, let->p[j]);
    if (nq > PY_SSIZE_T_MAX / 8 / nl) {
        PyErr_SetString(PyExc_ValueError, "nq: too many automaton states");
        return -1;
    }
    Py_ssize_t cells = (Py_ssize_t)nq * nl;
    if (step_ok->len != cells)
        return bad_len("step_ok", step_ok->len, cells);
    if (c[A_PL_ROW].len != cells)
        return bad_len("pl_row", c[A_PL_ROW].len, cells);
    if (c[A_PL_PRE].len != cells)
        return bad_len("pl_pre", c[A_PL_PRE].len, cells);
    if (c[A_PL_PER].len != cells)
        return bad_len("pl_per", c[A_PL_PER].len, cells);
    const Col *pe_ptr = &c[A_PE_PTR];
    if (pe_ptr->len < 1)
        return bad_len("pe_ptr", pe_ptr->len, 1);
    Py_ssize_t R = pe_ptr->len - 1, E = c[A_PE_Q2].len;
    if (check_ptr("pe_ptr", pe_ptr, R, E, "pe_q2", 0) < 0)
        return -1;
    for (Py_ssize_t k = 0; k < cells; k++) {
        if (!flag(step_ok, k))
            continue;
        i64 row = c[A_PL_ROW].p[k], pre = c[A_PL_PRE].p[k], per = c[A_PL_PER].p[k];
        if (pre < 0 || pre > R)
            return bad("pl_pre", "out of range of the plan rows", k, pre);
        if (per < 1 || per > R)
            return bad("pl_per", "out of range of the plan rows", k, per);
        if (row < 0 || row > R - pre - per)
            return bad("pl_row", "its rows run past pe_ptr", k, row);
    }
    if (c[A_PE_ACC].len != E)
        return bad_len("pe_acc", c[A_PE_ACC].len, E);
    if (c[A_PE_T].len != E)
        return bad_len("pe_t", c[A_PE_T].len, E);
    if (c[A_PE_LONG].len != E)
        return bad_len("pe_long", c[A_PE_LONG].len, E);
    if (check_range("pe_q2", &c[A_PE_Q2], 0, nq) < 0 ||
        check_range("pe_acc", &c[A_PE_ACC], 0, 2) < 0 ||
        check_range("pe_long", &c[A_PE_LONG], 0, 2) < 0 ||
        check_range("init_q", &c[A_INIT_Q], 0, nq) < 0)
        return -1;
    for (Py_ssize_t e = 0; e < E; e++)
        if (c[A_PE_LONG].p[e] == 0 && (c[A_PE_T].p[e] < 1 || c[A_PE_T].p[e] >= KEY_LIMIT))
            return bad("pe_t", "a short hold lasts at least one step", e, c[A_PE_T].p[e]);
    *P_out = (Py_ssize_t)P;
    return 0;
}

static PyObject *ckeys_explore(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *objs[A_NCOLS];
    long long nq_ll, max_states_ll;
    double deadline;
    if (!PyArg_ParseTuple(args, "OOOOOOOOOOOOOOOOOOOOOOOOOLLd:explore", &objs[0], &objs[1],
                          &objs[2], &objs[3], &objs[4], &objs[5], &objs[6], &objs[7], &objs[8],
                          &objs[9], &objs[10], &objs[11], &objs[12], &objs[13], &objs[14],
                          &objs[15], &objs[16], &objs[17], &objs[18], &objs[19], &objs[20],
                          &objs[21], &objs[22], &objs[23], &objs[24], &nq_ll, &max_states_ll,
                          &deadline))
        return NULL;
    if (isnan(deadline)) {
        PyErr_SetString(PyExc_ValueError, "deadline: NaN");
        return NULL;
    }
    Bufs bs;
    bs.n = 0;
    Col c[A_NCOLS];
    memset(c, 0, sizeof c);
    Flags step_ok = {NULL, NULL, 0};
    Graph g;
    memset(&g, 0, sizeof g);
    PairHeap heap = {NULL, 0, 0};
    i64 *scratch = NULL;
    i64 *out[10] = {NULL};
    PyObject *result = NULL;
    int status = 0;

    for (int k = 0; k < A_NCOLS; k++) {
        int rc = k == A_STEP_OK ? get_flags(&bs, objs[k], explore_names[k], &step_ok)
                                : get_col(&bs, objs[k], explore_names[k], &c[k]);
        if (rc < 0)
            goto done;
    }
    i64 nq = nq_ll, max_states = max_states_ll;
    Py_ssize_t P;
    if (check_explore(c, &step_ok, nq, &P) < 0)
        goto done;
    const Py_ssize_t n = c[A_RADIX].len;
    const Py_ssize_t nl = c[A_LETTERS].len;
    const i64 *radix = c[A_RADIX].p, *gbase = c[A_GBASE].p, *grp_ptr = c[A_GRP_PTR].p;
    const i64 *grp_mask = c[A_GRP_MASK].p, *opt_ptr = c[A_OPT_PTR].p, *o_new = c[A_O_NEW].p;
    const i64 *o_cost = c[A_O_COST].p, *o_rs = c[A_O_RS].p, *o_ready = c[A_O_READY].p;
    const i64 *pos_r = c[A_POS_R].p, *pos_b = c[A_POS_B].p, *letters = c[A_LETTERS].p;
    const i64 *pl_row = c[A_PL_ROW].p, *pl_pre = c[A_PL_PRE].p, *pl_per = c[A_PL_PER].p;
    const i64 *pe_ptr = c[A_PE_PTR].p, *pe_q2 = c[A_PE_Q2].p, *pe_acc = c[A_PE_ACC].p;
    const i64 *pe_t = c[A_PE_T].p, *pe_long = c[A_PE_LONG].p, *left0 = c[A_LEFT0].p;
    const int timed = deadline < INFINITY;

    /* cfg, gsel, glo, ghi, osel, olo, ohi */
    scratch = alloc(7 * (size_t)(n > 0 ? n : 1), sizeof(i64));
    if (scratch == NULL)
        goto done;
    i64 *cfg = scratch, *gsel = cfg + n, *glo = gsel + n, *ghi = glo + n, *osel = ghi + n;
    i64 *olo = osel + n, *ohi = olo + n;
    if (graph_grow_nodes(&g, 1024, n) < 0 || graph_grow_edges(&g, 8192) < 0 ||
        rehash(&g, 0, 4096) < 0)
        goto done;
    size_t nn = 0, ne = 0;
    for (Py_ssize_t k = 0; k < n; k++)
        cfg[k] = 0;
    for (Py_ssize_t s = 0; s < c[A_INIT_Q].len; s++) {
        i64 q2 = c[A_INIT_Q].p[s];
        if ((i64)nn >= max_states) {
            status = 1;
            goto finish;
        }
        if (graph_grow_nodes(&g, nn + 1, n) < 0)
            goto done;
        size_t h = slot(g.hk, g.hsize, q2); /* every robot at position 0 */
        g.hk[h] = q2;
        g.hv[h] = (i64)nn;
        init_node(&g, nn, n, cfg, q2, q2);
        g.d[nn] = 0;
        if (pheap_push(&heap, 0, (i64)nn) < 0)
            goto done;
        nn++;
        if (2 * nn > g.hsize && rehash(&g, nn, 4 * g.hsize) < 0)
            goto done;
    }
    i64 pops = 0;
    while (heap.n > 0) {
        Pair top = pheap_pop(&heap);
        i64 d = top.d, u = top.u;
        if (g.done[u] || d > g.d[u])
            continue;
        g.done[u] = 1;
        pops++;
        if ((pops & SIGNAL_EVERY) == 0 && PyErr_CheckSignals() < 0)
            goto done;
        if (timed && (pops & 255) == 0 && monotonic_now() > deadline) {
            status = 2;
            goto finish;
        }
        i64 q = g.q[u];
        size_t first = ne;
        int any_acc = 0, at0 = 0;
        for (Py_ssize_t i = 0; i < n; i++)
            if (left0[i] == 1 && g.pos[(size_t)u * n + i] == 0)
                at0 = 1;
        for (Py_ssize_t i = 0; i < n; i++) {
            i64 gi = gbase[i] + g.pos[(size_t)u * n + i];
            glo[i] = grp_ptr[gi];
            ghi[i] = grp_ptr[gi + 1];
            gsel[i] = glo[i];
        }
        do {
            i64 m = 0;
            for (Py_ssize_t i = 0; i < n; i++)
                m |= grp_mask[gsel[i]];
            Py_ssize_t lo = 0, hi = nl; /* searchsorted: the first letter >= m */
            while (lo < hi) {
                Py_ssize_t mid = lo + (hi - lo) / 2;
                if (letters[mid] < m)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            if (lo == nl || letters[lo] != m) {
                PyErr_Format(PyExc_ValueError,
                             "letters: the joint letter %lld of grp_mask is missing",
                             (long long)m);
                goto done;
            }
            Py_ssize_t ql = (Py_ssize_t)q * nl + lo;
            if (!flag(&step_ok, ql))
                continue;
            for (Py_ssize_t i = 0; i < n; i++) {
                olo[i] = opt_ptr[gsel[i]];
                ohi[i] = opt_ptr[gsel[i] + 1];
                osel[i] = olo[i];
            }
            i64 pre = pl_pre[ql], per = pl_per[ql];
            do {
                i64 cost = 0, rmax = 0;
                for (Py_ssize_t i = 0; i < n; i++) {
                    i64 o = osel[i];
                    cost += o_cost[o];
                    if (o_rs[o] > rmax)
                        rmax = o_rs[o];
                }
                if (rmax == 0)
                    rmax = 1;
                i64 r = rmax <= pre + per ? rmax : pre + 1 + (rmax - pre - 1) % per;
                i64 row = pl_row[ql] + r - 1;
                for (i64 e = pe_ptr[row]; e < pe_ptr[row + 1]; e++) {
                    i64 q2 = pe_q2[e], acc = pe_acc[e], key = 0;
                    if (pe_long[e] == 1) {
                        for (Py_ssize_t i = 0; i < n; i++) {
                            i64 x = o_ready[osel[i]];
                            cfg[i] = x;
                            key = key * radix[i] + x;
                        }
                    } else {
                        i64 t1 = pe_t[e] - 1;
                        for (Py_ssize_t i = 0; i < n; i++) {
                            i64 x = o_new[osel[i]];
                            i64 gi = gbase[i] + x, rr = pos_r[gi];
                            if (rr != 0)
                                x = pos_b[gi] + (rr - t1 > 1 ? rr - t1 : 1) - 1;
                            cfg[i] = x;
                            key = key * radix[i] + x;
                        }
                    }
                    key = key * nq + q2;
                    size_t h = slot(g.hk, g.hsize, key);
                    i64 v = g.hv[h];
                    if (v == -1) {
                        if ((i64)nn >= max_states) {
                            status = 1;
                            goto finish;
                        }
                        if (graph_grow_nodes(&g, nn + 1, n) < 0)
                            goto done;
                        v = (i64)nn++;
                        g.hk[h] = key;
                        g.hv[h] = v;
                        init_node(&g, (size_t)v, n, cfg, q2, key);
                        if (2 * nn > g.hsize && rehash(&g, nn, 4 * g.hsize) < 0)
                            goto done;
                    }
                    int keep = 1;
                    if (at0)
                        for (Py_ssize_t i = 0; i < n; i++)
                            if (left0[i] == 1 && g.pos[(size_t)u * n + i] == 0 && cfg[i] != 0)
                                keep = 0;
                    i64 *mark = acc == 1 ? g.m1 : g.m0, *mslot = acc == 1 ? g.i1 : g.i0;
                    if (!keep) {
                    } else if (mark[v] == u) {
                        i64 j = mslot[v];
                        if (cost < g.ec[j])
                            g.ec[j] = cost;
                    } else {
                        if (graph_grow_edges(&g, ne + 1) < 0)
                            goto done;
                        mark[v] = u;
                        mslot[v] = (i64)ne;
                        g.ev[ne] = v;
                        g.ec[ne] = cost;
                        g.ea[ne] = acc;
                        ne++;
                        if (acc == 1)
                            any_acc = 1;
                    }
                    /* relax now: the least cost of u's edges to v decides */
                    i64 dv;
                    if (__builtin_add_overflow(d, cost, &dv)) {
                        PyErr_SetString(PyExc_OverflowError, "explore: path cost overflows");
                        goto done;
                    }
                    if (g.d[v] == -1 || dv < g.d[v]) {
                        g.d[v] = dv;
                        g.par[v] = u;
                        if (pheap_push(&heap, dv, v) < 0)
                            goto done;
                    }
                }
            } while (odometer(osel, olo, ohi, n)); /* the next options in the groups */
        } while (odometer(gsel, glo, ghi, n));     /* the next combination of groups */
        if (any_acc)
            ne = drop_dominated(&g, u, first, ne);
        g.es[u] = (i64)first;
        g.ee[u] = (i64)ne;
    }
    /* the columns: positions, q, d0, par0, ptr, dst, cost, acc, pending, tgts */
    {
        size_t sizes[10] = {nn * (size_t)n, nn, nn, nn, nn + 1, ne, ne, ne, nn, nn * (size_t)n};
        for (int k = 0; k < 10; k++)
            if ((out[k] = alloc(sizes[k], sizeof(i64))) == NULL)
                goto done;
        if (nn * (size_t)n > 0)
            memcpy(out[0], g.pos, nn * (size_t)n * sizeof(i64));
        memcpy(out[1], g.q, nn * sizeof(i64));
        memcpy(out[2], g.d, nn * sizeof(i64));
        memcpy(out[3], g.par, nn * sizeof(i64));
        i64 *ptr = out[4], *dst = out[5], *cst = out[6], *acs = out[7];
        ptr[0] = 0;
        for (size_t u = 0; u < nn; u++) {
            i64 o = ptr[u];
            for (i64 j = g.es[u]; j < g.ee[u]; j++, o++) {
                dst[o] = g.ev[j];
                cst[o] = g.ec[j];
                acs[o] = g.ea[j];
            }
            ptr[u + 1] = o;
        }
        const i64 *pos_tgt = c[A_POS_TGT].p, *pos_pend = c[A_POS_PEND].p;
        for (size_t u = 0; u < nn; u++) {
            i64 pend = 0;
            for (Py_ssize_t i = 0; i < n; i++) {
                i64 gi = gbase[i] + g.pos[u * (size_t)n + i];
                pend += pos_pend[gi];
                out[9][u * (size_t)n + i] = pos_tgt[gi];
            }
            out[8][u] = pend;
        }
        PyObject *cols[10] = {NULL};
        Py_ssize_t lens[10] = {(Py_ssize_t)(nn * n), (Py_ssize_t)nn, (Py_ssize_t)nn,
                               (Py_ssize_t)nn, (Py_ssize_t)nn + 1, (Py_ssize_t)ne,
                               (Py_ssize_t)ne, (Py_ssize_t)ne, (Py_ssize_t)nn,
                               (Py_ssize_t)(nn * n)};
        for (int k = 0; k < 10; k++) {
            cols[k] = mk_array(out[k], lens[k]);
            if (cols[k] == NULL) {
                for (int j = 0; j < k; j++)
                    Py_DECREF(cols[j]);
                goto done;
            }
        }
        result = Py_BuildValue("(iNNNNNNNNNN)", 0, cols[0], cols[1], cols[2], cols[3], cols[4],
                               cols[5], cols[6], cols[7], cols[8], cols[9]);
        goto done;
    }
finish: /* past max_states (1) or the deadline (2) */
    result = Py_BuildValue("(iOOOOOOOOOO)", status, Py_None, Py_None, Py_None, Py_None,
                           Py_None, Py_None, Py_None, Py_None, Py_None, Py_None);
done:
    for (int k = 0; k < 10; k++)
        PyMem_Free(out[k]);
    PyMem_Free(scratch);
    PyMem_Free(heap.a);
    graph_free(&g);
    bufs_release(&bs);
    return result;
}

/* ------------------------------------------------------------- cycle */

typedef struct {
    i64 d, i;
} Order;

static int order_cmp(const void *a, const void *b)
{
    const Order *x = a, *y = b;
    if (x->d != y->d)
        return x->d < y->d ? -1 : 1;
    return (x->i > y->i) - (x->i < y->i); /* stable: first sight first */
}

/* strongly connected components (iterative Tarjan); comp must hold nn ids */
static int tarjan(const i64 *ptr, const i64 *dst, size_t nn, i64 *comp)
{
    i64 *index = alloc(nn, sizeof(i64)), *low = alloc(nn, sizeof(i64));
    i64 *stack = alloc(nn, sizeof(i64)), *wu = alloc(nn, sizeof(i64));
    i64 *wi = alloc(nn, sizeof(i64));
    char *on = alloc(nn, 1);
    int rc = -1;
    if (!index || !low || !stack || !wu || !wi || !on)
        goto out;
    for (size_t i = 0; i < nn; i++) {
        index[i] = -1;
        comp[i] = -1;
        on[i] = 0;
    }
    i64 counter = 0, ncomp = 0;
    size_t sp = 0;
    for (size_t root = 0; root < nn; root++) {
        if (index[root] != -1)
            continue;
        size_t wp = 1;
        wu[0] = (i64)root;
        wi[0] = ptr[root];
        index[root] = low[root] = counter++;
        stack[sp++] = (i64)root;
        on[root] = 1;
        while (wp > 0) {
            i64 u = wu[wp - 1], j = wi[wp - 1];
            if (j < ptr[u + 1]) {
                wi[wp - 1] = j + 1;
                i64 v = dst[j];
                if (index[v] == -1) {
                    index[v] = low[v] = counter++;
                    stack[sp++] = v;
                    on[v] = 1;
                    wu[wp] = v;
                    wi[wp] = ptr[v];
                    wp++;
                } else if (on[v] && index[v] < low[u]) {
                    low[u] = index[v];
                }
                continue;
            }
            wp--;
            if (wp > 0) {
                i64 p = wu[wp - 1];
                if (low[u] < low[p])
                    low[p] = low[u];
            }
            if (low[u] == index[u]) {
                for (;;) {
                    i64 w = stack[--sp];
                    on[w] = 0;
                    comp[w] = ncomp;
                    if (w == u)
                        break;
                }
                ncomp++;
            }
        }
    }
    rc = 0;
out:
    PyMem_Free(index);
    PyMem_Free(low);
    PyMem_Free(stack);
    PyMem_Free(wu);
    PyMem_Free(wi);
    PyMem_Free(on);
    return rc;
}

/* copy v, par[v], par[par[v]], .. (up to the node whose parent is -1) into *out */
static int parent_chain(const i64 *par, i64 v, size_t nn, i64 **out, size_t *cap,
                        size_t *len)
{
    size_t k = 1;
    i64 x = v;
    while (par[x] != -1) {
        x = par[x];
        if (++k > nn) {
            PyErr_SetString(PyExc_RuntimeError, "cycle: a parent chain loops (costs negative?)");
            return -1;
        }
    }
    if (grow((void **)out, cap, k, sizeof(i64)) < 0)
        return -1;
    x = v;
    (*out)[0] = x;
    for (size_t m = 1; m < k; m++) {
        x = par[x];
        (*out)[m] = x;
    }
    *len = k;
    return 0;
}

enum { C_PTR, C_DST, C_COST, C_ACC, C_D0, C_PEND, C_TGTS, C_NCOLS };

static const char *const cycle_names[C_NCOLS] = {"ptr", "dst", "cost", "acc", "d0",
                                                 "pending", "tgts"};

static PyObject *ckeys_cycle(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *objs[C_NCOLS + 1];
    Py_ssize_t n, kmax;
    if (!PyArg_ParseTuple(args, "OOOOOOOOnn:cycle", &objs[0], &objs[1], &objs[2], &objs[3],
                          &objs[4], &objs[5], &objs[6], &objs[7], &n, &kmax))
        return NULL;
    Bufs bs;
    bs.n = 0;
    Col c[C_NCOLS];
    memset(c, 0, sizeof c);
    DCol fars = {NULL, 0};
    PyObject *result = NULL;
    i64 *work = NULL;
    double *hv = NULL;
    Order *order = NULL;
    TripleHeap heap = {NULL, 0, 0};
    PairHeap bheap = {NULL, 0, 0};
    i64 *res_a = NULL, *res_b = NULL;
    size_t cap_a = 0, cap_b = 0, len_a = 0, len_b = 0;

    for (int k = 0; k < C_NCOLS; k++)
        if (get_col(&bs, objs[k], cycle_names[k], &c[k]) < 0)
            goto done;
    if (get_dcol(&bs, objs[C_NCOLS], "fars", &fars) < 0)
        goto done;
    if (n < 0 || kmax < 0) {
        PyErr_Format(PyExc_ValueError, "n = %zd, kmax = %zd: must not be negative", n, kmax);
        goto done;
    }
    if (c[C_PTR].len < 1) {
        bad_len("ptr", c[C_PTR].len, 1);
        goto done;
    }
    const size_t nn = (size_t)c[C_PTR].len - 1;
    const Py_ssize_t ne = c[C_DST].len;
    if (check_ptr("ptr", &c[C_PTR], (Py_ssize_t)nn, ne, "dst", 0) < 0)
        goto done;
    if (c[C_COST].len != ne) {
        bad_len("cost", c[C_COST].len, ne);
        goto done;
    }
    if (c[C_ACC].len != ne) {
        bad_len("acc", c[C_ACC].len, ne);
        goto done;
    }
    if (c[C_D0].len != (Py_ssize_t)nn) {
        bad_len("d0", c[C_D0].len, (Py_ssize_t)nn);
        goto done;
    }
    if (c[C_PEND].len != (Py_ssize_t)nn) {
        bad_len("pending", c[C_PEND].len, (Py_ssize_t)nn);
        goto done;
    }
    Py_ssize_t want;
    if (__builtin_mul_overflow((Py_ssize_t)nn, n, &want) || c[C_TGTS].len != want) {
        bad_len("tgts", c[C_TGTS].len, (Py_ssize_t)nn * n);
        goto done;
    }
    Py_ssize_t kk;
    if (__builtin_mul_overflow(kmax, kmax, &kk) || __builtin_mul_overflow(kk, n, &want) ||
        fars.len != want) {
        PyErr_Format(PyExc_ValueError, "fars: length %zd, expected n * kmax * kmax", fars.len);
        goto done;
    }
    if (check_range("dst", &c[C_DST], 0, (i64)nn) < 0 ||
        check_range("cost", &c[C_COST], 0, COST_MAX) < 0 ||
        check_range("acc", &c[C_ACC], 0, 2) < 0 ||
        check_range("d0", &c[C_D0], -1, EXACT_MAX) < 0 ||
        check_range("pending", &c[C_PEND], 0, EXACT_MAX) < 0 ||
        check_range("tgts", &c[C_TGTS], 0, kmax) < 0)
        goto done;
    for (Py_ssize_t k = 0; k < fars.len; k++)
        if (!(fars.p[k] >= 0.0)) {
            PyErr_Format(PyExc_ValueError, "fars[%zd]: must be >= 0 (inf allowed), not NaN", k);
            goto done;
        }
    const i64 *ptr = c[C_PTR].p, *dst = c[C_DST].p, *cost = c[C_COST].p, *acc = c[C_ACC].p;
    const i64 *d0 = c[C_D0].p, *pending = c[C_PEND].p, *tgts = c[C_TGTS].p;
    const double *far = fars.p;

    /* comp, pcnt->pptr (nn+1), aptr (nn+1), first_seen, border, psrc, pcst, asrc, acst,
     * dist, dstamp, fpar, cstamp, bd, bstamp, bpar, bdone, border_ins, hstamp */
    if (nn > (size_t)PY_SSIZE_T_MAX / 64 || (size_t)ne > (size_t)PY_SSIZE_T_MAX / 64) {
        PyErr_NoMemory();
        goto done;
    }
    size_t m = 16 * nn + 2 * (nn + 1) + 4 * (size_t)ne + 16;
    work = alloc(m, sizeof(i64));
    hv = alloc(nn, sizeof(double));
    order = alloc(nn, sizeof(Order));
    if (!work || !hv || !order)
        goto done;
    i64 *w = work;
    i64 *comp = w; w += nn;
    i64 *pptr = w; w += nn + 1;
    i64 *aptr = w; w += nn + 1;
    i64 *first_seen = w; w += nn;
    i64 *border = w; w += nn;
    i64 *psrc = w; w += ne;
    i64 *pcst = w; w += ne;
    i64 *asrc = w; w += ne;
    i64 *acst = w; w += ne;
    i64 *dist = w; w += nn;
    i64 *dstamp = w; w += nn;
    i64 *fpar = w; w += nn;
    i64 *cstamp = w; w += nn;
    i64 *bd = w; w += nn;
    i64 *bstamp = w; w += nn;
    i64 *bpar = w; w += nn;
    i64 *bdone = w; w += nn;
    i64 *border_ins = w; w += nn;
    i64 *hstamp = w; w += nn;
    if (tarjan(ptr, dst, nn, comp) < 0)
        goto done;
    /* predecessors and accepting in-edges inside a component, by target (CSR) */
    for (size_t x = 0; x <= nn; x++)
        pptr[x] = aptr[x] = 0;
    size_t nb = 0;
    for (size_t x = 0; x < nn; x++)
        first_seen[x] = -1;
    for (size_t a = 0; a < nn; a++)
        for (i64 j = ptr[a]; j < ptr[a + 1]; j++) {
            i64 b = dst[j];
            if (comp[a] != comp[b])
                continue;
            pptr[b + 1]++;
            if (acc[j] == 1) {
                aptr[b + 1]++;
                if (first_seen[b] == -1) {
                    first_seen[b] = (i64)nb;
                    border[nb++] = b;
                }
            }
        }
    for (size_t x = 0; x < nn; x++) {
        pptr[x + 1] += pptr[x];
        aptr[x + 1] += aptr[x];
    }
    /* fill with first_seen/dist reused as cursors */
    i64 *pfill = dist, *afill = dstamp;
    for (size_t x = 0; x < nn; x++) {
        pfill[x] = pptr[x];
        afill[x] = aptr[x];
    }
    for (size_t a = 0; a < nn; a++)
        for (i64 j = ptr[a]; j < ptr[a + 1]; j++) {
            i64 b = dst[j];
            if (comp[a] != comp[b])
                continue;
            psrc[pfill[b]] = (i64)a;
            pcst[pfill[b]++] = cost[j];
            if (acc[j] == 1) {
                asrc[afill[b]] = (i64)a;
                acst[afill[b]++] = cost[j];
            }
        }
    for (size_t k = 0; k < nb; k++) {
        order[k].d = d0[border[k]];
        order[k].i = (i64)k;
    }
    if (nb > 1)
        qsort(order, nb, sizeof(Order), order_cmp);
    for (size_t x = 0; x < nn; x++) {
        dist[x] = 0;
        dstamp[x] = cstamp[x] = bstamp[x] = bdone[x] = hstamp[x] = -1;
        fpar[x] = bd[x] = bpar[x] = 0;
        hv[x] = 0.0;
    }
    int found = 0;
    double best_c = INFINITY;
    i64 best_p = 0, best_v = -1;
    i64 pops = 0;
    const size_t kk2 = (size_t)kmax * (size_t)kmax;
    for (size_t it = 0; it < nb; it++) {
        i64 b = border[order[it].i];
        double bound = found ? best_c : INFINITY;
        double wmin = INFINITY;
        for (i64 j = aptr[b]; j < aptr[b + 1]; j++)
            if ((double)acst[j] < wmin)
                wmin = (double)acst[j];
        if (wmin > bound)
            continue;
        i64 cb = comp[b];
        i64 its = (i64)it;
        /* A* from b inside its component, f = g + h bounded by the incumbent */
        dist[b] = 0;
        dstamp[b] = its;
        fpar[b] = -1;
        heap.n = 0;
        if (theap_push(&heap, 0.0, 0, b) < 0)
            goto done;
        while (heap.n > 0) {
            Triple t = theap_pop(&heap);
            if (t.f > bound)
                break;
            i64 u = t.u;
            if (cstamp[u] == its)
                continue;
            cstamp[u] = its;
            if ((++pops & SIGNAL_EVERY) == 0 && PyErr_CheckSignals() < 0)
                goto done;
            for (i64 j = ptr[u]; j < ptr[u + 1]; j++) {
                i64 v = dst[j];
                i64 ng = t.g + cost[j];
                if (comp[v] == cb && (dstamp[v] != its || ng < dist[v])) {
                    if (hstamp[v] != its) {
                        double s = 0.0;
                        for (Py_ssize_t i = 0; i < n; i++)
                            s += far[(size_t)i * kk2 + (size_t)tgts[(size_t)v * n + i] * kmax +
                                     (size_t)tgts[(size_t)b * n + i]];
                        hv[v] = s;
                        hstamp[v] = its;
                    }
                    double fv = (double)ng + hv[v];
                    if (fv <= bound) {
                        dist[v] = ng;
                        dstamp[v] = its;
                        fpar[v] = u;
                        if (theap_push(&heap, fv, ng, v) < 0)
                            goto done;
                    }
                }
            }
        }
        double close = INFINITY;
        for (i64 j = aptr[b]; j < aptr[b + 1]; j++) {
            i64 a = asrc[j];
            if (cstamp[a] == its && (double)(dist[a] + acst[j]) < close)
                close = (double)(dist[a] + acst[j]);
        }
        if (close == INFINITY || close > bound)
            continue;
        /* Dijkstra backwards from the a (nodes reached only), up to the cheapest closing */
        bheap.n = 0;
        size_t nins = 0;
        for (i64 j = aptr[b]; j < aptr[b + 1]; j++) {
            i64 a = asrc[j], wgt = acst[j];
            if (cstamp[a] != its)
                continue;
            if ((double)wgt <= close && (bstamp[a] != its || wgt < bd[a])) {
                if (bstamp[a] != its)
                    border_ins[nins++] = a;
                bd[a] = wgt;
                bstamp[a] = its;
                bpar[a] = -1;
                if (pheap_push(&bheap, wgt, a) < 0)
                    goto done;
            }
        }
        while (bheap.n > 0) {
            Pair t = pheap_pop(&bheap);
            i64 u = t.u;
            if (bdone[u] == its)
                continue;
            bdone[u] = its;
            if ((++pops & SIGNAL_EVERY) == 0 && PyErr_CheckSignals() < 0)
                goto done;
            for (i64 j = pptr[u]; j < pptr[u + 1]; j++) {
                i64 v = psrc[j], ndd = t.d + pcst[j];
                if (cstamp[v] == its && (double)ndd <= close &&
                    (bstamp[v] != its || ndd < bd[v])) {
                    if (bstamp[v] != its)
                        border_ins[nins++] = v;
                    bd[v] = ndd;
                    bstamp[v] = its;
                    bpar[v] = u;
                    if (pheap_push(&bheap, ndd, v) < 0)
                        goto done;
                }
            }
        }
        for (size_t k = 0; k < nins; k++) {
            i64 v = border_ins[k];
            double cv = (double)(dist[v] + bd[v]);
            if (cv > close)
                continue;
            i64 pv = d0[v] - pending[v];
            if (!found || cv < best_c || (cv == best_c && pv < best_p)) {
                found = 1;
                best_c = cv;
                best_p = pv;
                best_v = v;
                if (parent_chain(bpar, v, nn, &res_a, &cap_a, &len_a) < 0 ||
                    parent_chain(fpar, v, nn, &res_b, &cap_b, &len_b) < 0)
                    goto done;
            }
        }
    }
    {
        PyObject *a = mk_array(res_a, found ? (Py_ssize_t)len_a : 0);
        if (a == NULL)
            goto done;
        PyObject *bb = mk_array(res_b, found ? (Py_ssize_t)len_b : 0);
        if (bb == NULL) {
            Py_DECREF(a);
            goto done;
        }
        result = Py_BuildValue("(OLNN)", found ? Py_True : Py_False, (long long)best_v, a, bb);
    }
done:
    PyMem_Free(work);
    PyMem_Free(hv);
    PyMem_Free(order);
    PyMem_Free(heap.a);
    PyMem_Free(bheap.a);
    PyMem_Free(res_a);
    PyMem_Free(res_b);
    bufs_release(&bs);
    return result;
}

/* ------------------------------------------------------------- key paths */

/* grow a column to hold one more element */
static inline int push64(i64 **a, size_t *cap, size_t *len, i64 x)
{
    if (*len == *cap && grow((void **)a, cap, *len + 1, sizeof(i64)) < 0)
        return -1;
    (*a)[(*len)++] = x;
    return 0;
}

static PyObject *ckeys_key_paths(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *o_ptr, *o_nbr, *o_tgt, *o_src;
    if (!PyArg_ParseTuple(args, "OOOO:key_paths", &o_ptr, &o_nbr, &o_tgt, &o_src))
        return NULL;
    Bufs bs;
    bs.n = 0;
    Col ptr = {NULL, 0}, nbr = {NULL, 0}, src = {NULL, 0};
    Flags tgt = {NULL, NULL, 0};
    PyObject *result = NULL;
    i64 *par = NULL, *queue = NULL, *seen = NULL;
    i64 *rptr = NULL, *rcell = NULL, *rhops = NULL, *pptr = NULL, *pcell = NULL;
    size_t crp = 0, lrp = 0, crc = 0, lrc = 0, crh = 0, lrh = 0, cpp = 0, lpp = 0, cpc = 0,
           lpc = 0;
    if (get_col(&bs, o_ptr, "nbr_ptr", &ptr) < 0 || get_col(&bs, o_nbr, "nbr", &nbr) < 0 ||
        get_flags(&bs, o_tgt, "is_target", &tgt) < 0 || get_col(&bs, o_src, "sources", &src) < 0)
        goto done;
    if (ptr.len < 1) {
        bad_len("nbr_ptr", ptr.len, 1);
        goto done;
    }
    const size_t nc = (size_t)ptr.len - 1;
    if (check_ptr("nbr_ptr", &ptr, (Py_ssize_t)nc, nbr.len, "nbr", 0) < 0 ||
        check_range("nbr", &nbr, 0, (i64)nc) < 0 || check_range("sources", &src, 0, (i64)nc) < 0)
        goto done;
    if (tgt.len != (Py_ssize_t)nc) {
        bad_len("is_target", tgt.len, (Py_ssize_t)nc);
        goto done;
    }
    par = alloc(nc, sizeof(i64));
    queue = alloc(nc, sizeof(i64));
    seen = alloc(nc, sizeof(i64));
    if (!par || !queue || !seen)
        goto done;
    for (size_t x = 0; x < nc; x++)
        seen[x] = -1;
    if (push64(&rptr, &crp, &lrp, 0) < 0 || push64(&pptr, &cpp, &lpp, 0) < 0)
        goto done;
    for (Py_ssize_t k = 0; k < src.len; k++) {
        /* breadth-first from c through non-target cells, a level at a time (FIFO order);
         * par[x] = -2: not reached; each target once, with the path that found it */
        i64 c = src.p[k];
        for (size_t x = 0; x < nc; x++)
            par[x] = -2;
        size_t qh = 0, qt = 0;
        for (i64 j = ptr.p[c]; j < ptr.p[c + 1]; j++) {
            i64 v = nbr.p[j];
            if (!flag(&tgt, v) && par[v] == -2) {
                par[v] = c;
                queue[qt++] = v;
            }
        }
        i64 d = 1;
        while (qh < qt) {
            size_t end = qt;
            for (; qh < end; qh++) {
                i64 u = queue[qh];
                for (i64 j = ptr.p[u]; j < ptr.p[u + 1]; j++) {
                    i64 v = nbr.p[j];
                    if (flag(&tgt, v)) {
                        if (seen[v] == k)
                            continue;
                        seen[v] = k;
                        /* the path v, u, par[u], .. up to c, stored from c */
                        size_t start = lpc;
                        if (push64(&pcell, &cpc, &lpc, v) < 0 || push64(&pcell, &cpc, &lpc, u) < 0)
                            goto done;
                        while (pcell[lpc - 1] != c) {
                            if (lpc - start > nc + 1) {
                                PyErr_SetString(PyExc_RuntimeError, "key_paths: a parent loop");
                                goto done;
                            }
                            if (push64(&pcell, &cpc, &lpc, par[pcell[lpc - 1]]) < 0)
                                goto done;
                        }
                        for (size_t a = start, b = lpc - 1; a < b; a++, b--) {
                            i64 t = pcell[a];
                            pcell[a] = pcell[b];
                            pcell[b] = t;
                        }
                        if (push64(&pptr, &cpp, &lpp, (i64)lpc) < 0 ||
                            push64(&rcell, &crc, &lrc, v) < 0 ||
                            push64(&rhops, &crh, &lrh, d + 1) < 0)
                            goto done;
                    } else if (par[v] == -2) {
                        par[v] = u;
                        queue[qt++] = v;
                    }
                }
            }
            d++;
        }
        if (push64(&rptr, &crp, &lrp, (i64)lrc) < 0)
            goto done;
    }
    {
        PyObject *cols[5] = {mk_array(rptr, (Py_ssize_t)lrp), NULL, NULL, NULL, NULL};
        if (cols[0] != NULL)
            cols[1] = mk_array(rcell, (Py_ssize_t)lrc);
        if (cols[1] != NULL)
            cols[2] = mk_array(rhops, (Py_ssize_t)lrh);
        if (cols[2] != NULL)
            cols[3] = mk_array(pptr, (Py_ssize_t)lpp);
        if (cols[3] != NULL)
            cols[4] = mk_array(pcell, (Py_ssize_t)lpc);
        if (cols[4] == NULL) {
            for (int j = 0; j < 5; j++)
                Py_XDECREF(cols[j]);
            goto done;
        }
        result = Py_BuildValue("(NNNNN)", cols[0], cols[1], cols[2], cols[3], cols[4]);
    }
done:
    PyMem_Free(par);
    PyMem_Free(queue);
    PyMem_Free(seen);
    PyMem_Free(rptr);
    PyMem_Free(rcell);
    PyMem_Free(rhops);
    PyMem_Free(pptr);
    PyMem_Free(pcell);
    bufs_release(&bs);
    return result;
}

/* breadth-first tree from one source (graphs.bfs_tree): fewest moves and parent */
static PyObject *ckeys_bfs(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *o_ptr, *o_nbr;
    Py_ssize_t source;
    if (!PyArg_ParseTuple(args, "OOn:bfs", &o_ptr, &o_nbr, &source))
        return NULL;
    Bufs bs;
    bs.n = 0;
    Col ptr = {NULL, 0}, nbr = {NULL, 0};
    PyObject *result = NULL;
    i64 *dist = NULL, *par = NULL, *queue = NULL;
    if (get_col(&bs, o_ptr, "nbr_ptr", &ptr) < 0 || get_col(&bs, o_nbr, "nbr", &nbr) < 0)
        goto done;
    if (ptr.len < 1) {
        bad_len("nbr_ptr", ptr.len, 1);
        goto done;
    }
    const size_t nc = (size_t)ptr.len - 1;
    if (check_ptr("nbr_ptr", &ptr, (Py_ssize_t)nc, nbr.len, "nbr", 0) < 0 ||
        check_range("nbr", &nbr, 0, (i64)nc) < 0)
        goto done;
    if (source < 0 || (size_t)source >= nc) {
        PyErr_Format(PyExc_ValueError, "source = %zd: out of range [0, %zd)", source,
                     (Py_ssize_t)nc);
        goto done;
    }
    dist = alloc(nc, sizeof(i64));
    par = alloc(nc, sizeof(i64));
    queue = alloc(nc, sizeof(i64));
    if (!dist || !par || !queue)
        goto done;
    for (size_t x = 0; x < nc; x++)
        dist[x] = par[x] = -1;
    size_t qh = 0, qt = 0;
    dist[source] = 0;
    queue[qt++] = source;
    while (qh < qt) {
        i64 u = queue[qh++];
        for (i64 j = ptr.p[u]; j < ptr.p[u + 1]; j++) {
            i64 v = nbr.p[j];
            if (dist[v] == -1) {
                dist[v] = dist[u] + 1;
                par[v] = u;
                queue[qt++] = v;
            }
        }
    }
    {
        PyObject *d = mk_array(dist, (Py_ssize_t)nc);
        PyObject *p = d ? mk_array(par, (Py_ssize_t)nc) : NULL;
        if (p == NULL) {
            Py_XDECREF(d);
            goto done;
        }
        result = Py_BuildValue("(NN)", d, p);
    }
done:
    PyMem_Free(dist);
    PyMem_Free(par);
    PyMem_Free(queue);
    bufs_release(&bs);
    return result;
}

/* ------------------------------------------------------------- module */

PyDoc_STRVAR(explore_doc,
"explore(radix, gbase, grp_ptr, grp_mask, opt_ptr, o_new, o_cost, o_rs, o_ready, pos_r,\n"
"        pos_b, pos_tgt, pos_pend, letters, step_ok, pl_row, pl_pre, pl_per, pe_ptr, pe_q2,\n"
"        pe_acc, pe_t, pe_long, left0, init_q, nq, max_states, deadline)\n"
"--\n\n"
"Dijkstra over the abstract product, as _kernels.explore_kernel.\n\n"
"Return (status, positions, q, d0, par0, ptr, dst, cost, acc, pending, tgts): status 0\n"
"with array('q') columns (positions and tgts: n a node), or 1 (past max_states) or 2\n"
"(past the deadline, a time.monotonic() value; inf: none) with None columns.");

PyDoc_STRVAR(cycle_doc,
"cycle(ptr, dst, cost, acc, d0, pending, tgts, fars, n, kmax)\n"
"--\n\n"
"The cheapest accepting cycle, as _kernels.cycle_kernel: (found, v, v .. a, v .. b\n"
"reversed). tgts: n a node; fars: float64, n x kmax x kmax (robot i's key distances).");

PyDoc_STRVAR(key_paths_doc,
"key_paths(nbr_ptr, nbr, is_target, sources)\n"
"--\n\n"
"KeyRobot._search from every source: breadth-first through non-target cells (cells\n"
"0 .. N-1, neighbours nbr[nbr_ptr[x]:nbr_ptr[x+1]] in move order). Return (res_ptr,\n"
"res_cell, res_hops, path_ptr, path_cells): source k's results are res_ptr[k] ..\n"
"res_ptr[k+1], result r's path (from the source) path_cells[path_ptr[r]:path_ptr[r+1]].");

PyDoc_STRVAR(bfs_doc,
"bfs(nbr_ptr, nbr, source)\n"
"--\n\n"
"graphs.bfs_tree over cells 0 .. N-1 (FIFO, neighbours in move order): (dist, par)\n"
"array('q') columns, -1 where not reached (par: also at the source).");

static PyMethodDef ckeys_methods[] = {
    {"explore", ckeys_explore, METH_VARARGS, explore_doc},
    {"cycle", ckeys_cycle, METH_VARARGS, cycle_doc},
    {"key_paths", ckeys_key_paths, METH_VARARGS, key_paths_doc},
    {"bfs", ckeys_bfs, METH_VARARGS, bfs_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef ckeys_module = {
    PyModuleDef_HEAD_INIT,
    "_ckeys",
    "The key abstraction's search in C (the same graph and cycle as the numba kernels).",
    -1,
    ckeys_methods,
    NULL,
    NULL,
    NULL,
    NULL,
};

PyMODINIT_FUNC PyInit__ckeys(void)
{
    PyObject *mod = PyModule_Create(&ckeys_module);
    if (mod == NULL)
        return NULL;
    if (array_type == NULL) {
        PyObject *array = PyImport_ImportModule("array");
        if (array == NULL) {
            Py_DECREF(mod);
            return NULL;
        }
        array_type = PyObject_GetAttrString(array, "array");
        Py_DECREF(array);
        if (array_type == NULL) {
            Py_DECREF(mod);
            return NULL;
        }
    }
    if (PyModule_AddIntConstant(mod, "ABI", 1) < 0) {
        Py_DECREF(mod);
        return NULL;
    }
    return mod;
}
