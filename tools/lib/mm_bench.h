/* mm_bench: the clocks and the median the `mimic bench-*` commands (and
 * other measuring tools) share. Times in seconds as doubles; a median sorts
 * its array in place. */
#ifndef MM_BENCH_H
#define MM_BENCH_H

/* CLOCK_MONOTONIC. */
double mm_bench_now_s(void);
/* CPU time of the calling thread / of the whole process: on a shared
 * machine less disturbed by other processes than the wall clock. */
double mm_bench_thread_cpu_s(void);
double mm_bench_process_cpu_s(void);
/* qsort comparator for doubles, ascending. */
int mm_bench_cmp_double(const void *a, const void *b);
/* Median of v[0..n-1], n >= 1 (mean of the two middle values when n is even). */
double mm_bench_median(double *v, int n);

#endif
