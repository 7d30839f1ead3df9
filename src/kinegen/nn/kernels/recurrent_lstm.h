/* The LSTM cell's forward and backward over one block of sequences (see recurrent_cell.h). */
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

static void NAME(lstm_backward_block)(const struct NAME(layer)* L, REAL* xl, int g, int acc, const int* idx, int nb,
                                      const REAL* dout,
                                      const REAL* x, const REAL* h0, const REAL* c0, const REAL* out,
                                      const REAL* cell, const REAL* gates, REAL* dx, REAL* dgi,
                                      REAL* dh0, REAL* dc0) {
    enum { G = 4 * H };
    const int B = L->B, I = L->I;
    const REAL* whh = L->whh_p + (size_t)g * G * HP;
    const REAL* wih = L->wih_p ? L->wih_p + (size_t)g * G * HP : NULL;
    const size_t gs = (size_t)acc * L->K + g; /* as in the GRU backward */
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

