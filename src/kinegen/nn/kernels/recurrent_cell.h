/* The layer kernels for one floating-point type; included by recurrent.c once per type with
 * REAL, INT (same-width integer), NAME(x) (type suffix), and the exponential's constants.
 * In four parts, included in this order (no include guards: each pass defines one type's kernels). */
#include "recurrent_common.h"
#include "recurrent_gru.h"
#include "recurrent_lstm.h"
#include "recurrent_run.h"
