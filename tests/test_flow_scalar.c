/* tests/test_flow.c again, on mm_flow's portable scalar path (MM_FLOW_NO_SIMD:
 * what targets without SSE2 compile), so that both paths are held to the
 * brute-force reference. mm_flow.c is compiled into this binary; the
 * library's copy is then not linked. */
#define MM_FLOW_NO_SIMD 1
#include "mm_flow.c"
#include "test_flow.c"
