/* Shared by both cells, for one floating-point type (see recurrent_cell.h): vector types, exp,
 * the matrix products, padding, the layer's buffers and the weight-gradient passes. */

typedef REAL NAME(vec) __attribute__((vector_size(VBYTES)));
typedef INT NAME(ivec) __attribute__((vector_size(VBYTES)));
#define V NAME(vec)
#define VI NAME(ivec)
#define VL ((int)(VBYTES / sizeof(REAL)))
#define NVH CEIL(H, VL)            /* vectors per padded gate */
#define HP (NVH * VL)              /* padded gate width */
#define NBH MIN(8, MAX(1, 24 / NVH)) /* block rows of the backward products */
#define LOAD(p) (*(const V*)(p))
#define STORE(p, v) (*(V*)(p) = (v))

ALWAYS V NAME(splat)(REAL s) { return (V){0} + s; }
ALWAYS V NAME(select)(VI mask, V a, V b) { return (V)((mask & (VI)a) | (~mask & (VI)b)); }

/* exp(x): x = n ln2 + r with n = round(x log2e), exp(r) by its Taylor polynomial (|r| <= ln2/2;
 * degree 6 for float, 12 for double: at the type's rounding), times 2^n. With AVX-512, rounding
 * and scaling by 2^n are one instruction each (vrndscale, vscalef: exact, and 0 for very
 * negative x), so only the upper clamp is kept (sigmoid's reciprocal needs a finite sum).
 * Elsewhere n is rounded by adding 1.5 * 2^mantissa, whose sum has unit spacing; its bits are
 * read as an integer, which no floating-point simplification (-ffast-math) can fold away. */
ALWAYS V NAME(vexp_poly)(V r) {
    REAL coef = 1;
    for (int k = 1; k <= POLY_DEGREE; ++k) coef /= k; /* 1/degree!, folded by the compiler */
    V p = NAME(splat)(coef);
    for (int k = POLY_DEGREE - 1; k >= 0; --k) {
        coef *= (REAL)(k + 1);
        p = p * r + coef;
    }
    return p;
}
#if VBYTES == 64
ALWAYS V NAME(vexp)(V x) {
    x = (V)VMIN(x, NAME(splat)(EXP_MAX));
    const V n = (V)VROUND(x * (REAL)1.44269504088896340736);
    const V r = x - n * (REAL)0.693145751953125 - n * (REAL)1.42860682030941723212e-6;
    return (V)VSCALEF(NAME(vexp_poly)(r), n);
}
#else
ALWAYS V NAME(vexp)(V x) {
    const V hi = NAME(splat)(EXP_MAX), lo = NAME(splat)(EXP_MIN), magic = NAME(splat)(ROUND_MAGIC);
    x = NAME(select)(x > hi, hi, x);
    x = NAME(select)(x < lo, lo, x);
    const VI shifted = (VI)(x * (REAL)1.44269504088896340736 + magic);
    const VI n = shifted - (VI)magic;
    const V nf = __builtin_convertvector(n, V);
    const V r = x - nf * (REAL)0.693145751953125 - nf * (REAL)1.42860682030941723212e-6;
    return NAME(vexp_poly)(r) * (V)((n + EXP_BIAS) << MANTISSA);
}
#endif
ALWAYS V NAME(vsigmoid)(V x) { return (REAL)1 / ((REAL)1 + NAME(vexp)(-x)); }
ALWAYS V NAME(vtanh)(V x) { return (REAL)2 / ((REAL)1 + NAME(vexp)((REAL)-2 * x)) - (REAL)1; }

/* out[bb, :nv*VL] (=|+=) bias + in[bb, :kdim] @ wt for nb rows; wt (kdim, nv*VL), rows of `in`
 * ld apart. Tiles of nb rows x nj vectors stay in registers while k runs. */
ALWAYS void NAME(rows_wt)(int nv, int nj, int nb, int kdim, const REAL* restrict in, int ld,
                          const REAL* restrict wt, const REAL* restrict bias, int accumulate,
                          REAL* restrict out) {
    const int gp = nv * VL;
    for (int jt = 0; jt < nv; jt += nj) {
        V acc[8][6];
        UNROLL for (int bb = 0; bb < nb; ++bb)
            UNROLL for (int v = 0; v < nj; ++v) {
                V a = accumulate ? LOAD(out + bb * gp + (jt + v) * VL) : NAME(splat)(0);
                acc[bb][v] = bias ? a + LOAD(bias + (jt + v) * VL) : a;
            }
        for (int k = 0; k < kdim; ++k) {
            V w[6];
            UNROLL for (int v = 0; v < nj; ++v) w[v] = LOAD(wt + (size_t)k * gp + (jt + v) * VL);
            UNROLL for (int bb = 0; bb < nb; ++bb) {
                const REAL s = in[bb * ld + k];
                UNROLL for (int v = 0; v < nj; ++v) acc[bb][v] += s * w[v];
            }
        }
        UNROLL for (int bb = 0; bb < nb; ++bb)
            UNROLL for (int v = 0; v < nj; ++v) STORE(out + bb * gp + (jt + v) * VL, acc[bb][v]);
    }
}

/* out[bb, :HP] += sum over gates and k < kdim of in[bb * ld + gate * HP + k] * w[gate * kdim + k, :HP],
 * for NBH rows: the gradient through a weight matrix w (ng * kdim, HP) back to its input. */
ALWAYS void NAME(rows_w)(int ng, int kdim, int ld, const REAL* restrict in, const REAL* restrict w,
                         REAL* restrict out) {
    V acc[NBH][NVH];
    UNROLL for (int bb = 0; bb < NBH; ++bb)
        UNROLL for (int v = 0; v < NVH; ++v) acc[bb][v] = LOAD(out + bb * HP + v * VL);
    for (int gate = 0; gate < ng; ++gate)
        for (int u = 0; u < kdim; ++u) {
            const REAL* wj = w + (size_t)(gate * kdim + u) * HP;
            V wv[NVH];
            UNROLL for (int v = 0; v < NVH; ++v) wv[v] = LOAD(wj + v * VL);
            UNROLL for (int bb = 0; bb < NBH; ++bb) {
                const REAL s = in[bb * ld + gate * HP + u];
                UNROLL for (int v = 0; v < NVH; ++v) acc[bb][v] += s * wv[v];
            }
        }
    UNROLL for (int bb = 0; bb < NBH; ++bb)
        UNROLL for (int v = 0; v < NVH; ++v) STORE(out + bb * HP + v * VL, acc[bb][v]);
}

/* dwt[k, :nv*VL] += sum over n rows of in[r * ld + k] * d[r, :]: a weight gradient, accumulated.
 * Tiles of KT k's x nj vectors stay in registers while the rows run, so dwt is read and written
 * once per call: the backward passes several steps' rows at once (DEFER), not one step's. */
ALWAYS void NAME(acc_outer)(int nv, int kdim, int n, const REAL* restrict in, int ld, const REAL* restrict d,
                            REAL* restrict dwt) {
    enum { KT = 4 };
    const int gp = nv * VL, nj = nv % 4 == 0 ? 4 : nv % 3 == 0 ? 3 : nv % 2 == 0 ? 2 : 1;
    for (int jt = 0; jt < nv; jt += nj) {
        int k = 0;
        for (; k + KT <= kdim; k += KT) {
            V acc[KT][4];
            UNROLL for (int kk = 0; kk < KT; ++kk)
                UNROLL for (int v = 0; v < nj; ++v) acc[kk][v] = LOAD(dwt + (size_t)(k + kk) * gp + (jt + v) * VL);
            for (int r = 0; r < n; ++r) {
                V dv[4];
                UNROLL for (int v = 0; v < nj; ++v) dv[v] = LOAD(d + (size_t)r * gp + (jt + v) * VL);
                UNROLL for (int kk = 0; kk < KT; ++kk) {
                    const REAL s = in[(size_t)r * ld + k + kk];
                    UNROLL for (int v = 0; v < nj; ++v) acc[kk][v] += s * dv[v];
                }
            }
            UNROLL for (int kk = 0; kk < KT; ++kk)
                UNROLL for (int v = 0; v < nj; ++v) STORE(dwt + (size_t)(k + kk) * gp + (jt + v) * VL, acc[kk][v]);
        }
        for (; k < kdim; ++k) {
            V acc[4];
            UNROLL for (int v = 0; v < nj; ++v) acc[v] = LOAD(dwt + (size_t)k * gp + (jt + v) * VL);
            for (int r = 0; r < n; ++r) {
                const REAL s = in[(size_t)r * ld + k];
                UNROLL for (int v = 0; v < nj; ++v) acc[v] += s * LOAD(d + (size_t)r * gp + (jt + v) * VL);
            }
            UNROLL for (int v = 0; v < nj; ++v) STORE(dwt + (size_t)k * gp + (jt + v) * VL, acc[v]);
        }
    }
}

/* b[:nv*VL] += the sum of n rows of d (a bias gradient). */
ALWAYS void NAME(acc_rows)(int nv, int n, const REAL* restrict d, REAL* restrict b) {
    for (int v = 0; v < nv; ++v) {
        V acc = LOAD(b + v * VL);
        for (int r = 0; r < n; ++r) acc += LOAD(d + (size_t)r * nv * VL + v * VL);
        STORE(b + v * VL, acc);
    }
}

/* Gate-padded copies: W (G, I) -> W^T (I, ng*HP) and bias (G) -> (ng*HP); W (G, H) -> (G, HP). */
static void NAME(pad_t)(int ng, int in, const REAL* w, REAL* wt) {
    for (int gate = 0; gate < ng; ++gate)
        for (int u = 0; u < H; ++u)
            for (int k = 0; k < in; ++k) wt[(size_t)k * ng * HP + gate * HP + u] = w[(size_t)(gate * H + u) * in + k];
}
static void NAME(pad_bias)(int ng, const REAL* b, REAL* bp) {
    for (int gate = 0; gate < ng; ++gate)
        for (int u = 0; u < H; ++u) bp[gate * HP + u] = b[gate * H + u];
}
/* n rows of H values <-> n rows of HP. */
static void NAME(pad_rows)(int n, const REAL* w, REAL* wp) {
    for (int j = 0; j < n; ++j) memcpy(wp + (size_t)j * HP, w + (size_t)j * H, sizeof(REAL) * H);
}
static void NAME(unpad_rows)(int n, const REAL* wp, REAL* w) {
    for (int j = 0; j < n; ++j) memcpy(w + (size_t)j * H, wp + (size_t)j * HP, sizeof(REAL) * H);
}
/* A block's rows: dst[bb, :H] = src[idx[bb], :H] (gather) and back (scatter), blocks HP apart. */
static inline void NAME(gather_rows)(int nb, const int* idx, const REAL* src, REAL* dst) {
    for (int bb = 0; bb < nb; ++bb) memcpy(dst + bb * HP, src + (size_t)idx[bb] * H, sizeof(REAL) * H);
}
static inline void NAME(scatter_rows)(int nb, const int* idx, const REAL* src, REAL* dst) {
    for (int bb = 0; bb < nb; ++bb) memcpy(dst + (size_t)idx[bb] * H, src + bb * HP, sizeof(REAL) * H);
}
/* Inverse of pad_t / pad_bias for gradients. */
static void NAME(unpad_t)(int ng, int in, const REAL* wt, REAL* w) {
    for (int gate = 0; gate < ng; ++gate)
        for (int u = 0; u < H; ++u)
            for (int k = 0; k < in; ++k) w[(size_t)(gate * H + u) * in + k] = wt[(size_t)k * ng * HP + gate * HP + u];
}
static void NAME(unpad_bias)(int ng, const REAL* bp, REAL* b) {
    for (int gate = 0; gate < ng; ++gate)
        for (int u = 0; u < H; ++u) b[gate * H + u] = bp[gate * HP + u];
}
/* Gate-padded row (ng*HP) <-> PyTorch row (ng*H). */
static inline void NAME(split)(int ng, const REAL* src, REAL* dst) {
    for (int gate = 0; gate < ng; ++gate) memcpy(dst + gate * HP, src + gate * H, sizeof(REAL) * H);
}
/* n values (zeros when src is NULL) to a row of a saved array. With `stream` (arrays far larger
 * than a core's cache) aligned rows go by non-temporal stores, which skip reading each destination
 * line first: the 64-unit bank's forward went from 94 to 56 ms (measured). */
ALWAYS void NAME(put)(int stream, REAL* dst, const REAL* src, int n) {
#if VBYTES == 64
    if (stream && (uintptr_t)dst % VBYTES == 0 && n % VL == 0) {
        for (int i = 0; i < n; i += VL) VSTREAM(dst + i, src ? LOAD(src + i) : NAME(splat)(0));
        return;
    }
#endif
    (void)stream;
    if (src) memcpy(dst, src, sizeof(REAL) * (size_t)n);
    else memset(dst, 0, sizeof(REAL) * (size_t)n);
}
static inline void NAME(join)(int stream, int ng, const REAL* src, REAL* dst) {
    for (int gate = 0; gate < ng; ++gate) NAME(put)(stream, dst + gate * H, src + gate * HP, H);
}

/* Weights of all K groups, padded, and the gradient accumulators. */
struct NAME(layer) {
    int T, B, Bg, K, I, ng;
    int stream; /* saved arrays far larger than the cache: non-temporal stores (see put) */
    int slots;  /* threads over one group's blocks */
    int accs;   /* weight-gradient accumulators per group: one per block when K == 1 (the blocks may run
                 * on any number of threads; summed in block order, so the result does not depend on
                 * the thread count), else one (the group's blocks run in order on one thread) */
    const int* len;
    const REAL* dlast; /* backward, last-state mode: (B, H) gradient of each sequence's last state */
    REAL *wih_t, *whh_t, *bih, *bhh; /* forward: (K, I, GP), (K, H, GP), (K, GP), (K, GP) */
    REAL *whh_p, *wih_p;             /* backward: (K, G, HP); wih_p only when dx is wanted */
    REAL *dwih_t, *dwhh_t, *dbih, *dbhh; /* per accumulator: (accs, K, ...), summed into the first */
};

static void NAME(layer_forward_weights)(struct NAME(layer)* L, const REAL* w_ih, const REAL* b_ih,
                                        const REAL* w_hh, const REAL* b_hh) {
    const int ng = L->ng, G = ng * H, GP = ng * HP, I = L->I, K = L->K;
    L->wih_t = scratch(sizeof(REAL) * (size_t)K * I * GP);
    L->whh_t = scratch(sizeof(REAL) * (size_t)K * H * GP);
    L->bih = scratch(sizeof(REAL) * (size_t)K * GP);
    L->bhh = scratch(sizeof(REAL) * (size_t)K * GP);
    for (int g = 0; g < K; ++g) {
        NAME(pad_t)(ng, I, w_ih + (size_t)g * G * I, L->wih_t + (size_t)g * I * GP);
        NAME(pad_t)(ng, H, w_hh + (size_t)g * G * H, L->whh_t + (size_t)g * H * GP);
        NAME(pad_bias)(ng, b_ih + (size_t)g * G, L->bih + (size_t)g * GP);
        NAME(pad_bias)(ng, b_hh + (size_t)g * G, L->bhh + (size_t)g * GP);
    }
}

static void NAME(layer_backward_buffers)(struct NAME(layer)* L, const REAL* w_ih, const REAL* w_hh, int want_dx) {
    const int ng = L->ng, G = ng * H, GP = ng * HP, I = L->I, K = L->K;
    L->whh_p = scratch(sizeof(REAL) * (size_t)K * G * HP);
    L->wih_p = want_dx ? scratch(sizeof(REAL) * (size_t)K * G * HP) : NULL;
    for (int g = 0; g < K; ++g) {
        NAME(pad_rows)(G, w_hh + (size_t)g * G * H, L->whh_p + (size_t)g * G * HP);
        if (want_dx) NAME(pad_rows)(G, w_ih + (size_t)g * G * H, L->wih_p + (size_t)g * G * HP);
    }
    const size_t S = (size_t)MAX(1, L->accs);
    L->dwih_t = scratch(sizeof(REAL) * S * K * I * GP);
    L->dwhh_t = scratch(sizeof(REAL) * S * K * H * GP);
    L->dbih = scratch(sizeof(REAL) * S * K * GP);
    L->dbhh = scratch(sizeof(REAL) * S * K * GP);
}

/* The accumulators' weight gradients summed into the first, in block order: the same bytes for any
 * thread count. */
static void NAME(reduce_slots)(struct NAME(layer)* L) {
    const size_t GP = (size_t)L->ng * HP, K = (size_t)L->K;
    REAL* arrays[4] = {L->dwih_t, L->dwhh_t, L->dbih, L->dbhh};
    const size_t sizes[4] = {K * L->I * GP, K * H * GP, K * GP, K * GP};
    for (int a = 0; a < 4; ++a)
        for (int s = 1; s < L->accs; ++s)
            for (size_t i = 0; i < sizes[a]; ++i) arrays[a][i] += arrays[a][(size_t)s * sizes[a] + i];
}

static void NAME(layer_gradients_out)(struct NAME(layer)* L, REAL* dw_ih, REAL* dw_hh, REAL* db_ih, REAL* db_hh) {
    const int ng = L->ng, G = ng * H, GP = ng * HP, I = L->I;
    for (int g = 0; g < L->K; ++g) {
        NAME(unpad_t)(ng, I, L->dwih_t + (size_t)g * I * GP, dw_ih + (size_t)g * G * I);
        NAME(unpad_t)(ng, H, L->dwhh_t + (size_t)g * H * GP, dw_hh + (size_t)g * G * H);
        NAME(unpad_bias)(ng, L->dbih + (size_t)g * GP, db_ih + (size_t)g * G);
        NAME(unpad_bias)(ng, L->dbhh + (size_t)g * GP, db_hh + (size_t)g * G);
    }
}

static void NAME(layer_free)(struct NAME(layer)* L) {
    free(L->wih_t); free(L->whh_t); free(L->bih); free(L->bhh); free(L->whh_p); free(L->wih_p);
    free(L->dwih_t); free(L->dwhh_t); free(L->dbih); free(L->dbhh);
}

/* The block's input rows at step t (consecutive in the time-major layout), zero past nb. */
static inline const REAL* NAME(input_rows)(const struct NAME(layer)* L, REAL* xl, const REAL* x, int t, const int* idx,
                                           int nb, int rows) {
    for (int bb = 0; bb < nb; ++bb)
        memcpy(xl + (size_t)bb * L->I, x + ((size_t)t * L->B + idx[bb]) * L->I, sizeof(REAL) * L->I);
    memset(xl + (size_t)nb * L->I, 0, sizeof(REAL) * (size_t)(rows - nb) * L->I);
    return xl;
}

static inline int NAME(any_live)(const int* len, int t, const int* idx, int nb) {
    for (int bb = 0; bb < nb; ++bb)
        if (!done(len, t, idx[bb])) return 1;
    return 0;
}

/* Loads the cache lines of n values ahead of use. The backward reads each saved array one row per
 * sequence, a whole step (B rows) apart: a stride the hardware prefetcher does not follow. */
ALWAYS void NAME(prefetch)(const REAL* p, int n) {
    for (int i = 0; i < n; i += (int)(64 / sizeof(REAL))) __builtin_prefetch(p + i);
}

/* The saved rows a backward step at t - 1 reads (gates, aux: the cell / ghn row, the previous
 * state), fetched one step ahead when the arrays are streamed (far larger than the cache). */
ALWAYS void NAME(prefetch_step)(const struct NAME(layer)* L, int ng, int t, const int* idx, int nb,
                                 const REAL* dout, const REAL* out, const REAL* gates, const REAL* aux) {
    if (!L->stream || t < 1) return;
    for (int bb = 0; bb < nb; ++bb) {
        if (done(L->len, t - 1, idx[bb])) continue;
        const size_t o = (size_t)(t - 1) * L->B + idx[bb];
        NAME(prefetch)(gates + o * ng * H, ng * H);
        NAME(prefetch)(aux + o * H, H);
        if (dout) NAME(prefetch)(dout + o * H, H);
        if (t > 1) {
            NAME(prefetch)(out + (o - L->B) * H, H);
            if (ng == 4) NAME(prefetch)(aux + (o - L->B) * H, H); /* LSTM: the previous cell */
        }
    }
}

/* The gradient reaching sequence b's output at step t: dout's row, or in last-state mode (dout
 * NULL) dlast's row at the sequence's last valid step and zero elsewhere, so that no dense
 * (T, B, H) gradient of mostly zeros has to be built and read. */
static inline void NAME(output_grad)(const struct NAME(layer)* L, const REAL* dout, int t, int b, REAL* dy) {
    if (dout) memcpy(dy, dout + ((size_t)t * L->B + b) * H, sizeof(REAL) * H);
    else if (t == (L->len ? L->len[b] : L->T) - 1) memcpy(dy, L->dlast + (size_t)b * H, sizeof(REAL) * H);
    else memset(dy, 0, sizeof(REAL) * H);
}

/* A step where all of a block's sequences have ended: zero input gradients for its rows. */
static inline void NAME(clear_step)(const struct NAME(layer)* L, int ng, int t, const int* idx, int nb, REAL* dx,
                                    REAL* dgi) {
    for (int bb = 0; bb < nb; ++bb) {
        const size_t o = (size_t)t * L->B + idx[bb];
        if (dx) memset(dx + o * L->I, 0, sizeof(REAL) * L->I);
        if (dgi) memset(dgi + o * ng * H, 0, sizeof(REAL) * ng * H);
    }
}

/* What one backward step leaves besides the state gradient, for the block's NBH rows: dx (via
 * w_ih, when wanted), dgi (when wanted), and the step's input rows copied to xr for the deferred
 * weight gradients. di: the gate gradients at the input. */
ALWAYS void NAME(step_gradients)(const struct NAME(layer)* L, REAL* xr, int ng, int t, const int* idx, int nb,
                                 const REAL* x, const REAL* di, const REAL* wih, REAL* dx, REAL* dgi) {
    const int B = L->B, I = L->I, G = ng * H, GP = ng * HP;
    if (dx) {
        REAL ALIGNED dxl[NBH * HP];
        memset(dxl, 0, sizeof dxl);
        NAME(rows_w)(ng, H, ng * HP, di, wih, dxl);
        for (int bb = 0; bb < nb; ++bb) memcpy(dx + ((size_t)t * B + idx[bb]) * I, dxl + bb * HP, sizeof(REAL) * I);
    }
    if (dgi)
        for (int bb = 0; bb < nb; ++bb) NAME(join)(L->stream, ng, di + bb * GP, dgi + ((size_t)t * B + idx[bb]) * G);
    NAME(input_rows)(L, xr, x, t, idx, nb, NBH);
}

/* Steps whose rows one weight-gradient pass takes: the accumulators are read and written once per
 * DEFER steps (each step's NBH rows alone gave too few multiply-adds per accumulator access). */
#define DEFER 8

/* dW_hh, dW_ih and the bias gradients from n rows of several steps: previous states hp, inputs xr,
 * gate gradients di (at the input) and dh (at W_hh h; dbh NULL when it equals dbi, as for an LSTM). */
ALWAYS void NAME(weight_gradients)(const struct NAME(layer)* L, int ng, int n, const REAL* xr, const REAL* hp,
                                   const REAL* di, const REAL* dh, REAL* dwih, REAL* dwhh, REAL* dbi, REAL* dbh) {
    const int NV = ng * NVH;
    NAME(acc_outer)(NV, H, n, hp, HP, dh, dwhh);
    NAME(acc_outer)(NV, L->I, n, xr, L->I, di, dwih);
    NAME(acc_rows)(NV, n, di, dbi);
    if (dbh) NAME(acc_rows)(NV, n, dh, dbh);
}

#define GP3 (3 * HP)
#define NV3 (3 * NVH)
#define NJ3 TILE(NV3)
#define NB3 MIN(8, MAX(1, 24 / NJ3))
#define GP4 (4 * HP)
#define NV4 (4 * NVH)
#define NJ4 TILE(NV4)
#define NB4 MIN(8, MAX(1, 24 / NJ4))

