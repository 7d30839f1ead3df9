/* The layer kernels for one floating-point type; included by recurrent.c once per type with
 * REAL, INT (same-width integer), NAME(x) (type suffix), and the exponential's constants. */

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
    int slots;  /* threads over one group's blocks; each accumulates weight gradients in its slot */
    const int* len;
    const REAL* dlast; /* backward, last-state mode: (B, H) gradient of each sequence's last state */
    REAL *wih_t, *whh_t, *bih, *bhh; /* forward: (K, I, GP), (K, H, GP), (K, GP), (K, GP) */
    REAL *whh_p, *wih_p;             /* backward: (K, G, HP); wih_p only when dx is wanted */
    REAL *dwih_t, *dwhh_t, *dbih, *dbhh; /* per slot: (slots, K, ...), summed into slot 0 */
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
    const size_t S = (size_t)MAX(1, L->slots);
    L->dwih_t = scratch(sizeof(REAL) * S * K * I * GP);
    L->dwhh_t = scratch(sizeof(REAL) * S * K * H * GP);
    L->dbih = scratch(sizeof(REAL) * S * K * GP);
    L->dbhh = scratch(sizeof(REAL) * S * K * GP);
}

/* The slots' weight gradients summed into slot 0, in slot order (deterministic for a thread count). */
static void NAME(reduce_slots)(struct NAME(layer)* L) {
    const size_t GP = (size_t)L->ng * HP, K = (size_t)L->K;
    REAL* arrays[4] = {L->dwih_t, L->dwhh_t, L->dbih, L->dbhh};
    const size_t sizes[4] = {K * L->I * GP, K * H * GP, K * GP, K * GP};
    for (int a = 0; a < 4; ++a)
        for (int s = 1; s < L->slots; ++s)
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

/* ---- GRU ------------------------------------------------------------------------------------ */
static void NAME(gru_forward_block)(const struct NAME(layer)* L, REAL* xl, int g, const int* idx, int nb, const REAL* x,
                                    const REAL* h0, REAL* out, REAL* gates, REAL* ghn) {
    enum { G = 3 * H };
    const int B = L->B, I = L->I;
    const REAL *wih = L->wih_t + (size_t)g * I * GP3, *whh = L->whh_t + (size_t)g * H * GP3;
    const REAL *bi = L->bih + (size_t)g * GP3, *bh = L->bhh + (size_t)g * GP3;
    REAL ALIGNED hl[NB3 * HP], ALIGNED gx[NB3 * GP3], ALIGNED gh[NB3 * GP3];
    memset(hl, 0, sizeof hl);
    NAME(gather_rows)(nb, idx, h0, hl);
    for (int t = 0; t < L->T; ++t) {
        const int live = NAME(any_live)(L->len, t, idx, nb);
        if (live) {
            const REAL* xr = NAME(input_rows)(L, xl, x, t, idx, nb, NB3);
            NAME(rows_wt)(NV3, NJ3, NB3, I, xr, I, wih, bi, 0, gx);
            NAME(rows_wt)(NV3, NJ3, NB3, H, hl, HP, whh, bh, 0, gh);
            /* Gates of all rows at once (padding and finished rows compute on harmless values);
             * they overwrite gx. */
            UNROLL for (int bb = 0; bb < NB3; ++bb)
                UNROLL for (int v = 0; v < NVH; ++v) {
                    REAL *ax = gx + bb * GP3 + v * VL, *h = hl + bb * HP + v * VL;
                    const REAL* ah = gh + bb * GP3 + v * VL;
                    const V r = NAME(vsigmoid)(LOAD(ax) + LOAD(ah));
                    const V z = NAME(vsigmoid)(LOAD(ax + HP) + LOAD(ah + HP));
                    const V n = NAME(vtanh)(LOAD(ax + 2 * HP) + r * LOAD(ah + 2 * HP));
                    STORE(ax, r); STORE(ax + HP, z); STORE(ax + 2 * HP, n);
                    STORE(h, ((REAL)1 - z) * n + z * LOAD(h));
                }
        }
        for (int bb = 0; bb < nb; ++bb) {
            const size_t o = (size_t)t * B + idx[bb];
            if (!live || done(L->len, t, idx[bb])) {
                NAME(put)(L->stream, out + o * H, NULL, H);  /* gates past a length are never read */
                continue;
            }
            if (gates) {
                NAME(join)(L->stream, 3, gx + bb * GP3, gates + o * G);
                NAME(put)(L->stream, ghn + o * H, gh + bb * GP3 + 2 * HP, H);
            }
            NAME(put)(L->stream, out + o * H, hl + bb * HP, H);
        }
    }
}

static void NAME(gru_backward_block)(const struct NAME(layer)* L, REAL* xl, int g, int slot, const int* idx, int nb,
                                     const REAL* dout,
                                     const REAL* x, const REAL* h0, const REAL* out, const REAL* gates,
                                     const REAL* ghn, REAL* dx, REAL* dgi, REAL* dh0) {
    enum { G = 3 * H };
    const int B = L->B, I = L->I;
    const REAL* whh = L->whh_p + (size_t)g * G * HP;
    const REAL* wih = L->wih_p ? L->wih_p + (size_t)g * G * HP : NULL;
    const size_t gs = (size_t)slot * L->K + g; /* this thread's gradient accumulators for group g */
    REAL *dwih = L->dwih_t + gs * I * GP3, *dwhh = L->dwhh_t + gs * H * GP3;
    REAL *dbi = L->dbih + gs * GP3, *dbh = L->dbhh + gs * GP3;
    /* The last DEFER steps' rows (see weight_gradients), a step's NBH rows per slot. */
    REAL ALIGNED dis[DEFER * NBH * GP3], ALIGNED dhs[DEFER * NBH * GP3], ALIGNED hps[DEFER * NBH * HP];
    REAL ALIGNED dn[NBH * HP], ALIGNED sl[GP3], ALIGNED an[HP], ALIGNED dy[HP];
    REAL ALIGNED dz[NBH * HP];
    /* Zeroed once: live rows overwrite every lane of di, dh and dz each step (padding lanes with
     * zeros) and the first H of hp; a row that has ended stays ended (backward in time: it had
     * not started), so its rows in every slot stay zero. */
    memset(dn, 0, sizeof dn); memset(sl, 0, sizeof sl); memset(an, 0, sizeof an); memset(dy, 0, sizeof dy);
    memset(dis, 0, sizeof dis); memset(dhs, 0, sizeof dhs); memset(hps, 0, sizeof hps); memset(dz, 0, sizeof dz);
    int s = 0; /* slots filled */
    for (int t = L->T - 1; t >= 0; --t) {
        if (!NAME(any_live)(L->len, t, idx, nb)) {
            NAME(clear_step)(L, 3, t, idx, nb, dx, dgi);
            continue;
        }
        REAL *di = dis + s * NBH * GP3, *dh = dhs + s * NBH * GP3, *hp = hps + s * NBH * HP;
        NAME(prefetch_step)(L, 3, t, idx, nb, dout, out, gates, ghn);
        for (int bb = 0; bb < nb; ++bb) {
            const int b = idx[bb];
            const size_t o = (size_t)t * B + b;
            if (done(L->len, t, b)) continue;
            NAME(split)(3, gates + o * G, sl);
            memcpy(an, ghn + o * H, sizeof(REAL) * H);
            NAME(output_grad)(L, dout, t, b, dy);
            memcpy(hp + bb * HP, t ? out + (o - B) * H : h0 + (size_t)b * H, sizeof(REAL) * H);
            REAL *dib = di + bb * GP3, *dhb = dh + bb * GP3;
            UNROLL for (int v = 0; v < NVH; ++v) {
                const int q = v * VL;
                const V r = LOAD(sl + q), z = LOAD(sl + HP + q), n = LOAD(sl + 2 * HP + q);
                const V dhk = LOAD(dy + q) + LOAD(dn + bb * HP + q);
                const V dnp = dhk * ((REAL)1 - z) * ((REAL)1 - n * n);
                const V dzp = dhk * (LOAD(hp + bb * HP + q) - n) * z * ((REAL)1 - z);
                const V drp = dnp * LOAD(an + q) * r * ((REAL)1 - r);
                STORE(dib + q, drp); STORE(dib + HP + q, dzp); STORE(dib + 2 * HP + q, dnp);
                STORE(dhb + q, drp); STORE(dhb + HP + q, dzp); STORE(dhb + 2 * HP + q, dnp * r);
                STORE(dz + bb * HP + q, dhk * z);
            }
        }
        NAME(rows_w)(3, H, GP3, dh, whh, dz);
        memcpy(dn, dz, sizeof dn);
        NAME(step_gradients)(L, xl + (size_t)s * NBH * I, 3, t, idx, nb, x, di, wih, dx, dgi);
        if (++s == DEFER || t == 0) { /* t == 0 is live whenever any step was: the last pass */
            NAME(weight_gradients)(L, 3, s * NBH, xl, hps, dis, dhs, dwih, dwhh, dbi, dbh);
            s = 0;
        }
    }
    NAME(scatter_rows)(nb, idx, dn, dh0);
}

/* ---- LSTM ----------------------------------------------------------------------------------- */
static void NAME(lstm_forward_block)(const struct NAME(layer)* L, REAL* xl, int g, const int* idx, int nb, const REAL* x,
                                     const REAL* h0, const REAL* c0, REAL* out, REAL* cell, REAL* gates) {
    enum { G = 4 * H };
    const int B = L->B, I = L->I;
    const REAL *wih = L->wih_t + (size_t)g * I * GP4, *whh = L->whh_t + (size_t)g * H * GP4;
    const REAL *bi = L->bih + (size_t)g * GP4, *bh = L->bhh + (size_t)g * GP4;
    REAL ALIGNED hl[NB4 * HP], ALIGNED cl[NB4 * HP], ALIGNED ga[NB4 * GP4], ALIGNED sl[GP4];
    memset(hl, 0, sizeof hl); memset(cl, 0, sizeof cl);
    NAME(gather_rows)(nb, idx, h0, hl);
    NAME(gather_rows)(nb, idx, c0, cl);
    for (int t = 0; t < L->T; ++t) {
        const int live = NAME(any_live)(L->len, t, idx, nb);
        if (live) {
            const REAL* xr = NAME(input_rows)(L, xl, x, t, idx, nb, NB4);
            NAME(rows_wt)(NV4, NJ4, NB4, I, xr, I, wih, bi, 0, ga);
            NAME(rows_wt)(NV4, NJ4, NB4, H, hl, HP, whh, bh, 1, ga);
        }
        for (int bb = 0; bb < nb; ++bb) {
            const size_t o = (size_t)t * B + idx[bb];
            if (!live || done(L->len, t, idx[bb])) {
                NAME(put)(L->stream, out + o * H, NULL, H);  /* gates and cells past a length are never read */
                continue;
            }
            const REAL* a = ga + bb * GP4;
            REAL *h = hl + bb * HP, *c = cl + bb * HP;
            UNROLL for (int v = 0; v < NVH; ++v) {
                const int q = v * VL;
                const V i = NAME(vsigmoid)(LOAD(a + q)), f = NAME(vsigmoid)(LOAD(a + HP + q));
                const V gg = NAME(vtanh)(LOAD(a + 2 * HP + q)), og = NAME(vsigmoid)(LOAD(a + 3 * HP + q));
                const V cn = f * LOAD(c + q) + i * gg;
                STORE(sl + q, i); STORE(sl + HP + q, f); STORE(sl + 2 * HP + q, gg); STORE(sl + 3 * HP + q, og);
                STORE(c + q, cn); STORE(h + q, og * NAME(vtanh)(cn));
            }
            if (gates) NAME(join)(L->stream, 4, sl, gates + o * G);
            NAME(put)(L->stream, cell + o * H, c, H);
            NAME(put)(L->stream, out + o * H, h, H);
        }
    }
}

static void NAME(lstm_backward_block)(const struct NAME(layer)* L, REAL* xl, int g, int slot, const int* idx, int nb,
                                      const REAL* dout,
                                      const REAL* x, const REAL* h0, const REAL* c0, const REAL* out,
                                      const REAL* cell, const REAL* gates, REAL* dx, REAL* dgi,
                                      REAL* dh0, REAL* dc0) {
    enum { G = 4 * H };
    const int B = L->B, I = L->I;
    const REAL* whh = L->whh_p + (size_t)g * G * HP;
    const REAL* wih = L->wih_p ? L->wih_p + (size_t)g * G * HP : NULL;
    const size_t gs = (size_t)slot * L->K + g; /* as in the GRU backward */
    REAL *dwih = L->dwih_t + gs * I * GP4, *dwhh = L->dwhh_t + gs * H * GP4;
    REAL* dbi = L->dbih + gs * GP4;
    REAL ALIGNED ds[DEFER * NBH * GP4], ALIGNED hps[DEFER * NBH * HP]; /* slots, as in the GRU backward */
    REAL ALIGNED dhn[NBH * HP], ALIGNED dcn[NBH * HP];
    REAL ALIGNED sl[GP4], ALIGNED c[HP], ALIGNED cp[HP], ALIGNED dy[HP];
    /* The slots zeroed once, as in the GRU backward. */
    memset(dhn, 0, sizeof dhn); memset(dcn, 0, sizeof dcn); memset(sl, 0, sizeof sl);
    memset(ds, 0, sizeof ds); memset(hps, 0, sizeof hps);
    memset(c, 0, sizeof c); memset(cp, 0, sizeof cp); memset(dy, 0, sizeof dy);
    int s = 0;
    for (int t = L->T - 1; t >= 0; --t) {
        if (!NAME(any_live)(L->len, t, idx, nb)) {
            NAME(clear_step)(L, 4, t, idx, nb, dx, dgi);
            continue;
        }
        REAL *d = ds + s * NBH * GP4, *hp = hps + s * NBH * HP;
        NAME(prefetch_step)(L, 4, t, idx, nb, dout, out, gates, cell);
        REAL ALIGNED dh[NBH * HP];
        memset(dh, 0, sizeof dh);
        for (int bb = 0; bb < nb; ++bb) {
            const int b = idx[bb];
            const size_t o = (size_t)t * B + b;
            if (done(L->len, t, b)) continue;
            NAME(split)(4, gates + o * G, sl);
            memcpy(c, cell + o * H, sizeof(REAL) * H);
            memcpy(cp, t ? cell + (o - B) * H : c0 + (size_t)b * H, sizeof(REAL) * H);
            NAME(output_grad)(L, dout, t, b, dy);
            memcpy(hp + bb * HP, t ? out + (o - B) * H : h0 + (size_t)b * H, sizeof(REAL) * H);
            REAL* db = d + bb * GP4;
            UNROLL for (int v = 0; v < NVH; ++v) {
                const int q = v * VL;
                const V i = LOAD(sl + q), f = LOAD(sl + HP + q), gg = LOAD(sl + 2 * HP + q), og = LOAD(sl + 3 * HP + q);
                const V th = NAME(vtanh)(LOAD(c + q));
                const V dhk = LOAD(dy + q) + LOAD(dhn + bb * HP + q);
                const V dc = LOAD(dcn + bb * HP + q) + dhk * og * ((REAL)1 - th * th);
                STORE(db + q, dc * gg * i * ((REAL)1 - i));
                STORE(db + HP + q, dc * LOAD(cp + q) * f * ((REAL)1 - f));
                STORE(db + 2 * HP + q, dc * i * ((REAL)1 - gg * gg));
                STORE(db + 3 * HP + q, dhk * th * og * ((REAL)1 - og));
                STORE(dcn + bb * HP + q, dc * f);
            }
        }
        NAME(rows_w)(4, H, GP4, d, whh, dh);
        memcpy(dhn, dh, sizeof dhn);
        NAME(step_gradients)(L, xl + (size_t)s * NBH * I, 4, t, idx, nb, x, d, wih, dx, dgi);
        if (++s == DEFER || t == 0) { /* t == 0 is live whenever any step was: the last pass */
            NAME(weight_gradients)(L, 4, s * NBH, xl, hps, ds, ds, dwih, dwhh, dbi, NULL);
            s = 0;
        }
    }
    NAME(scatter_rows)(nb, idx, dhn, dh0);
    NAME(scatter_rows)(nb, idx, dcn, dc0);
}

/* One kernel call: the layer and every buffer; run_group does one model group's blocks. */
struct NAME(call) {
    struct NAME(layer) L;
    int kind; /* 0 GRU forward, 1 GRU backward, 2 LSTM forward, 3 LSTM backward */
    const REAL *x, *h0, *c0, *dout, *out_c, *gates_c, *aux_c;
    REAL *out, *gates, *aux, *dx, *dgi, *dh0, *dc0;
};

/* Stream the saved arrays when the gates alone pass a core's L2 (the backward then reads them from
 * memory anyway); TimeGAN-sized layers stay cached for their backward. */
static int NAME(streams)(int T, int B, int ng) { return (size_t)T * B * ng * H * sizeof(REAL) >= STREAM_BYTES; }

static void NAME(run_group)(const void* p, int g) {
    const struct NAME(call)* c = (const struct NAME(call)*)p;
    const struct NAME(layer)* L = &c->L;
    const int Bg = L->Bg, rows = c->kind == 0 ? NB3 : c->kind == 2 ? NB4 : NBH, blocks = CEIL(Bg, rows);
    /* Length bucketing: blocks of sequences of similar length (longest first), so that a block
     * stops soon after its own sequences do instead of running to the longest in the group. */
    int* order = (int*)malloc(sizeof(int) * (size_t)Bg);
    for (int i = 0; i < Bg; ++i) {
        int j = i, b = g * Bg + i;
        for (; L->len && j > 0 && L->len[order[j - 1]] < L->len[b]; --j) order[j] = order[j - 1];
        order[j] = b;
    }
#ifdef _OPENMP
#pragma omp parallel num_threads(L->slots) if (L->slots > 1)
#endif
    {
#ifdef _OPENMP
        const int slot = omp_get_thread_num(); /* 0 outside a block-parallel region */
#else
        const int slot = 0;
#endif
        REAL* xl = scratch(sizeof(REAL) * (size_t)DEFER * rows * L->I); /* DEFER steps' rows */
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
        for (int blk = 0; blk < blocks; ++blk) {
            const int s = blk * rows, nb = MIN(rows, Bg - s);
            const int* idx = order + s;
            switch (c->kind) {
            case 0: NAME(gru_forward_block)(L, xl, g, idx, nb, c->x, c->h0, c->out, c->gates, c->aux); break;
            case 1: NAME(gru_backward_block)(L, xl, g, slot, idx, nb, c->dout, c->x, c->h0, c->out_c, c->gates_c,
                                             c->aux_c, c->dx, c->dgi, c->dh0); break;
            case 2: NAME(lstm_forward_block)(L, xl, g, idx, nb, c->x, c->h0, c->c0, c->out, c->aux, c->gates); break;
            default: NAME(lstm_backward_block)(L, xl, g, slot, idx, nb, c->dout, c->x, c->h0, c->c0, c->out_c,
                                               c->aux_c, c->gates_c, c->dx, c->dgi, c->dh0, c->dc0);
            }
        }
        free(xl);
#if VBYTES == 64
        _mm_sfence(); /* order the non-temporal stores before the caller reads them */
#endif
    }
    free(order);
}

/* Threads over the blocks of a single model (a TimeGAN layer); over model groups otherwise (the
 * banks, whose groups outnumber a group's blocks' worth of threads). Without OpenMP, groups only. */
static int NAME(block_threads)(int K, int threads) {
#ifdef _OPENMP
    return threads > 1 && K == 1 ? threads : 1;
#else
    (void)K; (void)threads;
    return 1;
#endif
}

static void NAME(run)(struct NAME(call)* c, int threads) {
    if (c->L.slots > 1)
        for (int g = 0; g < c->L.K; ++g) NAME(run_group)(c, g);
    else
        run_groups(c->L.K, threads, NAME(run_group), c);
}

void NAME(gru_forward)(int T, int B, int Bg, int I, int hidden, const REAL* x, const REAL* w_ih,
                       const REAL* b_ih, const REAL* w_hh, const REAL* b_hh, const REAL* h0,
                       REAL* out, REAL* gates, REAL* ghn, const int* len, int threads) {
    if (hidden != H) abort();
    struct NAME(call) c = {.L = {.T = T, .B = B, .Bg = Bg, .K = B / Bg, .I = I, .ng = 3, .len = len,
                                 .stream = NAME(streams)(T, B, 3),
                                 .slots = NAME(block_threads)(B / Bg, threads)}, .kind = 0,
                           .x = x, .h0 = h0, .out = out, .gates = gates, .aux = ghn};
    NAME(layer_forward_weights)(&c.L, w_ih, b_ih, w_hh, b_hh);
    NAME(run)(&c, threads);
    NAME(layer_free)(&c.L);
}

/* dx (T, B, I) needs I == H (else pass NULL and use dgi); dgi (T, B, G) optional. Either dout
 * (T, B, H), or dout NULL and dlast (B, H): the gradient of each sequence's last valid state. */
void NAME(gru_backward)(int T, int B, int Bg, int I, int hidden, const REAL* dout, const REAL* dlast,
                        const REAL* x, const REAL* h0, const REAL* w_ih, const REAL* w_hh, const REAL* out,
                        const REAL* gates, const REAL* ghn, const int* len, REAL* dx, REAL* dgi,
                        REAL* dh0, REAL* dw_ih, REAL* dw_hh, REAL* db_ih, REAL* db_hh, int threads) {
    if (hidden != H || (dx && I != H)) abort();
    struct NAME(call) c = {.L = {.T = T, .B = B, .Bg = Bg, .K = B / Bg, .I = I, .ng = 3, .len = len,
                                 .stream = NAME(streams)(T, B, 3),
                                 .slots = NAME(block_threads)(B / Bg, threads), .dlast = dlast}, .kind = 1,
                           .x = x, .h0 = h0, .dout = dout, .out_c = out, .gates_c = gates, .aux_c = ghn,
                           .dx = dx, .dgi = dgi, .dh0 = dh0};
    NAME(layer_backward_buffers)(&c.L, w_ih, w_hh, dx != NULL);
    NAME(run)(&c, threads);
    NAME(reduce_slots)(&c.L);
    NAME(layer_gradients_out)(&c.L, dw_ih, dw_hh, db_ih, db_hh);
    NAME(layer_free)(&c.L);
}

void NAME(lstm_forward)(int T, int B, int Bg, int I, int hidden, const REAL* x, const REAL* w_ih,
                        const REAL* b_ih, const REAL* w_hh, const REAL* b_hh, const REAL* h0,
                        const REAL* c0, REAL* out, REAL* cell, REAL* gates, const int* len, int threads) {
    if (hidden != H) abort();
    struct NAME(call) c = {.L = {.T = T, .B = B, .Bg = Bg, .K = B / Bg, .I = I, .ng = 4, .len = len,
                                 .stream = NAME(streams)(T, B, 4),
                                 .slots = NAME(block_threads)(B / Bg, threads)}, .kind = 2,
                           .x = x, .h0 = h0, .c0 = c0, .out = out, .gates = gates, .aux = cell};
    NAME(layer_forward_weights)(&c.L, w_ih, b_ih, w_hh, b_hh);
    NAME(run)(&c, threads);
    NAME(layer_free)(&c.L);
}

/* As gru_backward; both bias gradients are the same for an LSTM. */
void NAME(lstm_backward)(int T, int B, int Bg, int I, int hidden, const REAL* dout, const REAL* dlast,
                         const REAL* x, const REAL* h0, const REAL* c0, const REAL* w_ih, const REAL* w_hh,
                         const REAL* out, const REAL* cell, const REAL* gates, const int* len, REAL* dx,
                         REAL* dgi, REAL* dh0, REAL* dc0, REAL* dw_ih, REAL* dw_hh, REAL* db_ih,
                         REAL* db_hh, int threads) {
    if (hidden != H || (dx && I != H)) abort();
    struct NAME(call) c = {.L = {.T = T, .B = B, .Bg = Bg, .K = B / Bg, .I = I, .ng = 4, .len = len,
                                 .stream = NAME(streams)(T, B, 4),
                                 .slots = NAME(block_threads)(B / Bg, threads), .dlast = dlast}, .kind = 3,
                           .x = x, .h0 = h0, .c0 = c0, .dout = dout, .out_c = out, .gates_c = gates,
                           .aux_c = cell, .dx = dx, .dgi = dgi, .dh0 = dh0, .dc0 = dc0};
    NAME(layer_backward_buffers)(&c.L, w_ih, w_hh, dx != NULL);
    NAME(run)(&c, threads);
    NAME(reduce_slots)(&c.L);
    memcpy(c.L.dbhh, c.L.dbih, sizeof(REAL) * (size_t)c.L.K * GP4);
    NAME(layer_gradients_out)(&c.L, dw_ih, dw_hh, db_ih, db_hh);
    NAME(layer_free)(&c.L);
}

/* ---- Per-step read-out: y = act(W h + b) on every state row (the nets' Linear + sigmoid) ------
 * Rows are independent, so they go in blocks of NBH through the same register-tiled products as
 * the layers; O outputs are padded to nv vectors inside the kernel only. */
ALWAYS void NAME(head_block)(int nv, const REAL* rows, const REAL* wt, const REAL* bp, REAL* yl) {
    /* Constant tile sizes for the two common widths (O = 1, O <= HP), so the tiles are registers. */
    if (nv == 1) NAME(rows_wt)(1, 1, NBH, H, rows, H, wt, bp, 0, yl);
    else if (nv == NVH) NAME(rows_wt)(NVH, TILE(NVH), NBH, H, rows, H, wt, bp, 0, yl);
    else NAME(rows_wt)(nv, TILE(nv), NBH, H, rows, H, wt, bp, 0, yl);
}

/* h (N, H) states, w (O, H), b (O) -> y (N, O); act = sigmoid when `sigmoid`, else identity. */
void NAME(head_forward)(int N, int O, int hidden, int sigmoid, const REAL* h, const REAL* w, const REAL* b,
                        REAL* y) {
    if (hidden != H) abort();
    const int nv = CEIL(O, VL), op = nv * VL;
    REAL *wt = scratch(sizeof(REAL) * (size_t)H * op), *bp = scratch(sizeof(REAL) * op);
    REAL *hl = scratch(sizeof(REAL) * NBH * H), *yl = scratch(sizeof(REAL) * NBH * op);
    for (int o = 0; o < O; ++o) {
        bp[o] = b[o];
        for (int k = 0; k < H; ++k) wt[(size_t)k * op + o] = w[(size_t)o * H + k];
    }
    for (int n0 = 0; n0 < N; n0 += NBH) {
        const int nb = MIN(NBH, N - n0);
        const REAL* rows = h + (size_t)n0 * H;
        if (nb < NBH) { /* the last, partial block: zero rows past N */
            memcpy(hl, rows, sizeof(REAL) * (size_t)nb * H);
            rows = hl;
        }
        NAME(head_block)(nv, rows, wt, bp, yl);
        for (int bb = 0; bb < nb; ++bb) {
            REAL* yr = yl + bb * op;
            if (sigmoid)
                for (int v = 0; v < nv; ++v) STORE(yr + v * VL, NAME(vsigmoid)(LOAD(yr + v * VL)));
            memcpy(y + (size_t)(n0 + bb) * O, yr, sizeof(REAL) * O);
        }
    }
    free(wt); free(bp); free(hl); free(yl);
}

/* Gradients of head_forward: dy (T, B, O) with row strides st, sb (elements; outputs contiguous),
 * h (T*B, H), y (T*B, O) as forward returned -> dh (T*B, H) (skipped when NULL), dw (O, H), db (O). */
void NAME(head_backward)(int T, int B, int O, int hidden, int sigmoid, int st, int sb, const REAL* dy,
                         const REAL* h, const REAL* w, const REAL* y, REAL* dh, REAL* dw, REAL* db) {
    if (hidden != H) abort();
    const int N = T * B, nv = CEIL(O, VL), op = nv * VL;
    REAL *wp = scratch(sizeof(REAL) * (size_t)O * HP), *dwp = scratch(sizeof(REAL) * (size_t)O * HP);
    REAL *dbp = scratch(sizeof(REAL) * op), *dz = scratch(sizeof(REAL) * NBH * op);
    REAL *hl = scratch(sizeof(REAL) * NBH * HP), *dhl = scratch(sizeof(REAL) * NBH * HP);
    NAME(pad_rows)(O, w, wp);
    for (int n0 = 0; n0 < N; n0 += NBH) {
        const int nb = MIN(NBH, N - n0);
        for (int bb = 0; bb < nb; ++bb) {
            const int n = n0 + bb;
            const REAL *g = dy + (size_t)(n / B) * st + (size_t)(n % B) * sb, *yr = y + (size_t)n * O;
            REAL* d = dz + bb * op;
            for (int o = 0; o < O; ++o) d[o] = sigmoid ? g[o] * yr[o] * ((REAL)1 - yr[o]) : g[o];
            memcpy(hl + bb * HP, h + (size_t)n * H, sizeof(REAL) * H);
        }
        if (nb < NBH) { /* the last, partial block: rows past N contribute nothing */
            memset(dz + nb * op, 0, sizeof(REAL) * (NBH - nb) * op);
            memset(hl + nb * HP, 0, sizeof(REAL) * (NBH - nb) * HP);
        }
        if (dh) {
            memset(dhl, 0, sizeof(REAL) * NBH * HP);
            NAME(rows_w)(1, O, op, dz, wp, dhl);
            for (int bb = 0; bb < nb; ++bb) memcpy(dh + (size_t)(n0 + bb) * H, dhl + bb * HP, sizeof(REAL) * H);
        }
        NAME(acc_outer)(NVH, O, NBH, dz, op, hl, dwp);
        NAME(acc_rows)(nv, NBH, dz, dbp);
    }
    NAME(unpad_rows)(O, dwp, dw);
    memcpy(db, dbp, sizeof(REAL) * O);
    free(wp); free(dwp); free(dbp); free(dz); free(hl); free(dhl);
}

#undef V
#undef VI
#undef VL
#undef NVH
#undef HP
#undef NBH
#undef LOAD
#undef STORE
#undef GP3
#undef NV3
#undef NJ3
#undef NB3
#undef GP4
#undef NV4
#undef NJ4
#undef NB4
