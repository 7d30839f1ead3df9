/* Fused recurrences of GRU and LSTM layers, forward and backward, for float and double.
 *
 * Only the sequential part lives here: the input projections (one big matmul for all steps) and
 * the weight gradients (one big matmul after the loop) stay in PyTorch. Layouts are time-major
 * and contiguous: x-gates (T, B, G*H), states (T, B, H), W_hh (G*H, H) with PyTorch's gate order
 * (forward kernels take its transpose, (K, H, G*H), so the inner loop runs over contiguous gates)
 * (GRU: r, z, n; LSTM: i, f, g, o). Built by kinegen at first use (see fused_rnn.py).
 */
#include <math.h>
#include <string.h>
#include <stdlib.h>

/* Scratch buffers 64-byte aligned: the vectoriser peels a scalar prologue up to alignment, and
 * scalar expf differs from the vector exp in the last bits, so alignment must not vary between
 * runs for results to be reproducible (a resumed run allocates in another order). */
static void* scratch(size_t bytes) {
    size_t size = (bytes + 63) / 64 * 64;
    void* p = aligned_alloc(64, size ? size : 64);
    memset(p, 0, size ? size : 64);
    return p;
}

#define DEFINE_KERNELS(T_, SUF, EXP)                                                              \
/* out[j] = bias[j] + sum_k h[k] * wt[k, j]  with wt = W_hh^T (H, rows): contiguous inner loop */ \
static inline void matvec_##SUF(int rows, int H, const T_* restrict wt, const T_* restrict h,        \
                                const T_* restrict bias, T_* restrict out) {                        \
    for (int j = 0; j < rows; ++j) out[j] = bias[j];                                                \
    for (int k = 0; k < H; ++k) {                                                                   \
        const T_ hk = h[k];                                                                         \
        const T_* restrict wk = wt + (size_t)k * rows;                                              \
        for (int j = 0; j < rows; ++j) out[j] += hk * wk[j];                                        \
    }                                                                                               \
}                                                                                                   \
/* dn[b, :] += sum_j d[b, j] * w[j, :] for all b; j outermost so the B updates are independent */ \
static inline void batch_vecmat_add_##SUF(int B, int Bg, int rows, int H, const T_* restrict d,    \
                                          int ld, const T_* restrict w, T_* restrict dn,            \
                                          const int* len, int t) {                                  \
    for (int j = 0; j < rows; ++j) {                                                                \
        for (int b = 0; b < B; ++b) {                                                               \
            if (len && t >= len[b]) continue;                                                       \
            const T_* restrict wj = w + ((size_t)(b / Bg) * rows + j) * H;                          \
            const T_ dj = d[(size_t)b * ld + j];                                                    \
            T_* restrict out = dn + (size_t)b * H;                                                  \
            for (int k = 0; k < H; ++k) out[k] += dj * wj[k];                                       \
        }                                                                                           \
    }                                                                                               \
}                                                                                                   \
void gru_forward_##SUF(int T, int B, int Bg, int H, const T_* gi, const T_* wt, const T_* bhh,             \
                       const T_* h0, T_* out, T_* gates, T_* ghn, const int* len) {                                 \
    const int G = 3 * H;                                                                            \
    T_* gh = (T_*)scratch(sizeof(T_) * (G));                                                           \
    T_* pre = (T_*)scratch(sizeof(T_) * (2 * H));                                                      \
    for (int t = 0; t < T; ++t) {                                                                   \
        for (int b = 0; b < B; ++b) {                                                               \
            const T_* hp = t ? out + ((size_t)(t - 1) * B + b) * H : h0 + (size_t)b * H;            \
            const T_* g = gi + ((size_t)t * B + b) * G;                                             \
            T_* s = gates + ((size_t)t * B + b) * G;                                                \
            T_* hn = out + ((size_t)t * B + b) * H;                                                 \
            T_* an = ghn + ((size_t)t * B + b) * H;                                                 \
            if (len && t >= len[b]) {                                                               \
                memset(hn, 0, sizeof(T_) * H); memset(an, 0, sizeof(T_) * H);                       \
                memset(s, 0, sizeof(T_) * G); continue;                                             \
            }                                                                                       \
            matvec_##SUF(G, H, wt + (size_t)(b / Bg) * G * H, hp, bhh + (size_t)(b / Bg) * G, gh);                                                   \
            for (int k = 0; k < 2 * H; ++k) pre[k] = -(g[k] + gh[k]);                               \
            for (int k = 0; k < 2 * H; ++k) s[k] = (T_)1 / ((T_)1 + EXP(pre[k]));                   \
            for (int k = 0; k < H; ++k) {                                                           \
                an[k] = gh[2 * H + k];                                                              \
                pre[k] = -2 * (g[2 * H + k] + s[k] * an[k]);                                        \
            }                                                                                       \
            for (int k = 0; k < H; ++k) s[2 * H + k] = (T_)2 / ((T_)1 + EXP(pre[k])) - (T_)1;       \
            for (int k = 0; k < H; ++k) {                                                           \
                const T_ z = s[H + k], n = s[2 * H + k];                                            \
                hn[k] = ((T_)1 - z) * n + z * hp[k];                                                \
            }                                                                                       \
        }                                                                                           \
    }                                                                                               \
    free(gh); free(pre);                                                                            \
}                                                                                                   \
void gru_backward_##SUF(int T, int B, int Bg, int H, const T_* dout, const T_* gates, const T_* ghn,      \
                        const T_* out, const T_* h0, const T_* whh, T_* dgi, T_* dgh, T_* dh0,  \
                        const int* len) {    \
    const int G = 3 * H;                                                                            \
    T_* dnext = (T_*)scratch(sizeof(T_) * (size_t)B * H);                                             \
    for (int t = T - 1; t >= 0; --t) {                                                              \
        for (int b = 0; b < B; ++b) {                                                               \
            const T_* hp = t ? out + ((size_t)(t - 1) * B + b) * H : h0 + (size_t)b * H;            \
            const T_* s = gates + ((size_t)t * B + b) * G;                                          \
            const T_* an = ghn + ((size_t)t * B + b) * H;                                           \
            const T_* dy = dout + ((size_t)t * B + b) * H;                                          \
            T_* di = dgi + ((size_t)t * B + b) * G;                                                 \
            T_* dh_ = dgh + ((size_t)t * B + b) * G;                                                \
            T_* dn_ = dnext + (size_t)b * H;                                                        \
            if (len && t >= len[b]) {                                                               \
                memset(di, 0, sizeof(T_) * G); memset(dh_, 0, sizeof(T_) * G); continue;             \
            }                                                                                       \
            for (int k = 0; k < H; ++k) {                                                           \
                const T_ r = s[k], z = s[H + k], n = s[2 * H + k];                                  \
                const T_ dh = dy[k] + dn_[k];                                                       \
                const T_ dnp = dh * ((T_)1 - z) * ((T_)1 - n * n);                                  \
                const T_ dzp = dh * (hp[k] - n) * z * ((T_)1 - z);                                  \
                const T_ drp = dnp * an[k] * r * ((T_)1 - r);                                       \
                di[k] = drp; di[H + k] = dzp; di[2 * H + k] = dnp;                                  \
                dh_[k] = drp; dh_[H + k] = dzp; dh_[2 * H + k] = dnp * r;                           \
                dn_[k] = dh * z;                                                                    \
            }                                                                                       \
        }                                                                                           \
        batch_vecmat_add_##SUF(B, Bg, G, H, dgh + (size_t)t * B * G, G, whh, dnext, len, t);                    \
    }                                                                                               \
    memcpy(dh0, dnext, sizeof(T_) * (size_t)B * H);                                                 \
    free(dnext);                                                                                    \
}                                                                                                   \
void lstm_forward_##SUF(int T, int B, int Bg, int H, const T_* gi, const T_* wt, const T_* bhh,            \
                        const T_* h0, const T_* c0, T_* out, T_* cell, T_* gates,  \
                        const int* len) {                 \
    const int G = 4 * H;                                                                            \
    T_* gh = (T_*)scratch(sizeof(T_) * (G));                                                           \
    T_* pre = (T_*)scratch(sizeof(T_) * (G));                                                          \
    for (int t = 0; t < T; ++t) {                                                                   \
        for (int b = 0; b < B; ++b) {                                                               \
            const size_t o = (size_t)t * B + b;                                                     \
            const T_* hp = t ? out + (o - B) * H : h0 + (size_t)b * H;                              \
            const T_* cp = t ? cell + (o - B) * H : c0 + (size_t)b * H;                             \
            const T_* g = gi + o * G;                                                               \
            T_* s = gates + o * G;                                                                  \
            if (len && t >= len[b]) {                                                               \
                memset(out + o * H, 0, sizeof(T_) * H); memset(cell + o * H, 0, sizeof(T_) * H);     \
                memset(s, 0, sizeof(T_) * G); continue;                                             \
            }                                                                                       \
            matvec_##SUF(G, H, wt + (size_t)(b / Bg) * G * H, hp, bhh + (size_t)(b / Bg) * G, gh);                                                   \
            for (int k = 0; k < G; ++k) pre[k] = -(g[k] + gh[k]);                                   \
            for (int k = 2 * H; k < 3 * H; ++k) pre[k] *= 2;                                        \
            for (int k = 0; k < G; ++k) s[k] = (T_)1 / ((T_)1 + EXP(pre[k]));                       \
            for (int k = 2 * H; k < 3 * H; ++k) s[k] = 2 * s[k] - (T_)1;                            \
            T_* c = cell + o * H;                                                                   \
            for (int k = 0; k < H; ++k) {                                                           \
                c[k] = s[H + k] * cp[k] + s[k] * s[2 * H + k];                                      \
                pre[k] = -2 * c[k];                                                                 \
            }                                                                                       \
            T_* h = out + o * H;                                                                    \
            for (int k = 0; k < H; ++k) h[k] = s[3 * H + k] * ((T_)2 / ((T_)1 + EXP(pre[k])) - (T_)1); \
        }                                                                                           \
    }                                                                                               \
    free(gh); free(pre);                                                                            \
}                                                                                                   \
void lstm_backward_##SUF(int T, int B, int Bg, int H, const T_* dout, const T_* gates, const T_* cell,    \
                         const T_* c0, const T_* whh, T_* dpre, T_* dh0, T_* dc0,   \
                         const int* len) {                 \
    const int G = 4 * H;                                                                            \
    T_* dh_next = (T_*)scratch(sizeof(T_) * (size_t)B * H);                                           \
    T_* dc_next = (T_*)scratch(sizeof(T_) * (size_t)B * H);                                           \
    T_* th = (T_*)scratch(sizeof(T_) * (H));                                                           \
    for (int t = T - 1; t >= 0; --t) {                                                              \
        for (int b = 0; b < B; ++b) {                                                               \
            const size_t o = (size_t)t * B + b;                                                     \
            const T_* s = gates + o * G;                                                            \
            const T_* c = cell + o * H;                                                             \
            const T_* cp = t ? cell + (o - B) * H : c0 + (size_t)b * H;                             \
            const T_* dy = dout + o * H;                                                            \
            T_* dp = dpre + o * G;                                                                  \
            T_* dhn = dh_next + (size_t)b * H;                                                      \
            T_* dcn = dc_next + (size_t)b * H;                                                      \
            if (len && t >= len[b]) { memset(dp, 0, sizeof(T_) * G); continue; }                    \
            for (int k = 0; k < H; ++k) th[k] = -2 * c[k];                                          \
            for (int k = 0; k < H; ++k) th[k] = (T_)2 / ((T_)1 + EXP(th[k])) - (T_)1;               \
            for (int k = 0; k < H; ++k) {                                                           \
                const T_ i = s[k], f = s[H + k], g = s[2 * H + k], og = s[3 * H + k];               \
                const T_ dh = dy[k] + dhn[k];                                                       \
                const T_ dc = dcn[k] + dh * og * ((T_)1 - th[k] * th[k]);                           \
                dp[k] = dc * g * i * ((T_)1 - i);                                                   \
                dp[H + k] = dc * cp[k] * f * ((T_)1 - f);                                           \
                dp[2 * H + k] = dc * i * ((T_)1 - g * g);                                           \
                dp[3 * H + k] = dh * th[k] * og * ((T_)1 - og);                                     \
                dcn[k] = dc * f;                                                                    \
                dhn[k] = 0;                                                                         \
            }                                                                                       \
        }                                                                                           \
        batch_vecmat_add_##SUF(B, Bg, G, H, dpre + (size_t)t * B * G, G, whh, dh_next, len, t);                 \
    }                                                                                               \
    memcpy(dh0, dh_next, sizeof(T_) * (size_t)B * H);                                               \
    memcpy(dc0, dc_next, sizeof(T_) * (size_t)B * H);                                               \
    free(dh_next); free(dc_next); free(th);                                                         \
}

DEFINE_KERNELS(float, f32, expf)
DEFINE_KERNELS(double, f64, exp)
