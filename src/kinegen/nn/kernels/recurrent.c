/* Fused GRU and LSTM layers for the CPU, forward and backward, float and double.
 *
 * One call runs a whole layer over a whole batch of sequences: input projection, recurrence,
 * gates, and in the backward pass the input/state gradients, weight gradients and bias gradients.
 * Python only allocates the buffers (see fused_rnn.py), so a layer costs two foreign calls
 * instead of dozens of framework operations.
 *
 * Layouts (time-major, contiguous): x (T, B, I), states (T, B, H), saved gates (T, B, G) with
 * PyTorch's gate order (GRU: r, z, n; LSTM: i, f, g, o), weights per model group w_ih (K, G, I),
 * w_hh (K, G, H), biases (K, G). B = K * Bg: K independent models with Bg sequences each.
 * Forward kernels take gates (and GRU ghn) = NULL when no backward pass will follow.
 *
 * Why it is fast: HIDDEN is a compile-time constant (one build per hidden size), so all inner
 * sizes are fixed. Sequences are independent, so a block of NB sequences runs all its steps on
 * its own with its state in L1; each step's products are small matrix products over the block
 * held in NB x NJ vector registers, and the gate functions run on whole vectors with an inline
 * exponential. Gates are padded to whole vectors (HP >= H lanes) inside the kernel only; padding
 * lanes hold zeros throughout. Vectors are GCC/Clang vector extensions (AVX-512, AVX or SSE
 * width as the CPU has; any other target gets 16-byte vectors).
 *
 * Threads: built with OpenMP (the default where PyTorch's runtime is libgomp, which the process
 * has loaded, so its warm, spinning workers are reused), a call runs on `threads` threads: over
 * model groups (the evaluation's banks), or for a single model (a TimeGAN layer) over its blocks,
 * each thread adding weight gradients into its own slot, summed in slot order afterwards. Without OpenMP, groups run on POSIX threads started per call, which
 * Python asks for only for large banks (new threads compete with PyTorch's spinning workers).
 */
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include <pthread.h>
#include <stdint.h>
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
#if VBYTES == 64
#include <immintrin.h> /* exp's rounding and scaling, non-temporal stores (VROUND, VSCALEF, VSTREAM) */
#endif
#define ALIGNED __attribute__((aligned(64)))
#define ALWAYS static inline __attribute__((always_inline))
#define UNROLL _Pragma("GCC unroll 32")
#define CEIL(a, b) (((a) + (b) - 1) / (b))
#define MIN(a, b) ((a) < (b) ? (a) : (b))
#define MAX(a, b) ((a) > (b) ? (a) : (b))
/* Register tile width in vectors: a divisor of the row's vector count, at most 6. */
#define TILE(nv) ((nv) % 6 == 0 ? 6 : (nv) % 4 == 0 ? 4 : (nv) % 5 == 0 ? 5 : (nv) % 3 == 0 ? 3 : (nv) % 2 == 0 ? 2 : 1)

enum { H = HIDDEN };
#define STREAM_BYTES ((size_t)4 << 20) /* beyond a core's L2 */

/* Zeroed, 64-byte aligned scratch (padding lanes must start at zero). */
static void* scratch(size_t bytes) {
    size_t size = CEIL(bytes ? bytes : 1, 64) * 64;
    void* p = aligned_alloc(64, size);
    if (!p) abort();
    memset(p, 0, size);
    return p;
}

static inline int done(const int* len, int t, int b) { return len && t >= len[b]; }

/* fn(job, g) for every model group g, the groups split in contiguous ranges over threads. */
typedef void (*group_fn)(const void* job, int g);
#ifndef _OPENMP
struct range { group_fn fn; const void* job; int begin, end; };
static void* run_range(void* p) {
    const struct range* r = (const struct range*)p;
    for (int g = r->begin; g < r->end; ++g) r->fn(r->job, g);
    return NULL;
}
#endif
static void run_groups(int groups, int threads, group_fn fn, const void* job) {
    enum { MAX_THREADS = 64 };
    threads = MAX(1, MIN(MIN(threads, groups), MAX_THREADS));
#ifdef _OPENMP
    /* The process's OpenMP runtime is PyTorch's (same soname, loaded first): its workers are awake
     * after any torch op, where new threads would share the cores with them while they spin. */
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (int g = 0; g < groups; ++g) fn(job, g);
#else
    struct range ranges[MAX_THREADS];
    pthread_t tid[MAX_THREADS];
    int started[MAX_THREADS] = {0};
    for (int i = 0; i < threads; ++i)
        ranges[i] = (struct range){fn, job, (int)((long)groups * i / threads), (int)((long)groups * (i + 1) / threads)};
    for (int i = 1; i < threads; ++i) started[i] = pthread_create(&tid[i], NULL, run_range, &ranges[i]) == 0;
    run_range(&ranges[0]);
    for (int i = 1; i < threads; ++i) {
        if (started[i]) pthread_join(tid[i], NULL);
        else run_range(&ranges[i]); /* no thread to spare: run it here */
    }
#endif
}

#define REAL float
#define INT int32_t
#define NAME(x) x##_f32
#define MANTISSA 23
#define EXP_BIAS 127
#define EXP_MAX 88.0f
#define EXP_MIN -87.0f
#define POLY_DEGREE 6
#define ROUND_MAGIC 12582912.0f
#define VMIN(a, b) _mm512_min_ps((__m512)(a), (__m512)(b))
#define VROUND(a) _mm512_roundscale_ps((__m512)(a), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC)
#define VSCALEF(a, b) _mm512_scalef_ps((__m512)(a), (__m512)(b))
#define VSTREAM(p, v) _mm512_stream_ps((float*)(p), (__m512)(v))
#include "recurrent_cell.h"
#undef REAL
#undef INT
#undef NAME
#undef MANTISSA
#undef EXP_BIAS
#undef EXP_MAX
#undef EXP_MIN
#undef POLY_DEGREE
#undef ROUND_MAGIC
#undef VMIN
#undef VROUND
#undef VSCALEF
#undef VSTREAM

#define REAL double
#define INT int64_t
#define NAME(x) x##_f64
#define MANTISSA 52
#define EXP_BIAS 1023
#define EXP_MAX 708.0
#define EXP_MIN -707.0
#define POLY_DEGREE 12
#define ROUND_MAGIC 6755399441055744.0
#define VMIN(a, b) _mm512_min_pd((__m512d)(a), (__m512d)(b))
#define VROUND(a) _mm512_roundscale_pd((__m512d)(a), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC)
#define VSCALEF(a, b) _mm512_scalef_pd((__m512d)(a), (__m512d)(b))
#define VSTREAM(p, v) _mm512_stream_pd((double*)(p), (__m512d)(v))
#include "recurrent_cell.h"
