/* One kernel call and its thread dispatch over model groups and blocks (see recurrent_cell.h). */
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
        REAL* xl = scratch(sizeof(REAL) * (size_t)DEFER * rows * L->I); /* DEFER steps' rows */
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
        for (int blk = 0; blk < blocks; ++blk) {
            const int s = blk * rows, nb = MIN(rows, Bg - s);
            const int* idx = order + s;
            const int acc = L->accs > 1 ? blk : 0; /* this block's own gradient accumulator */
            switch (c->kind) {
            case 0: NAME(gru_forward_block)(L, xl, g, idx, nb, c->x, c->h0, c->out, c->gates, c->aux); break;
            case 1: NAME(gru_backward_block)(L, xl, g, acc, idx, nb, c->dout, c->x, c->h0, c->out_c, c->gates_c,
                                             c->aux_c, c->dx, c->dgi, c->dh0); break;
            case 2: NAME(lstm_forward_block)(L, xl, g, idx, nb, c->x, c->h0, c->c0, c->out, c->aux, c->gates); break;
            default: NAME(lstm_backward_block)(L, xl, g, acc, idx, nb, c->dout, c->x, c->h0, c->c0, c->out_c,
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
                                 .slots = NAME(block_threads)(B / Bg, threads),
                                 .accs = B / Bg == 1 ? CEIL(Bg, NBH) : 1, .dlast = dlast}, .kind = 1,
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
                                 .slots = NAME(block_threads)(B / Bg, threads),
                                 .accs = B / Bg == 1 ? CEIL(Bg, NBH) : 1, .dlast = dlast}, .kind = 3,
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
