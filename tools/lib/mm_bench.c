#include "mm_bench.h"
#include <stdlib.h>
#include <time.h>

static double clock_s(clockid_t id)
{
  struct timespec ts;
  clock_gettime(id, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double mm_bench_now_s(void) { return clock_s(CLOCK_MONOTONIC); }
double mm_bench_thread_cpu_s(void) { return clock_s(CLOCK_THREAD_CPUTIME_ID); }
double mm_bench_process_cpu_s(void) { return clock_s(CLOCK_PROCESS_CPUTIME_ID); }

int mm_bench_cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double mm_bench_median(double *v, int n)
{
  qsort(v, (size_t)n, sizeof *v, mm_bench_cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
