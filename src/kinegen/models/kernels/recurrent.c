/* Fused recurrences of GRU and LSTM layers, forward and backward, for float and double.
 *
 * Only the sequential part lives here: the input projections (one big matmul for all steps) and
 * the weight gradients (one big matmul after the loop) stay in PyTorch. Layouts are time-major
 * and contiguous: x-gates (T, B, G), states (T, B, H), W_hh (K, G, H) per model group, PyTorch's
 * gate order (GRU: r, z, n; LSTM: i, f, g, o). Built by kinegen at first use (see fused_rnn.py)
 * once per hidden size: HIDDEN is a compile-time constant, so every loop has a fixed trip count
 * and the register tiles below stay in registers.
 *
 * Each step's recurrent product is a small matrix product over a block of NB sequences, not one
 * matrix-vector product per sequence: with NB rows the weights are loaded once per block and
 * NB x NJ independent accumulators keep the FMA units busy instead of waiting on one chain.
 * Vectors are GCC/Clang vector extensions: AVX-512, AVX or SSE widths as the CPU has them.
 *
 * Sequences are independent, so each block of NB sequences runs all its time steps on its own
 * (its weights and states stay in L1). Splitting the blocks over two POSIX threads was measured
 * slower on the 2-core VM (thread wake-up and PyTorch's spinning OpenMP workers), so it is not done.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef HIDDEN
#error "compile with -DHIDDEN=<hidden size>"
#endif

#if defined(__AVX512F__)
#define VBYTES 64
#elif defined(__AVX__)
#define VBYTES 32
#else
#define VBYTES 16
#endif
#define ALIGNED __attribute__((aligned(64)))
#define UNROLL _Pragma("GCC unroll 32")
#define CEIL(a, b) (((a) + (b) - 1) / (b))
#define MIN(a, b) ((a) < (b) ? (a) : (b))
/* Tile width in vectors: a divisor of the row's vector count where one exists, at most 6. */
#define TILE(nv) ((nv) % 6 == 0 ? 6 : (nv) % 4 == 0 ? 4 : (nv) % 5 == 0 ? 5 : MIN(nv, 6))

enum { H = HIDDEN };

/* Zeroed, 64-byte aligned scratch: padding lanes must be zero, and alignment must not vary
 * between runs, or vector/scalar remainders (whose exp differ in the last bit) would too. */
static void* scratch(size_t bytes) {
    size_t size = CEIL(bytes ? bytes : 1, 64) * 64;
    void* p = aligned_alloc(64, size);
    memset(p, 0, size);
    return p;
}

/* KERNELS(type, suffix, exp, gates-per-unit): the recurrent products for one cell and type.
 *   ghb_<cell>_<suf>: gh[b, :] = bias + h[b, :] @ W^T for a block of NB rows (forward);
 *   dhb_<cell>_<suf>: dh[b, :] += d[b, :] @ W for a block of NB rows (backward).
 * W^T is stored (H, GP) and W (G, HP), both zero-padded to whole vectors. */
#define PRODUCTS(T_, SUF, NG)                                                                     \
typedef T_ V_##SUF##NG __attribute__((vector_size(VBYTES)));                                       \
enum { VL_##SUF##NG = VBYTES / sizeof(T_), G_##SUF##NG = NG * H,                                   \
       NV_##SUF##NG = CEIL(NG * H, VBYTES / sizeof(T_)), NJ_##SUF##NG = TILE(NV_##SUF##NG),        \
       NVP_##SUF##NG = CEIL(NV_##SUF##NG, NJ_##SUF##NG) * NJ_##SUF##NG,                           \
       GP_##SUF##NG = NVP_##SUF##NG * (VBYTES / sizeof(T_)),                                      \
       NB_##SUF##NG = MIN(8, 24 / NJ_##SUF##NG),                                                  \
       NVH_##SUF##NG = CEIL(H, VBYTES / sizeof(T_)), HP_##SUF##NG = NVH_##SUF##NG * (VBYTES / sizeof(T_)), \
       NBH_##SUF##NG = MIN(8, 24 / NVH_##SUF##NG) > 0 ? MIN(8, 24 / NVH_##SUF##NG) : 1 };         \
/* Padded copies of one group's weights: W^T (H, GP) for the forward, W (G, HP) for the backward. */ \
static T_* pad_forward_##SUF##NG(const T_* w, const T_* bias, T_* bp) {                            \
    T_* wt = (T_*)scratch(sizeof(T_) * H * GP_##SUF##NG);                                          \
    for (int j = 0; j < G_##SUF##NG; ++j)                                                          \
        for (int k = 0; k < H; ++k) wt[(size_t)k * GP_##SUF##NG + j] = w[(size_t)j * H + k];       \
    for (int j = 0; j < G_##SUF##NG; ++j) bp[j] = bias[j];                                         \
    return wt;                                                                                     \
}                                                                                                  \
static T_* pad_backward_##SUF##NG(const T_* w) {                                                   \
    T_* wp = (T_*)scratch(sizeof(T_) * G_##SUF##NG * HP_##SUF##NG);                               \
    for (int j = 0; j < G_##SUF##NG; ++j)                                                          \
        for (int k = 0; k < H; ++k) wp[(size_t)j * HP_##SUF##NG + k] = w[(size_t)j * H + k];       \
    return wp;                                                                                     \
}                                                                                                  \
/* gh[bb, :GP] = bp + h[bb, :H] @ wt for NB rows; h (NB, H) and gh (NB, GP) aligned. */            \
static inline void ghb_##SUF##NG(const T_* restrict wt, const T_* restrict bp,                     \
                                 const T_* restrict h, T_* restrict gh) {                          \
    typedef V_##SUF##NG V;                                                                         \
    enum { NJ = NJ_##SUF##NG, NB = NB_##SUF##NG, VL = VL_##SUF##NG, GP = GP_##SUF##NG };           \
    for (int jt = 0; jt < NVP_##SUF##NG; jt += NJ) {                                               \
        V acc[NB][NJ];                                                                             \
        UNROLL for (int bb = 0; bb < NB; ++bb)                                                     \
            UNROLL for (int v = 0; v < NJ; ++v) acc[bb][v] = *(const V*)(bp + (jt + v) * VL);      \
        for (int k = 0; k < H; ++k) {                                                              \
            V w[NJ];                                                                               \
            UNROLL for (int v = 0; v < NJ; ++v) w[v] = *(const V*)(wt + (size_t)k * GP + (jt + v) * VL); \
            UNROLL for (int bb = 0; bb < NB; ++bb) {                                               \
                const T_ hk = h[bb * H + k];                                                       \
                UNROLL for (int v = 0; v < NJ; ++v) acc[bb][v] += hk * w[v];                       \
            }                                                                                      \
        }                                                                                          \
        UNROLL for (int bb = 0; bb < NB; ++bb)                                                     \
            UNROLL for (int v = 0; v < NJ; ++v) *(V*)(gh + bb * GP + (jt + v) * VL) = acc[bb][v];  \
    }                                                                                              \
}                                                                                                  \
/* dh[bb, :HP] += d[bb, :G] @ wp for NBH rows; d (NBH, GP) and dh (NBH, HP) aligned. */            \
static inline void dhb_##SUF##NG(const T_* restrict wp, const T_* restrict d, T_* restrict dh) {   \
    typedef V_##SUF##NG V;                                                                         \
    enum { NV = NVH_##SUF##NG, NB = NBH_##SUF##NG, VL = VL_##SUF##NG, HP = HP_##SUF##NG,           \
           GP = GP_##SUF##NG };                                                                    \
    V acc[NB][NV];                                                                                 \
    UNROLL for (int bb = 0; bb < NB; ++bb)                                                         \
        UNROLL for (int v = 0; v < NV; ++v) acc[bb][v] = *(const V*)(dh + bb * HP + v * VL);       \
    for (int j = 0; j < G_##SUF##NG; ++j) {                                                        \
        V w[NV];                                                                                   \
        UNROLL for (int v = 0; v < NV; ++v) w[v] = *(const V*)(wp + (size_t)j * HP + v * VL);      \
        UNROLL for (int bb = 0; bb < NB; ++bb) {                                                   \
            const T_ dj = d[bb * GP + j];                                                          \
            UNROLL for (int v = 0; v < NV; ++v) acc[bb][v] += dj * w[v];                           \
        }                                                                                          \
    }                                                                                              \
    UNROLL for (int bb = 0; bb < NB; ++bb)                                                         \
        UNROLL for (int v = 0; v < NV; ++v) *(V*)(dh + bb * HP + v * VL) = acc[bb][v];             \
}


#define KERNELS(T_, SUF, EXP)                                                                     \
PRODUCTS(T_, SUF, 3)                                                                               \
PRODUCTS(T_, SUF, 4)                                                                               \
static inline T_ sigmoid_##SUF(T_ x) { return (T_)1 / ((T_)1 + EXP(-x)); }                        \
static inline T_ tanh_##SUF(T_ x) { return (T_)2 / ((T_)1 + EXP(-2 * x)) - (T_)1; }               \
/* Everything a block needs; w is the padded weights of all groups, aux ghn (GRU) or cells (LSTM). */ \
struct args_##SUF {                                                                                \
    int T, B, Bg, nbg, nb; const int* len;                                                         \
    const T_ *gi, *w, *bp, *h0, *c0, *dout, *gates, *aux, *out;                                    \
    T_ *y, *ys, *ya, *dgi, *dgh, *dh0, *dc0;                                                       \
};                                                                                                 \
/* The block's first sequence, its count, and its group. */                                        \
static inline int block_##SUF(const struct args_##SUF* a, int blk, int* b0, int* g) {             \
    *g = blk / a->nbg;                                                                             \
    *b0 = *g * a->Bg + (blk % a->nbg) * a->nb;                                                     \
    return MIN(a->nb, (*g + 1) * a->Bg - *b0);                                                     \
}                                                                                                  \
static inline int done_##SUF(const struct args_##SUF* a, int t, int b) { return a->len && t >= a->len[b]; } \
static void gru_forward_block_##SUF(const void* p, int blk) {                                      \
    const struct args_##SUF* a = (const struct args_##SUF*)p;                                      \
    enum { G = 3 * H, NB = NB_##SUF##3, GP = GP_##SUF##3 };                                        \
    const int B = a->B; int b0, g; const int nb = block_##SUF(a, blk, &b0, &g);                    \
    const T_* wt = a->w + (size_t)g * H * GP; const T_* bp = a->bp + (size_t)g * GP;              \
    T_ ALIGNED hl[NB * H], ALIGNED gh[NB * GP], ALIGNED pre[2 * H], ALIGNED n[H];                  \
    for (int t = 0; t < a->T; ++t) {                                                               \
        int live = 0;                                                                              \
        for (int bb = 0; bb < NB; ++bb) {                                                          \
            const int b = b0 + bb, on = bb < nb && !done_##SUF(a, t, b);                           \
            live |= on;                                                                            \
            if (on) memcpy(hl + bb * H, t ? a->y + ((size_t)(t - 1) * B + b) * H : a->h0 + (size_t)b * H, sizeof(T_) * H); \
            else memset(hl + bb * H, 0, sizeof(T_) * H);                                           \
        }                                                                                          \
        if (live) ghb_##SUF##3(wt, bp, hl, gh);                                                    \
        for (int bb = 0; bb < nb; ++bb) {                                                          \
            const size_t o = (size_t)t * B + b0 + bb;                                              \
            T_* s = a->ys + o * G; T_* hn = a->y + o * H; T_* an = a->ya + o * H;                  \
            if (done_##SUF(a, t, b0 + bb)) {                                                       \
                memset(hn, 0, sizeof(T_) * H); memset(an, 0, sizeof(T_) * H);                      \
                memset(s, 0, sizeof(T_) * G); continue;                                            \
            }                                                                                      \
            const T_* x = a->gi + o * G; const T_* ah = gh + bb * GP; const T_* hp = hl + bb * H;  \
            for (int k = 0; k < 2 * H; ++k) pre[k] = x[k] + ah[k];                                 \
            for (int k = 0; k < 2 * H; ++k) s[k] = sigmoid_##SUF(pre[k]);                          \
            for (int k = 0; k < H; ++k) { an[k] = ah[2 * H + k]; n[k] = x[2 * H + k] + s[k] * an[k]; } \
            for (int k = 0; k < H; ++k) s[2 * H + k] = tanh_##SUF(n[k]);                           \
            for (int k = 0; k < H; ++k) {                                                          \
                const T_ z = s[H + k];                                                             \
                hn[k] = ((T_)1 - z) * s[2 * H + k] + z * hp[k];                                    \
            }                                                                                      \
        }                                                                                          \
    }                                                                                              \
}                                                                                                  \
static void gru_backward_block_##SUF(const void* p, int blk) {                                     \
    const struct args_##SUF* a = (const struct args_##SUF*)p;                                      \
    enum { G = 3 * H, NB = NBH_##SUF##3, GP = GP_##SUF##3, HP = HP_##SUF##3 };                     \
    const int B = a->B; int b0, g; const int nb = block_##SUF(a, blk, &b0, &g);                    \
    const T_* wp = a->w + (size_t)g * G * HP;                                                      \
    T_ ALIGNED d[NB * GP], ALIGNED dh[NB * HP], ALIGNED dn[NB * H];                                \
    memset(d, 0, sizeof d); memset(dn, 0, sizeof dn);                                              \
    for (int t = a->T - 1; t >= 0; --t) {                                                          \
        memset(dh, 0, sizeof dh);                                                                  \
        int live = 0;                                                                              \
        for (int bb = 0; bb < NB; ++bb) {                                                          \
            const int b = b0 + bb;                                                                 \
            const size_t o = (size_t)t * B + b;                                                    \
            T_* db = d + bb * GP;                                                                  \
            if (bb >= nb || done_##SUF(a, t, b)) {                                                 \
                memset(db, 0, sizeof(T_) * G);                                                     \
                if (bb < nb) { memset(a->dgi + o * G, 0, sizeof(T_) * G); memset(a->dgh + o * G, 0, sizeof(T_) * G); } \
                continue;                                                                          \
            }                                                                                      \
            live = 1;                                                                              \
            const T_* hp = t ? a->out + (o - B) * H : a->h0 + (size_t)b * H;                       \
            const T_* s = a->gates + o * G; const T_* an = a->aux + o * H;                         \
            const T_* dy = a->dout + o * H; const T_* dnb = dn + bb * H;                           \
            T_* di = a->dgi + o * G; T_* dz = dh + bb * HP;                                        \
            for (int k = 0; k < H; ++k) {                                                          \
                const T_ r = s[k], z = s[H + k], nn = s[2 * H + k];                                \
                const T_ dhk = dy[k] + dnb[k];                                                     \
                const T_ dnp = dhk * ((T_)1 - z) * ((T_)1 - nn * nn);                              \
                const T_ dzp = dhk * (hp[k] - nn) * z * ((T_)1 - z);                               \
                const T_ drp = dnp * an[k] * r * ((T_)1 - r);                                      \
                di[k] = drp; di[H + k] = dzp; di[2 * H + k] = dnp;                                 \
                db[k] = drp; db[H + k] = dzp; db[2 * H + k] = dnp * r;                             \
                dz[k] = dhk * z;                                                                   \
            }                                                                                      \
            memcpy(a->dgh + o * G, db, sizeof(T_) * G);                                            \
        }                                                                                          \
        if (live) dhb_##SUF##3(wp, d, dh);                                                         \
        for (int bb = 0; bb < nb; ++bb)                                                            \
            if (!done_##SUF(a, t, b0 + bb)) memcpy(dn + bb * H, dh + bb * HP, sizeof(T_) * H);     \
    }                                                                                              \
    for (int bb = 0; bb < nb; ++bb) memcpy(a->dh0 + (size_t)(b0 + bb) * H, dn + bb * H, sizeof(T_) * H); \
}                                                                                                  \
static void lstm_forward_block_##SUF(const void* p, int blk) {                                     \
    const struct args_##SUF* a = (const struct args_##SUF*)p;                                      \
    enum { G = 4 * H, NB = NB_##SUF##4, GP = GP_##SUF##4 };                                        \
    const int B = a->B; int b0, g; const int nb = block_##SUF(a, blk, &b0, &g);                    \
    const T_* wt = a->w + (size_t)g * H * GP; const T_* bp = a->bp + (size_t)g * GP;              \
    T_ ALIGNED hl[NB * H], ALIGNED gh[NB * GP], ALIGNED pre[G], ALIGNED c[H];                      \
    for (int t = 0; t < a->T; ++t) {                                                               \
        int live = 0;                                                                              \
        for (int bb = 0; bb < NB; ++bb) {                                                          \
            const int b = b0 + bb, on = bb < nb && !done_##SUF(a, t, b);                           \
            live |= on;                                                                            \
            if (on) memcpy(hl + bb * H, t ? a->y + ((size_t)(t - 1) * B + b) * H : a->h0 + (size_t)b * H, sizeof(T_) * H); \
            else memset(hl + bb * H, 0, sizeof(T_) * H);                                           \
        }                                                                                          \
        if (live) ghb_##SUF##4(wt, bp, hl, gh);                                                    \
        for (int bb = 0; bb < nb; ++bb) {                                                          \
            const int b = b0 + bb;                                                                 \
            const size_t o = (size_t)t * B + b;                                                    \
            T_* s = a->ys + o * G; T_* cn = a->ya + o * H; T_* hn = a->y + o * H;                  \
            if (done_##SUF(a, t, b)) {                                                             \
                memset(hn, 0, sizeof(T_) * H); memset(cn, 0, sizeof(T_) * H);                      \
                memset(s, 0, sizeof(T_) * G); continue;                                            \
            }                                                                                      \
            const T_* cp = t ? a->ya + (o - B) * H : a->c0 + (size_t)b * H;                        \
            const T_* x = a->gi + o * G; const T_* ah = gh + bb * GP;                              \
            for (int k = 0; k < G; ++k) pre[k] = x[k] + ah[k];                                     \
            for (int k = 0; k < 2 * H; ++k) s[k] = sigmoid_##SUF(pre[k]);                          \
            for (int k = 2 * H; k < 3 * H; ++k) s[k] = tanh_##SUF(pre[k]);                         \
            for (int k = 3 * H; k < G; ++k) s[k] = sigmoid_##SUF(pre[k]);                          \
            for (int k = 0; k < H; ++k) c[k] = s[H + k] * cp[k] + s[k] * s[2 * H + k];             \
            for (int k = 0; k < H; ++k) { cn[k] = c[k]; hn[k] = s[3 * H + k] * tanh_##SUF(c[k]); } \
        }                                                                                          \
    }                                                                                              \
}                                                                                                  \
static void lstm_backward_block_##SUF(const void* p, int blk) {                                    \
    const struct args_##SUF* a = (const struct args_##SUF*)p;                                      \
    enum { G = 4 * H, NB = NBH_##SUF##4, GP = GP_##SUF##4, HP = HP_##SUF##4 };                     \
    const int B = a->B; int b0, g; const int nb = block_##SUF(a, blk, &b0, &g);                    \
    const T_* wp = a->w + (size_t)g * G * HP;                                                      \
    T_ ALIGNED d[NB * GP], ALIGNED dh[NB * HP], ALIGNED dhn[NB * H], ALIGNED dcn[NB * H], ALIGNED th[H]; \
    memset(d, 0, sizeof d); memset(dhn, 0, sizeof dhn); memset(dcn, 0, sizeof dcn);                \
    for (int t = a->T - 1; t >= 0; --t) {                                                          \
        memset(dh, 0, sizeof dh);                                                                  \
        int live = 0;                                                                              \
        for (int bb = 0; bb < NB; ++bb) {                                                          \
            const int b = b0 + bb;                                                                 \
            const size_t o = (size_t)t * B + b;                                                    \
            T_* db = d + bb * GP;                                                                  \
            if (bb >= nb || done_##SUF(a, t, b)) {                                                 \
                memset(db, 0, sizeof(T_) * G);                                                     \
                if (bb < nb) memset(a->dgi + o * G, 0, sizeof(T_) * G);                            \
                continue;                                                                          \
            }                                                                                      \
            live = 1;                                                                              \
            const T_* s = a->gates + o * G; const T_* c = a->aux + o * H;                          \
            const T_* cp = t ? a->aux + (o - B) * H : a->c0 + (size_t)b * H;                       \
            const T_* dy = a->dout + o * H; T_* dhb = dhn + bb * H; T_* dcb = dcn + bb * H;        \
            for (int k = 0; k < H; ++k) th[k] = tanh_##SUF(c[k]);                                  \
            for (int k = 0; k < H; ++k) {                                                          \
                const T_ i = s[k], f = s[H + k], gg = s[2 * H + k], og = s[3 * H + k];             \
                const T_ dhk = dy[k] + dhb[k];                                                     \
                const T_ dc = dcb[k] + dhk * og * ((T_)1 - th[k] * th[k]);                         \
                db[k] = dc * gg * i * ((T_)1 - i);                                                 \
                db[H + k] = dc * cp[k] * f * ((T_)1 - f);                                          \
                db[2 * H + k] = dc * i * ((T_)1 - gg * gg);                                        \
                db[3 * H + k] = dhk * th[k] * og * ((T_)1 - og);                                   \
                dcb[k] = dc * f;                                                                   \
            }                                                                                      \
            memcpy(a->dgi + o * G, db, sizeof(T_) * G);                                            \
        }                                                                                          \
        if (live) dhb_##SUF##4(wp, d, dh);                                                         \
        for (int bb = 0; bb < nb; ++bb)                                                            \
            if (!done_##SUF(a, t, b0 + bb)) memcpy(dhn + bb * H, dh + bb * HP, sizeof(T_) * H);    \
    }                                                                                              \
    for (int bb = 0; bb < nb; ++bb) {                                                              \
        memcpy(a->dh0 + (size_t)(b0 + bb) * H, dhn + bb * H, sizeof(T_) * H);                      \
        memcpy(a->dc0 + (size_t)(b0 + bb) * H, dcn + bb * H, sizeof(T_) * H);                      \
    }                                                                                              \
}                                                                                                  \
/* Padded forward weights W^T (K, H, GP) and biases (K, GP) of all groups. */                     \
static T_* forward_weights_##SUF(int K, int NG, const T_* whh, const T_* bhh, T_** bp) {           \
    const int GP = NG == 3 ? GP_##SUF##3 : GP_##SUF##4;                                            \
    T_* wt = (T_*)scratch(sizeof(T_) * (size_t)K * H * GP);                                        \
    *bp = (T_*)scratch(sizeof(T_) * (size_t)K * GP);                                               \
    for (int g = 0; g < K; ++g) {                                                                  \
        T_* one = NG == 3 ? pad_forward_##SUF##3(whh + (size_t)g * NG * H * H, bhh + (size_t)g * NG * H, *bp + (size_t)g * GP) \
                          : pad_forward_##SUF##4(whh + (size_t)g * NG * H * H, bhh + (size_t)g * NG * H, *bp + (size_t)g * GP); \
        memcpy(wt + (size_t)g * H * GP, one, sizeof(T_) * H * GP); free(one);                      \
    }                                                                                              \
    return wt;                                                                                     \
}                                                                                                  \
/* Padded backward weights W (K, G, HP) of all groups. */                                          \
static T_* backward_weights_##SUF(int K, int NG, const T_* whh) {                                  \
    const int HP = NG == 3 ? HP_##SUF##3 : HP_##SUF##4;                                            \
    T_* wp = (T_*)scratch(sizeof(T_) * (size_t)K * NG * H * HP);                                   \
    for (int g = 0; g < K; ++g) {                                                                  \
        T_* one = NG == 3 ? pad_backward_##SUF##3(whh + (size_t)g * NG * H * H) : pad_backward_##SUF##4(whh + (size_t)g * NG * H * H); \
        memcpy(wp + (size_t)g * NG * H * HP, one, sizeof(T_) * NG * H * HP); free(one);            \
    }                                                                                              \
    return wp;                                                                                     \
}                                                                                                  \
static int blocks_##SUF(struct args_##SUF* a, int nb) {                                            \
    a->nb = nb; a->nbg = CEIL(a->Bg, nb);                                                          \
    return a->nbg * (a->B / a->Bg);                                                                \
}                                                                                                  \
void gru_forward_##SUF(int T, int B, int Bg, int hidden, const T_* gi, const T_* whh, const T_* bhh, \
                       const T_* h0, T_* out, T_* gates, T_* ghn, const int* len) {  \
    if (hidden != H) abort();                                                                      \
    T_* bp; T_* wt = forward_weights_##SUF(B / Bg, 3, whh, bhh, &bp);                              \
    struct args_##SUF a = {.T = T, .B = B, .Bg = Bg, .len = len, .gi = gi, .w = wt, .bp = bp,      \
                           .h0 = h0, .y = out, .ys = gates, .ya = ghn};                            \
    for (int blk = 0, n = blocks_##SUF(&a, NB_##SUF##3); blk < n; ++blk) gru_forward_block_##SUF(&a, blk);  \
    free(wt); free(bp);                                                                            \
}                                                                                                  \
void gru_backward_##SUF(int T, int B, int Bg, int hidden, const T_* dout, const T_* gates,         \
                        const T_* ghn, const T_* out, const T_* h0, const T_* whh, T_* dgi,        \
                        T_* dgh, T_* dh0, const int* len) {                           \
    if (hidden != H) abort();                                                                      \
    T_* wp = backward_weights_##SUF(B / Bg, 3, whh);                                               \
    struct args_##SUF a = {.T = T, .B = B, .Bg = Bg, .len = len, .w = wp, .h0 = h0, .dout = dout,  \
                           .gates = gates, .aux = ghn, .out = out, .dgi = dgi, .dgh = dgh, .dh0 = dh0}; \
    for (int blk = 0, n = blocks_##SUF(&a, NBH_##SUF##3); blk < n; ++blk) gru_backward_block_##SUF(&a, blk);  \
    free(wp);                                                                                      \
}                                                                                                  \
void lstm_forward_##SUF(int T, int B, int Bg, int hidden, const T_* gi, const T_* whh, const T_* bhh, \
                        const T_* h0, const T_* c0, T_* out, T_* cell, T_* gates, const int* len) { \
    if (hidden != H) abort();                                                                      \
    T_* bp; T_* wt = forward_weights_##SUF(B / Bg, 4, whh, bhh, &bp);                              \
    struct args_##SUF a = {.T = T, .B = B, .Bg = Bg, .len = len, .gi = gi, .w = wt, .bp = bp,      \
                           .h0 = h0, .c0 = c0, .y = out, .ys = gates, .ya = cell};                 \
    for (int blk = 0, n = blocks_##SUF(&a, NB_##SUF##4); blk < n; ++blk) lstm_forward_block_##SUF(&a, blk);  \
    free(wt); free(bp);                                                                            \
}                                                                                                  \
void lstm_backward_##SUF(int T, int B, int Bg, int hidden, const T_* dout, const T_* gates,        \
                         const T_* cell, const T_* c0, const T_* whh, T_* dpre, T_* dh0, T_* dc0,  \
                         const int* len) {                                            \
    if (hidden != H) abort();                                                                      \
    T_* wp = backward_weights_##SUF(B / Bg, 4, whh);                                               \
    struct args_##SUF a = {.T = T, .B = B, .Bg = Bg, .len = len, .w = wp, .c0 = c0, .dout = dout,  \
                           .gates = gates, .aux = cell, .dgi = dpre, .dh0 = dh0, .dc0 = dc0};      \
    for (int blk = 0, n = blocks_##SUF(&a, NBH_##SUF##4); blk < n; ++blk) lstm_backward_block_##SUF(&a, blk);  \
    free(wp);                                                                                      \
}

KERNELS(float, f32, expf)
KERNELS(double, f64, exp)
