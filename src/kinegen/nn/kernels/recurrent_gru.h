/* The GRU cell's forward and backward over one block of sequences (see recurrent_cell.h). */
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

static void NAME(gru_backward_block)(const struct NAME(layer)* L, REAL* xl, int g, int acc, const int* idx, int nb,
                                     const REAL* dout,
                                     const REAL* x, const REAL* h0, const REAL* out, const REAL* gates,
                                     const REAL* ghn, REAL* dx, REAL* dgi, REAL* dh0) {
    enum { G = 3 * H };
    const int B = L->B, I = L->I;
    const REAL* whh = L->whh_p + (size_t)g * G * HP;
    const REAL* wih = L->wih_p ? L->wih_p + (size_t)g * G * HP : NULL;
    const size_t gs = (size_t)acc * L->K + g; /* the gradient accumulators of this block (group g) */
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

