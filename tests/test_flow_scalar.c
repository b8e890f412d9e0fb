/* tests/test_flow.c again, on mm_flow's portable scalar path (MM_FLOW_NO_SIMD:
 * what targets without SSE2 compile), so that both paths are held to the
 * brute-force reference. mm_flow.c (with the inline scans of mm_flow_scan.h)
 * and mm_flow_scan.c are compiled into this binary; the library's copies are
 * then not linked. */
#define MM_FLOW_NO_SIMD 1
#include "mm_flow.c"
#include "mm_flow_scan.c"
#include "test_flow.c"
