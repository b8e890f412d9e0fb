/* mimic bench-learn: timings of the learning core, to be read beside the
 * scikit-learn / gmr baseline of tools/bench_learn_ref.py on the same data
 * (tools/bench_learn.sh runs both and prints the ratios). Measures; asserts
 * nothing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "mm_cmd.h"
#include "mm_csv.h"
#include "mm_bench.h"
#include "mm_dmm.h"
#include "mm_error.h"
#include "mm_gmm.h"
#include "mm_gmr.h"
#include "mm_skill_lookup.h"

static volatile double sink; /* keeps the optimiser from removing measured work */

MM_CMD(bench_learn, "benchmark EM, BIC sweep, GMR, DMM maximisers and skill lookups")
{
  const char *data = "tests/data/ref/gmm_c.csv", *dmm_data = "tests/data/ref/gmm_a.csv";
  int json = 0, reps = 20, k = 5, kmax = 8;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--json")) json = 1;
    else if (!strcmp(argv[i], "--data") && i + 1 < argc) data = argv[++i];
    else if (!strcmp(argv[i], "--dmm-data") && i + 1 < argc) dmm_data = argv[++i];
    else if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--k") && i + 1 < argc) k = atoi(argv[++i]);
    else {
      fprintf(stderr, "usage: mimic bench-learn [--data CSV] [--dmm-data CSV(2 columns: x,v)] [--k K] [--reps N] [--json]\n");
      return 2;
    }
  }
  if (reps < 1 || k < 1 || k > MM_GMM_MAX_K) return 2;
  char err[512];
  mm_csv_t t, td;
  if (mm_csv_read(data, &t, err, sizeof err) || mm_csv_read(dmm_data, &td, err, sizeof err)) {
    fprintf(stderr, "mimic bench-learn: %s\n", err);
    return 1;
  }
  if (td.cols != 2 || t.cols > MM_GMM_MAX_D) {
    fprintf(stderr, "mimic bench-learn: --dmm-data needs 2 columns (state, velocity)\n");
    return 1;
  }
  size_t wl = mm_gmm_work_doubles(t.rows, kmax);
  double *work = malloc(wl * sizeof(double));
  double *times = malloc((size_t)reps * sizeof(double));
  static mm_gmm_t g, g2;
  static mm_gmr_t r;
  mm_gmm_opts_t o;
  mm_gmm_opts_default(&o);
  o.stop = MM_GMM_STOP_MEAN; /* the same rule and tol as the sklearn baseline */
  o.tol = 1e-3;
  mm_gmm_info_t info;
  int iters = 0;
  for (int i = 0; i < reps; i++) {
    o.seed = (uint64_t)i;
    double t0 = mm_bench_now_s();
    mm_gmm_fit(&g, t.v, NULL, t.rows, t.cols, k, &o, work, wl, &info);
    times[i] = mm_bench_now_s() - t0;
    iters += info.iters;
  }
  double em_ms = 1e3 * mm_bench_median(times, reps);
  double em_iters = (double)iters / reps;
  int sweep_reps = reps < 5 ? reps : 5;
  for (int i = 0; i < sweep_reps; i++) {
    o.seed = (uint64_t)i;
    double t0 = mm_bench_now_s();
    mm_gmm_select(&g2, t.v, NULL, t.rows, t.cols, 1, kmax, MM_GMM_BIC, &o, work, wl, &info, NULL);
    times[i] = mm_bench_now_s() - t0;
  }
  double sweep_ms = 1e3 * mm_bench_median(times, sweep_reps);
  /* GMR: given column 0 (time in the trajectory sets), all others out */
  int in[1] = {0};
  mm_gmr_prepare(&r, &g, in, 1, NULL, 0);
  const int nq = 200000;
  double mean[MM_GMM_MAX_D], cov[MM_GMM_MAX_D * MM_GMM_MAX_D];
  double t0 = mm_bench_now_s();
  for (int i = 0; i < nq; i++) {
    double x = (double)i / nq;
    mm_gmr_query(&r, &x, mean, cov, NULL);
    sink += mean[0] + cov[0];
  }
  double gmr_ns = 1e9 * (mm_bench_now_s() - t0) / nq;
  /* DMM maximisation per method, none and mw policies, 64 states */
  static mm_dmm_t d;
  size_t wl2 = mm_gmm_work_doubles(td.rows, 3);
  double *work2 = malloc(wl2 * sizeof(double));
  o.seed = 0;
  mm_gmm_fit(&g2, td.v, NULL, td.rows, 2, 3, &o, work2, wl2, &info);
  free(work2);
  mm_dmm_init(&d, &g2, 1, 0.5, 1.0);
  double lo = INFINITY, hi = -INFINITY;
  for (int j = 0; j < td.rows; j++) {
    lo = fmin(lo, td.v[2 * j]);
    hi = fmax(hi, td.v[2 * j]);
  }
  if (json) printf("{\"data\":\"%s\",\"n\":%d,\"d\":%d,\"k\":%d,\"em_fit_ms\":%.6g,\"em_iters\":%.3g,\"bic_sweep_k\":[1,%d],"
                   "\"bic_sweep_ms\":%.6g,\"gmr_query_ns\":%.6g,\"dmm\":{",
                   data, t.rows, t.cols, k, em_ms, em_iters, kmax, sweep_ms, gmr_ns);
  else printf("EM fit (n %d, d %d, K %d): %.3f ms median, %.1f iterations\nBIC sweep K 1..%d: %.3f ms\n"
              "GMR query (mean + covariance): %.1f ns\nDMM maximisation (%s, K 3, eps 0.5), 64 states:\n",
              t.rows, t.cols, k, em_ms, em_iters, kmax, sweep_ms, gmr_ns, dmm_data);
  const int ns = 64;
  for (int m = 0; mm_opt_methods[m]; m++) {
    for (int pol = 0; pol <= 2; pol += 2) {
      long it = 0, conv = 0;
      double fsum = 0;
      t0 = mm_bench_now_s();
      for (int s = 0; s < ns; s++) {
        double xi = lo + (hi - lo) * (s + 0.5) / ns, v;
        mm_opt_result_t res;
        if (mm_dmm_maximise(&d, &xi, mm_opt_methods[m], pol, NULL, NULL, &v, &res) == 0) {
          it += res.total_iters;
          conv += res.converged;
          fsum += res.f;
        }
      }
      double us = 1e6 * (mm_bench_now_s() - t0) / ns;
      if (json)
        printf("%s\"%s_%s\":{\"iters\":%.4g,\"us\":%.4g,\"converged\":%ld,\"of\":%d,\"mean_f\":%.8g}",
               (m || pol) ? "," : "", mm_opt_methods[m]->name, pol ? "mw" : "none", (double)it / ns, us, conv, ns,
               fsum / ns);
      else
        printf("  %-9s %-4s iterations %6.1f  %8.2f us  converged %ld/%d  mean f %.6g\n", mm_opt_methods[m]->name,
               pol ? "mw" : "none", (double)it / ns, us, conv, ns, fsum / ns);
    }
  }
  /* lookups, beside a bare loop that does the same bookkeeping */
  const long nl = 20000000;
  static double tab[1750 * 6], grid1[256], grid2[64 * 64 * 2];
  for (int i = 0; i < 1750 * 6; i++) tab[i] = sin(i * 0.001);
  for (int i = 0; i < 256; i++) grid1[i] = cos(i * 0.01);
  for (int i = 0; i < 64 * 64 * 2; i++) grid2[i] = sin(i * 0.003);
  mm_skill_lookup_t lg = {.kind = MM_SKILL_GMR, .n_out = 6, .ticks = 1750, .rate_hz = 30, .table = tab};
  mm_skill_lookup_t l1 = {.kind = MM_SKILL_DMM, .n_out = 1, .dx = 1, .n = {256}, .lo = {-2.1}, .hi = {-1.2}, .table = grid1};
  mm_skill_lookup_t l2 = {.kind = MM_SKILL_DMM, .n_out = 2, .dx = 2, .n = {64, 64}, .lo = {-1, -1}, .hi = {1, 1}, .table = grid2};
  mm_skill_lookup_init(&lg);
  mm_skill_lookup_init(&l1);
  mm_skill_lookup_init(&l2);
  double out[6];
  t0 = mm_bench_now_s();
  for (long i = 0; i < nl; i++) {
    out[0] = (double)(i % 1750);
    sink += out[0];
  }
  double bare_ns = 1e9 * (mm_bench_now_s() - t0) / nl;
  t0 = mm_bench_now_s();
  for (long i = 0; i < nl; i++) {
    mm_skill_lookup_gmr(&lg, i % 1750, out);
    sink += out[0];
  }
  double lg_ns = 1e9 * (mm_bench_now_s() - t0) / nl;
  t0 = mm_bench_now_s();
  for (long i = 0; i < nl; i++) {
    double x = -2.1 + 0.9 * (double)(i & 1023) / 1024;
    mm_skill_lookup_dmm(&l1, &x, out);
    sink += out[0];
  }
  double l1_ns = 1e9 * (mm_bench_now_s() - t0) / nl;
  t0 = mm_bench_now_s();
  for (long i = 0; i < nl; i++) {
    double x[2] = {-1 + 2.0 * (double)(i & 1023) / 1024, -1 + 2.0 * (double)((i >> 3) & 1023) / 1024};
    mm_skill_lookup_dmm(&l2, x, out);
    sink += out[0];
  }
  double l2_ns = 1e9 * (mm_bench_now_s() - t0) / nl;
  if (json)
    printf("},\"lookup_bare_loop_ns\":%.4g,\"lookup_gmr_ns\":%.4g,\"lookup_dmm_1d_ns\":%.4g,\"lookup_dmm_2d_ns\":%.4g}\n",
           bare_ns, lg_ns, l1_ns, l2_ns);
  else
    printf("skill lookup: bare loop %.2f ns, GMR tick %.2f ns, DMM 1-D %.2f ns, DMM 2-D %.2f ns\n", bare_ns, lg_ns,
           l1_ns, l2_ns);
  free(work);
  free(times);
  mm_csv_free(&t);
  mm_csv_free(&td);
  return 0;
}
