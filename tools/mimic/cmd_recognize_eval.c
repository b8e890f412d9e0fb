/* mimic recognize-eval: the thesis' action recognition protocol (section
 * 2.5) on labelled recordings: sequence descriptors of F frames, 1-NN,
 * leave-one-person-out over the subjects of --data DIR, or train on
 * --train DIR and test on --test DIR.
 *
 *   mimic recognize-eval --descriptor pos|orient|pos+orient|sumflow --frames F
 *        (--data DIR | --train DIR --test DIR) [--labels FILE] [--face]
 *        [--origin seq|frame] [--pca K] [--json] [--png-confusion OUT]
 *        [--png-frames OUT] [--max-frames N]
 *   mimic recognize-eval --descriptor sumflow --frames F (--clouds DIR | --train DIR --test DIR)
 *        [--no-reject] [--pool] [--jobs N] ...
 *
 * sumflow reads RGB-D recording sets (mimic render-rgbd --out DIR): the
 * flow between every two successive recorded clouds, SUMFLOW per frame, a
 * descriptor per labelled segment; leave-one-person-out over one set, or
 * --train/--test over two. --no-reject switches off the flow's outlier
 * rejection (fig. 2.6b); --pool sums the flow of every frame between the F
 * instants instead of sampling F frames (beyond the thesis); --jobs N
 * computes the flows of N recordings at once (cached in the set).
 * --png-frames sweeps F = 1..N (default 30) and plots the mean accuracy
 * (like thesis fig. 2.5); --png-confusion draws the confusion matrix of the
 * run at --frames (fig. 2.6). JSON (last line): descriptor, frames, face,
 * mean/overall accuracy, per-class accuracy, confusion, folds, sweep. */
#include <getopt.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "mm_cmd.h"
#include "mm_desc.h"
#include "mm_error.h"
#include "mm_eval.h"
#include "mm_evalplot.h"
#include "mm_sumflow.h"

static void usage(FILE *f)
{
  fprintf(f, "usage: mimic recognize-eval --descriptor pos|orient|pos+orient|sumflow --frames F\n"
             "         (--data DIR | --train DIR --test DIR) [--labels FILE] [--face]\n"
             "         [--origin seq|frame] [--pca K] [--json] [--png-confusion OUT]\n"
             "         [--png-frames OUT] [--max-frames N]\n"
             "       mimic recognize-eval --descriptor sumflow --frames F (--clouds DIR | --train DIR --test DIR)\n"
             "         [--no-reject] [--pool] [--jobs N] [--pca K] [--json] [--png-confusion OUT] [--png-frames OUT]\n");
}

/* LOPO over sa, or (sb != NULL) train on sa and test on sb, whose classes
 * are renumbered to sa's. Frees sb; sa goes to sa_out or is freed. */
static int evaluate_sets(mm_eval_set_t *sa, mm_eval_set_t *sb, const mm_eval_opts_t *o, mm_eval_result_t *r,
                         mm_eval_set_t *sa_out)
{
  int rc;
  if (sb) {
    for (int i = 0; i < sb->n; i++) /* test classes in the training numbering */
      sb->label[i] = mm_eval_class(sa, sb->class_name[sb->label[i]]);
    rc = mm_eval_split(sa, sb, o, r);
    mm_eval_set_free(sb);
  } else {
    rc = mm_eval_lopo(sa, o, r);
  }
  if (sa_out && !rc)
    *sa_out = *sa;
  else
    mm_eval_set_free(sa);
  return rc;
}

static int run_once(const mm_eval_clips_t *a, const mm_eval_clips_t *b, const mm_desc_cfg_t *dc,
                    int pca, mm_eval_result_t *r, mm_eval_set_t *sa_out)
{
  mm_eval_set_t sa, sb;
  int rc = mm_eval_describe(a, dc, &sa);
  if (rc)
    return rc;
  if (b && (rc = mm_eval_describe(b, dc, &sb)) != 0) {
    mm_eval_set_free(&sa);
    return rc;
  }
  mm_eval_opts_t o = {dc->frames, mm_desc_frame_dim(dc->kind), 1, pca};
  return evaluate_sets(&sa, b ? &sb : NULL, &o, r, sa_out);
}

/* SUMFLOW on RGB-D recording sets (mimic render-rgbd output): leave one
 * person out over one set, or train on one set and test on another. */
typedef struct {
  int frames, max_frames, json, pca, reject, pool, jobs;
  const char *png_conf, *png_frames;
} sf_opts_t;

static int sf_run(const mm_eval_flows_t *a, const mm_eval_flows_t *b, const sf_opts_t *so, int frames,
                  mm_eval_result_t *r, mm_eval_set_t *sa_out)
{
  mm_eval_set_t sa, sb;
  int rc = mm_eval_flows_describe(a, frames, so->pool, &sa);
  if (rc)
    return rc;
  if (b && (rc = mm_eval_flows_describe(b, frames, so->pool, &sb)) != 0) {
    mm_eval_set_free(&sa);
    return rc;
  }
  mm_eval_opts_t o = {frames, MM_SUMFLOW_DIM, 0, so->pca};
  return evaluate_sets(&sa, b ? &sb : NULL, &o, r, sa_out);
}

static int sumflow_eval(const char *dir_a, const char *dir_b, const sf_opts_t *so)
{
  char err[512] = "";
  mm_eval_flows_t fa, fb;
  int rc = mm_eval_flows_load(dir_a, so->reject, so->jobs, &fa, err, sizeof err);
  if (!rc && dir_b) {
    rc = mm_eval_flows_load(dir_b, so->reject, so->jobs, &fb, err, sizeof err);
    if (rc)
      mm_eval_flows_free(&fa);
  }
  if (rc) {
    fprintf(stderr, "mimic recognize-eval: %s (%s)\n", err, mm_strerror(rc));
    return 1;
  }
  mm_eval_result_t res;
  mm_eval_set_t set;
  rc = sf_run(&fa, dir_b ? &fb : NULL, so, so->frames, &res, &set);
  if (rc) {
    fprintf(stderr, "mimic recognize-eval: evaluation failed: %s\n", mm_strerror(rc));
    mm_eval_flows_free(&fa);
    if (dir_b)
      mm_eval_flows_free(&fb);
    return 1;
  }
  const char *proto = dir_b ? "train/test" : "leave-one-person-out";
  printf("sumflow, F = %d%s%s, %s: %d recorded segments, %d classes\n", so->frames,
         so->reject ? "" : ", no outlier rejection", so->pool ? ", pooled" : "", proto, set.n, set.n_classes);
  mm_eval_print(&res, &set, stdout);
  json_t *out = mm_eval_json(&res, &set);
  json_object_set_new(out, "descriptor", json_string("sumflow"));
  json_object_set_new(out, "frames", json_integer(so->frames));
  json_object_set_new(out, "outlier_rejection", json_boolean(so->reject));
  json_object_set_new(out, "pool", json_boolean(so->pool));
  json_object_set_new(out, "pca", json_integer(so->pca));
  json_object_set_new(out, "protocol", json_string(proto));
  int ret = 0;
  if (so->png_conf) {
    char title[128];
    snprintf(title, sizeof title, "SUMFLOW%s F=%d: mean accuracy %.1f%%", so->pool ? " (pooled)" : "", so->frames,
             100.0 * res.mean_acc);
    if (mm_evalplot_confusion(so->png_conf, &res, &set, title))
      ret = 1;
  }
  if (so->png_frames) {
    double acc[MM_DESC_MAX_FRAMES];
    json_t *sweep = json_array();
    for (int f = 1; f <= so->max_frames; f++) {
      mm_eval_result_t r2;
      acc[f - 1] = sf_run(&fa, dir_b ? &fb : NULL, so, f, &r2, NULL) ? 0.0 : r2.mean_acc;
      json_array_append_new(sweep, json_real(acc[f - 1]));
    }
    json_object_set_new(out, "sweep_mean_accuracy", sweep);
    if (mm_evalplot_frames(so->png_frames, acc, so->max_frames, "SUMFLOW: mean accuracy vs frames"))
      ret = 1;
  }
  if (so->json) {
    char *s = json_dumps(out, JSON_COMPACT);
    printf("%s\n", s);
    free(s);
  }
  json_decref(out);
  mm_eval_set_free(&set);
  mm_eval_flows_free(&fa);
  if (dir_b)
    mm_eval_flows_free(&fb);
  return ret;
}

MM_CMD(recognize_eval, "action recognition accuracy: 1-NN, leave-one-person-out or train/test")
{
  const char *desc = NULL, *data = NULL, *train = NULL, *test = NULL, *labels = NULL;
  const char *png_conf = NULL, *png_frames = NULL, *origin = "seq", *clouds = NULL;
  int no_reject = 0, pool = 0, jobs = 1;
  int frames = 30, json = 0, face = 0, pca = 0, max_frames = 30;
  static const struct option lo[] = {
    {"descriptor", 1, 0, 'd'}, {"frames", 1, 0, 'F'}, {"data", 1, 0, 'D'}, {"train", 1, 0, 'r'},
    {"test", 1, 0, 't'}, {"labels", 1, 0, 'l'}, {"json", 0, 0, 'j'}, {"png-confusion", 1, 0, 'c'},
    {"png-frames", 1, 0, 'f'}, {"face", 0, 0, 'a'}, {"origin", 1, 0, 'o'}, {"pca", 1, 0, 'p'},
    {"max-frames", 1, 0, 'm'}, {"clouds", 1, 0, 'C'}, {"no-reject", 0, 0, 'n'}, {"pool", 0, 0, 'P'},
    {"jobs", 1, 0, 'J'}, {"help", 0, 0, 'h'},
    {0, 0, 0, 0}};
  optind = 1;
  int c;
  while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
    switch (c) {
    case 'd': desc = optarg; break;
    case 'F': frames = atoi(optarg); break;
    case 'D': data = optarg; break;
    case 'r': train = optarg; break;
    case 't': test = optarg; break;
    case 'l': labels = optarg; break;
    case 'j': json = 1; break;
    case 'c': png_conf = optarg; break;
    case 'f': png_frames = optarg; break;
    case 'a': face = 1; break;
    case 'o': origin = optarg; break;
    case 'p': pca = atoi(optarg); break;
    case 'm': max_frames = atoi(optarg); break;
    case 'C': clouds = optarg; break;
    case 'n': no_reject = 1; break;
    case 'P': pool = 1; break;
    case 'J': jobs = atoi(optarg); break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (desc && !strcmp(desc, "sumflow") && clouds && !train && !test)
    data = clouds;
  if (desc && !strcmp(desc, "sumflow") && data && !clouds && !train && !test) {
    fprintf(stderr, "mimic recognize-eval: --descriptor sumflow reads RGB-D recordings: --clouds DIR "
                    "(mimic render-rgbd --out DIR), or --train DIR --test DIR of two such sets\n");
    return 2;
  }
  if (!desc || (!data && !(train && test)) || (data && (train || test))) {
    usage(stderr);
    return 2;
  }
  if (frames < 1 || frames > MM_DESC_MAX_FRAMES || max_frames < 1 || max_frames > MM_DESC_MAX_FRAMES ||
      pca < 0 || pca > 32) {
    fprintf(stderr, "mimic recognize-eval: --frames/--max-frames must be 1..%d, --pca 0..32\n",
            MM_DESC_MAX_FRAMES);
    return 2;
  }
  if (!strcmp(desc, "sumflow")) {
    if (jobs < 1 || jobs > 64) {
      fprintf(stderr, "mimic recognize-eval: --jobs 1..64\n");
      return 2;
    }
    sf_opts_t so = {frames, max_frames, json, pca, !no_reject, pool, jobs, png_conf, png_frames};
    return sumflow_eval(data ? data : train, data ? NULL : test, &so) ? 1 : 0;
  }
  int kind = mm_desc_kind_from_name(desc);
  if (kind < 0) {
    fprintf(stderr, "mimic recognize-eval: unknown --descriptor '%s'\n", desc);
    return 2;
  }
  mm_desc_cfg_t dc;
  mm_desc_defaults(&dc);
  dc.kind = (mm_desc_kind_t)kind;
  dc.frames = frames;
  dc.face = face;
  if (!strcmp(origin, "frame"))
    dc.origin = MM_DESC_ORIGIN_FRAME;
  else if (strcmp(origin, "seq")) {
    fprintf(stderr, "mimic recognize-eval: --origin seq|frame\n");
    return 2;
  }
  char err[512] = "";
  mm_eval_clips_t ca, cb;
  int have_b = 0;
  int rc = mm_eval_load_utk(data ? data : train, labels, &ca, err, sizeof err);
  if (!rc && !data) {
    rc = mm_eval_load_utk(test, labels, &cb, err, sizeof err);
    have_b = !rc;
    if (rc)
      mm_eval_clips_free(&ca);
  }
  if (rc) {
    fprintf(stderr, "mimic recognize-eval: %s (%s)\n", err, mm_strerror(rc));
    return 1;
  }
  if (dc.kind != MM_DESC_POS && (!ca.has_orientation || (have_b && !cb.has_orientation))) {
    fprintf(stderr, "mimic recognize-eval: --descriptor %s needs joint orientations; these "
                    "recordings (UTKinect) have positions only: d_O and d_TOT are skipped\n", desc);
    mm_eval_clips_free(&ca);
    if (have_b)
      mm_eval_clips_free(&cb);
    return 1;
  }
  mm_eval_result_t res;
  mm_eval_set_t set;
  rc = run_once(&ca, have_b ? &cb : NULL, &dc, pca, &res, &set);
  if (rc) {
    fprintf(stderr, "mimic recognize-eval: evaluation failed: %s\n", mm_strerror(rc));
    mm_eval_clips_free(&ca);
    if (have_b)
      mm_eval_clips_free(&cb);
    return 1;
  }
  printf("%s, F = %d%s%s, %s: %d clips of %d files, %d classes\n", mm_desc_kind_name(dc.kind),
         frames, face ? ", facing-normalised" : "", dc.origin == MM_DESC_ORIGIN_FRAME ? ", per-frame origin" : "",
         data ? "leave-one-person-out" : "train/test", ca.n + (have_b ? cb.n : 0),
         ca.n_files + (have_b ? cb.n_files : 0), set.n_classes);
  mm_eval_print(&res, &set, stdout);
  json_t *out = mm_eval_json(&res, &set);
  json_object_set_new(out, "descriptor", json_string(mm_desc_kind_name(dc.kind)));
  json_object_set_new(out, "frames", json_integer(frames));
  json_object_set_new(out, "face", json_boolean(face));
  json_object_set_new(out, "origin", json_string(origin));
  json_object_set_new(out, "pca", json_integer(pca));
  json_object_set_new(out, "protocol", json_string(data ? "leave-one-person-out" : "train/test"));
  int ret = 0;
  if (png_conf) {
    char title[128];
    snprintf(title, sizeof title, "%s F=%d%s: mean accuracy %.1f%%", mm_desc_kind_name(dc.kind), frames,
             face ? " (facing)" : "", 100.0 * res.mean_acc);
    rc = mm_evalplot_confusion(png_conf, &res, &set, title);
    if (rc) {
      fprintf(stderr, "mimic recognize-eval: %s: %s\n", png_conf, mm_strerror(rc));
      ret = 1;
    }
  }
  if (png_frames) {
    double acc[MM_DESC_MAX_FRAMES];
    json_t *sweep = json_array();
    for (int f = 1; f <= max_frames; f++) {
      mm_desc_cfg_t d2 = dc;
      d2.frames = f;
      mm_eval_result_t r2;
      rc = run_once(&ca, have_b ? &cb : NULL, &d2, pca, &r2, NULL);
      acc[f - 1] = rc ? 0.0 : r2.mean_acc;
      json_array_append_new(sweep, json_real(acc[f - 1]));
    }
    json_object_set_new(out, "sweep_mean_accuracy", sweep);
    char title[128];
    snprintf(title, sizeof title, "%s%s: mean accuracy vs frames", mm_desc_kind_name(dc.kind),
             face ? " (facing)" : "");
    rc = mm_evalplot_frames(png_frames, acc, max_frames, title);
    if (rc) {
      fprintf(stderr, "mimic recognize-eval: %s: %s\n", png_frames, mm_strerror(rc));
      ret = 1;
    }
  }
  if (json) {
    char *s = json_dumps(out, JSON_COMPACT);
    printf("%s\n", s);
    free(s);
  }
  json_decref(out);
  mm_eval_set_free(&set);
  mm_eval_clips_free(&ca);
  if (have_b)
    mm_eval_clips_free(&cb);
  return ret;
}
