/* mimic bench-recog: timings of the action recognition pipeline, each
 * beside its reference in the same run (ratios, not absolute promises).
 *
 *   mimic bench-recog [--pcd FILE] [--data UTKDIR] [--points N] [--reps R] [--json]
 *
 * - voxel filter (2 cm) and k-d tree build on the real Kinect cloud
 *   (default $MM_DATA/pcl/five_people.pcd, all valid points);
 * - 3D motion flow for one frame pair: a crop of that real cloud (the raw
 *   points inside the sphere around its centroid that holds the N nearest
 *   filtered points, default 7500) and a rigidly moved copy 33 ms later, with
 *   the k-d tree and with brute-force search (the reference); and the same
 *   crop as a 30 fps stream moving on every frame (mm_flow_push: per frame
 *   one filter and one tree, the previous frame's reused, as mimic recognize
 *   and the recording sets' flow do);
 * - skeleton descriptor (d_P, F = 30) and 1-NN time per UTKinect sequence.
 * Single thread. Times are medians over R repetitions. */
#include <getopt.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "mm_bench.h"
#include "mm_cmd.h"
#include "mm_desc.h"
#include "mm_error.h"
#include "mm_eval.h"
#include "mm_flow.h"
#include "mm_kdtree.h"
#include "mm_knn.h"
#include "mm_pcd.h"
#include "mm_voxel.h"

MM_CMD(bench_recog, "benchmark voxel filter, k-d tree, 3D flow (vs brute force), descriptors, 1-NN")
{
  const char *pcd = NULL, *utk = NULL;
  int npts = 7500, reps = 5, json = 0;
  static const struct option lo[] = {{"pcd", 1, 0, 'p'}, {"data", 1, 0, 'd'}, {"points", 1, 0, 'n'},
                                     {"reps", 1, 0, 'r'}, {"json", 0, 0, 'j'}, {0, 0, 0, 0}};
  optind = 1;
  int c;
  while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
    switch (c) {
    case 'p': pcd = optarg; break;
    case 'd': utk = optarg; break;
    case 'n': npts = atoi(optarg); break;
    case 'r': reps = atoi(optarg); break;
    case 'j': json = 1; break;
    default:
      fprintf(stderr, "usage: mimic bench-recog [--pcd FILE] [--data UTKDIR] [--points N] [--reps R] [--json]\n");
      return 2;
    }
  }
  if (reps < 1 || reps > 1000 || npts < 100) {
    fprintf(stderr, "mimic bench-recog: --reps 1..1000, --points >= 100\n");
    return 2;
  }
  char p1[1024], p2[1024];
  if (!pcd)
    pcd = mm_cmd_data_path(p1, sizeof p1, "pcl/five_people.pcd");
  if (!utk)
    utk = mm_cmd_data_path(p2, sizeof p2, "utkinect/joints");
  char err[512];
  mm_cloud_point_t *raw;
  mm_pcd_info_t info;
  int rc = mm_pcd_read(pcd, true, &raw, &info, err, sizeof err);
  if (rc) {
    fprintf(stderr, "mimic bench-recog: %s\n", err);
    return 1;
  }
  int n = (int)info.n_points;
  json_t *out = json_object();
  json_object_set_new(out, "pcd", json_string(pcd));
  json_object_set_new(out, "pcd_valid_points", json_integer(n));
  /* voxel filter + index build on the whole real cloud */
  size_t vw = mm_voxel_work_size(n), kw = mm_kd_work_size(n);
  void *vwork = malloc(vw), *kwork = malloc(kw);
  mm_cloud_point_t *filt = malloc((size_t)n * sizeof *filt);
  mm_voxel_t vox;
  mm_kdtree_t kd;
  mm_voxel_init(&vox, 0.02f, n, vwork, vw);
  mm_kd_init(&kd, n, kwork, kw);
  mm_cloud_t in = {raw, n, n, 0}, fo = {filt, 0, n, 0};
  double tv[1000], tk[1000];
  for (int r = 0; r < reps; r++) {
    double t0 = mm_bench_now_s();
    mm_voxel_filter(&vox, &in, &fo);
    double t1 = mm_bench_now_s();
    mm_kd_build(&kd, fo.pts, fo.n);
    tk[r] = mm_bench_now_s() - t1;
    tv[r] = t1 - t0;
  }
  json_object_set_new(out, "voxel_points_out", json_integer(fo.n));
  json_object_set_new(out, "voxel_filter_ms", json_real(1e3 * mm_bench_median(tv, reps)));
  json_object_set_new(out, "kdtree_build_ms", json_real(1e3 * mm_bench_median(tk, reps)));
  /* crop: the npts filtered points nearest the centroid, and the raw points in their box */
  double cx = 0, cy = 0, cz = 0;
  for (int i = 0; i < fo.n; i++)
    cx += fo.pts[i].x, cy += fo.pts[i].y, cz += fo.pts[i].z;
  float q[3] = {(float)(cx / fo.n), (float)(cy / fo.n), (float)(cz / fo.n)};
  if (npts > fo.n)
    npts = fo.n;
  mm_kd_hit_t *hits = malloc((size_t)npts * sizeof *hits);
  int nh = mm_kd_knn(&kd, q, npts, hits);
  float r2 = nh > 0 ? hits[nh - 1].d2 : 0.0f; /* the sphere holding those voxels */
  int ns = 0;
  mm_cloud_point_t *src = malloc((size_t)n * sizeof *src), *tgt = malloc((size_t)n * sizeof *tgt);
  for (int i = 0; i < n; i++) {
    float v[3] = {raw[i].x, raw[i].y, raw[i].z};
    if (mm_kd_d2(v, q) <= r2)
      src[ns++] = raw[i];
  }
  const float ang = 0.05f, tr[3] = {0.025f, 0.01f, -0.015f};
  for (int i = 0; i < ns; i++) {
    float x = src[i].x - q[0], z = src[i].z - q[2];
    tgt[i] = src[i];
    tgt[i].x = cosf(ang) * x + sinf(ang) * z + q[0] + tr[0];
    tgt[i].y = src[i].y + tr[1];
    tgt[i].z = -sinf(ang) * x + cosf(ang) * z + q[2] + tr[2];
  }
  mm_cloud_t cs = {src, ns, ns, 0}, ct = {tgt, ns, ns, 33333};
  mm_flow_cfg_t fc;
  mm_flow_defaults(&fc);
  size_t fw = mm_flow_work_size(&fc, ns);
  void *fwork = malloc(fw);
  mm_flow_vec_t *vec = malloc((size_t)ns * sizeof *vec);
  mm_flow_t fl;
  double tf[1000], tb[1000], cf[1000], cb[1000];
  int nf = 0, nb = 0, agree = 1, pair_voxels = 0;
  int32_t *t2s = malloc((size_t)ns * sizeof *t2s);
  for (int mode = 0; mode < 2; mode++) {
    /* 0: k-d tree (default), 1: brute force (the reference) */
    fc.brute_force = mode == 1;
    mm_flow_init(&fl, &fc, ns, fwork, fw);
    int breps = mode ? (reps < 3 ? reps : 3) : reps;
    for (int r = 0; r < breps; r++) {
      double t0 = mm_bench_now_s(), c0 = mm_bench_thread_cpu_s();
      int k = mm_flow_compute(&fl, &cs, &ct, vec, ns);
      (mode ? tb : tf)[r] = mm_bench_now_s() - t0;
      (mode ? cb : cf)[r] = mm_bench_thread_cpu_s() - c0;
      if (mode)
        nb = k;
      else
        nf = k;
    }
    if (!mode)
      memcpy(t2s, fl.t2s, (size_t)fl.stats.n_tgt * sizeof *t2s);
    else
      for (int t = 0; t < fl.stats.n_tgt; t++)
        agree &= t2s[t] == fl.t2s[t];
    if (!mode) {
      json_object_set_new(out, "flow_raw_points", json_integer(ns));
      json_object_set_new(out, "flow_points_after_voxel", json_integer(fl.stats.n_tgt));
      pair_voxels = fl.stats.n_tgt;
      json_object_set_new(out, "flow_reciprocal", json_integer(fl.stats.n_recip));
    }
  }
  /* a stream: the crop moving on (rotation and translation as above, once
   * more every frame); mm_flow_push filters and indexes each new cloud once
   * and keeps it as the next source, so a frame costs one filter, one tree
   * and the flow, not the pair's two of each */
  double ts[1000], csm[1000];
  int ks = 0;
  fc.brute_force = false;
  mm_flow_init(&fl, &fc, ns, fwork, fw);
  for (int f = 0; f <= reps; f++) {
    float a = ang * (float)f, ca = cosf(a), sa = sinf(a);
    for (int i = 0; i < ns; i++) {
      float x = src[i].x - q[0], z = src[i].z - q[2];
      tgt[i] = src[i];
      tgt[i].x = ca * x + sa * z + q[0] + tr[0] * (float)f;
      tgt[i].y = src[i].y + tr[1] * (float)f;
      tgt[i].z = -sa * x + ca * z + q[2] + tr[2] * (float)f;
    }
    mm_cloud_t cf2 = {tgt, ns, ns, (int64_t)f * 33333};
    double t0 = mm_bench_now_s(), c0 = mm_bench_thread_cpu_s();
    int k = mm_flow_push(&fl, &cf2, vec, ns);
    if (f > 0) {
      ts[f - 1] = mm_bench_now_s() - t0;
      csm[f - 1] = mm_bench_thread_cpu_s() - c0;
      ks = k;
    }
  }
  json_object_set_new(out, "flow_stream_ms", json_real(1e3 * mm_bench_median(ts, reps)));
  json_object_set_new(out, "flow_stream_cpu_ms", json_real(1e3 * mm_bench_median(csm, reps)));
  json_object_set_new(out, "flow_stream_fps", json_real(1.0 / mm_bench_median(csm, reps)));
  json_object_set_new(out, "flow_stream_vectors", json_integer(ks));
  printf("flow in a stream (one filter + one tree per frame): %.2f ms a frame (cpu %.2f ms, %.1f fps)\n",
         1e3 * mm_bench_median(ts, reps), 1e3 * mm_bench_median(csm, reps), 1.0 / mm_bench_median(csm, reps));
  double mf = mm_bench_median(tf, reps), mb = mm_bench_median(tb, reps < 3 ? reps : 3);
  double mcf = mm_bench_median(cf, reps), mcb = mm_bench_median(cb, reps < 3 ? reps : 3);
  json_object_set_new(out, "flow_vectors", json_integer(nf));
  json_object_set_new(out, "flow_ms", json_real(1e3 * mf));
  json_object_set_new(out, "flow_fps", json_real(1.0 / mf));
  json_object_set_new(out, "flow_brute_ms", json_real(1e3 * mb));
  json_object_set_new(out, "flow_brute_fps", json_real(1.0 / mb));
  json_object_set_new(out, "flow_speedup_vs_brute", json_real(mb / mf));
  json_object_set_new(out, "flow_cpu_ms", json_real(1e3 * mcf));
  json_object_set_new(out, "flow_brute_cpu_ms", json_real(1e3 * mcb));
  json_object_set_new(out, "flow_matches_equal_brute", json_boolean(agree && nf == nb));
  printf("voxel filter %d -> %d points: %.2f ms; k-d build: %.2f ms\n", n, fo.n, 1e3 * mm_bench_median(tv, reps),
         1e3 * mm_bench_median(tk, reps));
  printf("flow (%d raw -> %d voxels, %d vectors): k-d %.2f ms (%.1f fps, cpu %.2f ms), brute %.1f ms (%.2f fps, cpu "
         "%.1f ms), %s\n", ns, pair_voxels, nf, 1e3 * mf, 1.0 / mf, 1e3 * mcf, 1e3 * mb, 1.0 / mb, 1e3 * mcb,
         agree ? "same matches" : "MATCHES DIFFER");
  /* descriptors and 1-NN per sequence */
  mm_eval_clips_t clips;
  rc = mm_eval_load_utk(utk, NULL, &clips, err, sizeof err);
  if (!rc) {
    mm_desc_cfg_t dc;
    mm_desc_defaults(&dc);
    int dim = mm_desc_seq_dim(&dc);
    float *d = malloc((size_t)dim * clips.n * sizeof(float));
    double t0 = mm_bench_now_s();
    for (int i = 0; i < clips.n; i++)
      mm_desc_sequence(&dc, clips.clip[i].frames, clips.clip[i].n, d + (size_t)i * dim);
    double tdesc = (mm_bench_now_s() - t0) / clips.n;
    size_t w = mm_knn_work_size(clips.n, dim, 0);
    void *kn = malloc(w);
    mm_knn_t knn;
    mm_knn_init(&knn, clips.n, dim, 0, kn, w);
    for (int i = 0; i < clips.n; i++)
      mm_knn_add(&knn, d + (size_t)i * dim, clips.clip[i].label);
    mm_knn_result_t res;
    t0 = mm_bench_now_s();
    for (int i = 0; i < clips.n; i++)
      mm_knn_classify(&knn, d + (size_t)i * dim, &res, NULL, 0);
    double tnn = (mm_bench_now_s() - t0) / clips.n;
    json_object_set_new(out, "sequences", json_integer(clips.n));
    json_object_set_new(out, "descriptor_us_per_sequence", json_real(1e6 * tdesc));
    json_object_set_new(out, "nn_us_per_sequence", json_real(1e6 * tnn));
    json_object_set_new(out, "nn_training_set", json_integer(clips.n));
    printf("d_P F=30 descriptor: %.1f us/sequence; 1-NN over %d: %.1f us/sequence\n", 1e6 * tdesc, clips.n,
           1e6 * tnn);
    free(kn);
    free(d);
    mm_eval_clips_free(&clips);
  } else {
    fprintf(stderr, "mimic bench-recog: skipping descriptors: %s\n", err);
  }
  if (json) {
    char *s = json_dumps(out, JSON_COMPACT | JSON_REAL_PRECISION(6));
    printf("%s\n", s);
    free(s);
  }
  json_decref(out);
  free(raw), free(filt), free(vwork), free(kwork), free(hits), free(src), free(tgt), free(fwork), free(vec),
      free(t2s);
  return 0;
}
