/* Leave-one-person-out and split evaluation of the 1-NN classifier. */
#include "mm_eval.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "mm_desc.h"
#include "mm_error.h"
#include "mm_knn.h"
#include "mm_rec.h"
#include <dirent.h>

int mm_eval_set_init(mm_eval_set_t *s, int dim, int cap)
{
  memset(s, 0, sizeof *s);
  if (dim <= 0 || cap <= 0)
    return MM_EINVAL;
  s->dim = dim;
  s->cap = cap;
  s->x = malloc((size_t)dim * cap * sizeof(float));
  s->label = malloc((size_t)cap * sizeof(int32_t));
  s->subject = malloc((size_t)cap * sizeof(int32_t));
  if (!s->x || !s->label || !s->subject) {
    mm_eval_set_free(s);
    return MM_ENOMEM;
  }
  return 0;
}

void mm_eval_set_free(mm_eval_set_t *s)
{
  free(s->x);
  free(s->label);
  free(s->subject);
  s->x = NULL;
  s->label = s->subject = NULL;
  s->n = s->cap = 0;
}

int mm_eval_class(mm_eval_set_t *s, const char *name)
{
  for (int i = 0; i < s->n_classes; i++)
    if (!strcasecmp(s->class_name[i], name))
      return i;
  if (s->n_classes >= MM_EVAL_MAX_CLASSES)
    return MM_EFULL;
  snprintf(s->class_name[s->n_classes], MM_NAME_LEN, "%s", name);
  return s->n_classes++;
}

int mm_eval_set_add(mm_eval_set_t *s, const float *x, int32_t label, int32_t subject)
{
  if (s->n >= s->cap)
    return MM_EFULL;
  memcpy(s->x + (size_t)s->n * s->dim, x, (size_t)s->dim * sizeof(float));
  s->label[s->n] = label;
  s->subject[s->n] = subject;
  s->n++;
  return 0;
}

/* One round: train on the samples where train_mask is set, test the rest of
 * those with test_mask. Accumulates into r; returns tested count or MM_E*. */
static int round_run(const mm_eval_set_t *tr, const uint8_t *trm, const mm_eval_set_t *te,
                     const uint8_t *tem, const mm_eval_opts_t *o, mm_eval_result_t *r, int *correct)
{
  int ntr = 0;
  for (int i = 0; i < tr->n; i++)
    ntr += trm[i];
  if (ntr == 0)
    return MM_EEMPTY;
  int pk = o->pca_k > 0 ? o->pca_k : 0;
  size_t w = mm_knn_work_size(ntr, tr->dim, pk);
  void *work = malloc(w);
  float *buf = malloc((size_t)tr->dim * sizeof(float));
  if (!work || !buf) {
    free(work);
    free(buf);
    return MM_ENOMEM;
  }
  mm_knn_t knn;
  int rc = mm_knn_init(&knn, ntr, tr->dim, pk, work, w);
  mm_desc_stats_t st;
  int stdz = o->standardise && o->frame_dim > 0 && o->frames * o->frame_dim == tr->dim;
  if (!rc && stdz) {
    rc = mm_desc_stats_init(&st, o->frame_dim);
    for (int i = 0; !rc && i < tr->n; i++)
      if (trm[i])
        mm_desc_stats_add(&st, tr->x + (size_t)i * tr->dim, o->frames);
    if (!rc)
      mm_desc_stats_finish(&st);
  }
  for (int i = 0; !rc && i < tr->n; i++) {
    if (!trm[i])
      continue;
    memcpy(buf, tr->x + (size_t)i * tr->dim, (size_t)tr->dim * sizeof(float));
    if (stdz)
      mm_desc_standardise(&st, buf, o->frames);
    rc = mm_knn_add(&knn, buf, tr->label[i]);
  }
  if (!rc && pk)
    rc = mm_knn_fit_pca(&knn, pk, 30, 12345);
  int tested = 0;
  *correct = 0;
  for (int i = 0; !rc && i < te->n; i++) {
    if (!tem[i])
      continue;
    memcpy(buf, te->x + (size_t)i * te->dim, (size_t)te->dim * sizeof(float));
    if (stdz)
      mm_desc_standardise(&st, buf, o->frames);
    mm_knn_result_t res;
    rc = mm_knn_classify(&knn, buf, &res, NULL, 0);
    if (rc)
      break;
    int t = te->label[i], p = res.label;
    if (t >= 0 && t < MM_EVAL_MAX_CLASSES && p >= 0 && p < MM_EVAL_MAX_CLASSES)
      r->confusion[t][p]++;
    tested++;
    if (p == t)
      (*correct)++;
  }
  free(work);
  free(buf);
  return rc ? rc : tested;
}

static void finish(mm_eval_result_t *r)
{
  for (int c = 0; c < r->n_classes; c++) {
    int row = 0;
    for (int p = 0; p < r->n_classes; p++)
      row += r->confusion[c][p];
    r->class_acc[c] = row ? (double)r->confusion[c][c] / row : NAN;
  }
  r->overall_acc = r->n_test ? (double)r->n_correct / r->n_test : NAN;
}

int mm_eval_lopo(const mm_eval_set_t *s, const mm_eval_opts_t *o, mm_eval_result_t *r)
{
  memset(r, 0, sizeof *r);
  r->n_classes = s->n_classes;
  int32_t subj[MM_EVAL_MAX_SUBJECTS];
  int ns = 0;
  for (int i = 0; i < s->n; i++) {
    int k = 0;
    while (k < ns && subj[k] != s->subject[i])
      k++;
    if (k == ns) {
      if (ns >= MM_EVAL_MAX_SUBJECTS)
        return MM_EFULL;
      subj[ns++] = s->subject[i];
    }
  }
  if (ns < 2)
    return MM_EINVAL;
  for (int a = 1; a < ns; a++) /* folds in subject order */
    for (int b = a; b > 0 && subj[b - 1] > subj[b]; b--) {
      int32_t t = subj[b];
      subj[b] = subj[b - 1];
      subj[b - 1] = t;
    }
  uint8_t *trm = malloc((size_t)s->n), *tem = malloc((size_t)s->n);
  if (!trm || !tem) {
    free(trm);
    free(tem);
    return MM_ENOMEM;
  }
  double sum = 0;
  int rc = 0;
  for (int f = 0; f < ns; f++) {
    for (int i = 0; i < s->n; i++) {
      tem[i] = s->subject[i] == subj[f];
      trm[i] = !tem[i];
    }
    int correct;
    int t = round_run(s, trm, s, tem, o, r, &correct);
    if (t < 0) {
      rc = t;
      break;
    }
    r->fold_subject[f] = subj[f];
    r->fold_n[f] = t;
    r->fold_acc[f] = t ? (double)correct / t : NAN;
    r->n_test += t;
    r->n_correct += correct;
    sum += r->fold_acc[f];
    r->n_folds++;
  }
  free(trm);
  free(tem);
  if (rc)
    return rc;
  r->mean_acc = sum / r->n_folds;
  finish(r);
  return 0;
}

int mm_eval_split(const mm_eval_set_t *train, const mm_eval_set_t *test, const mm_eval_opts_t *o,
                  mm_eval_result_t *r)
{
  memset(r, 0, sizeof *r);
  if (train->dim != test->dim)
    return MM_EINVAL;
  r->n_classes = train->n_classes > test->n_classes ? train->n_classes : test->n_classes;
  uint8_t *trm = malloc((size_t)train->n + 1), *tem = malloc((size_t)test->n + 1);
  if (!trm || !tem) {
    free(trm);
    free(tem);
    return MM_ENOMEM;
  }
  memset(trm, 1, (size_t)train->n + 1);
  memset(tem, 1, (size_t)test->n + 1);
  int correct = 0;
  int t = round_run(train, trm, test, tem, o, r, &correct);
  free(trm);
  free(tem);
  if (t < 0)
    return t;
  r->n_folds = 1;
  r->fold_subject[0] = -1;
  r->fold_n[0] = t;
  r->fold_acc[0] = t ? (double)correct / t : NAN;
  r->n_test = t;
  r->n_correct = correct;
  r->mean_acc = r->fold_acc[0];
  finish(r);
  return 0;
}

static json_t *num_or_null(double v) { return isfinite(v) ? json_real(v) : json_null(); }

json_t *mm_eval_json(const mm_eval_result_t *r, const mm_eval_set_t *s)
{
  json_t *o = json_object();
  json_object_set_new(o, "mean_accuracy", num_or_null(r->mean_acc));
  json_object_set_new(o, "overall_accuracy", num_or_null(r->overall_acc));
  json_object_set_new(o, "n_test", json_integer(r->n_test));
  json_t *cl = json_array(), *pc = json_object(), *cm = json_array();
  for (int c = 0; c < r->n_classes; c++) {
    const char *nm = c < s->n_classes ? s->class_name[c] : "?";
    json_array_append_new(cl, json_string(nm));
    json_object_set_new(pc, nm, num_or_null(r->class_acc[c]));
    json_t *row = json_array();
    for (int p = 0; p < r->n_classes; p++)
      json_array_append_new(row, json_integer(r->confusion[c][p]));
    json_array_append_new(cm, row);
  }
  json_object_set_new(o, "classes", cl);
  json_object_set_new(o, "per_class_accuracy", pc);
  json_object_set_new(o, "confusion", cm);
  json_t *folds = json_array();
  for (int f = 0; f < r->n_folds; f++) {
    json_t *fo = json_object();
    if (r->fold_subject[f] >= 0)
      json_object_set_new(fo, "subject", json_integer(r->fold_subject[f]));
    json_object_set_new(fo, "n", json_integer(r->fold_n[f]));
    json_object_set_new(fo, "accuracy", num_or_null(r->fold_acc[f]));
    json_array_append_new(folds, fo);
  }
  json_object_set_new(o, "folds", folds);
  return o;
}

void mm_eval_print(const mm_eval_result_t *r, const mm_eval_set_t *s, void *file)
{
  FILE *f = file;
  fprintf(f, "confusion (rows true, columns predicted):\n%-12s", "");
  for (int p = 0; p < r->n_classes; p++)
    fprintf(f, " %5.5s", s->class_name[p]);
  fprintf(f, "   acc\n");
  for (int c = 0; c < r->n_classes; c++) {
    fprintf(f, "%-12.12s", s->class_name[c]);
    for (int p = 0; p < r->n_classes; p++)
      fprintf(f, " %5d", r->confusion[c][p]);
    fprintf(f, "  %5.1f%%\n", 100.0 * r->class_acc[c]);
  }
  for (int k = 0; k < r->n_folds; k++)
    if (r->fold_subject[k] >= 0)
      fprintf(f, "fold s%02d: %5.1f%% of %d\n", r->fold_subject[k], 100.0 * r->fold_acc[k], r->fold_n[k]);
  fprintf(f, "mean accuracy %.1f%% (overall %.1f%%, %d tested)\n", 100.0 * r->mean_acc,
          100.0 * r->overall_acc, r->n_test);
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

int mm_eval_list_utk(const char *dir, char **paths, int cap)
{
  DIR *d = opendir(dir);
  if (!d)
    return MM_EIO;
  int nn = 0;
  struct dirent *e;
  while ((e = readdir(d)) && nn < cap) {
    size_t l = strlen(e->d_name);
    if (!strncmp(e->d_name, "joints_s", 8) && l > 4 && !strcmp(e->d_name + l - 4, ".txt")) {
      size_t pl = strlen(dir) + l + 2;
      paths[nn] = malloc(pl);
      if (!paths[nn])
        break;
      snprintf(paths[nn++], pl, "%s/%s", dir, e->d_name);
    }
  }
  closedir(d);
  qsort(paths, (size_t)nn, sizeof paths[0], cmp_str);
  return nn;
}

int mm_eval_load_utk(const char *dir, const char *labels, mm_eval_clips_t *c, char *err, size_t errlen)
{
  memset(c, 0, sizeof *c);
  c->has_orientation = 1;
  char *names[256];
  int nn = mm_eval_list_utk(dir, names, 256);
  if (nn < 0) {
    snprintf(err, errlen, "%s: cannot open directory", dir);
    return MM_EIO;
  }
  int rc = 0;
  char path[MM_PATH_LEN * 2], lpath[MM_PATH_LEN * 2];
  if (!labels) {
    snprintf(lpath, sizeof lpath, "%s/actionLabel.txt", dir);
    labels = lpath;
  }
  for (int i = 0; i < nn && !rc; i++) {
    snprintf(path, sizeof path, "%s", names[i]);
    mm_rec_opts_t ro = {0};
    ro.labels_path = labels;
    mm_rec_t rec;
    rc = mm_rec_load(path, MM_FMT_UTK, &ro, &rec, err, errlen);
    if (rc)
      break;
    c->n_files++;
    int subj = 0;
    if (sscanf(rec.seq_name, "s%d", &subj) != 1)
      subj = i;
    for (int k = 0; k < rec.n_segments && !rc; k++) {
      const mm_rec_segment_t *sg = &rec.segments[k];
      if (sg->first < 0 || sg->last < sg->first)
        continue;
      int lab = -1;
      for (int q = 0; q < c->n_classes; q++)
        if (!strcasecmp(c->class_name[q], sg->action))
          lab = q;
      if (lab < 0) {
        if (c->n_classes >= MM_EVAL_MAX_CLASSES) {
          rc = MM_EFULL;
          break;
        }
        lab = c->n_classes++;
        snprintf(c->class_name[lab], MM_NAME_LEN, "%s", sg->action);
      }
      if (c->n == c->cap) {
        int ncap = c->cap ? 2 * c->cap : 64;
        mm_eval_clip_t *nc = realloc(c->clip, (size_t)ncap * sizeof *nc);
        if (!nc) {
          rc = MM_ENOMEM;
          break;
        }
        c->clip = nc;
        c->cap = ncap;
      }
      mm_eval_clip_t *cl = &c->clip[c->n];
      cl->subject = subj;
      cl->label = lab;
      snprintf(cl->seq, sizeof cl->seq, "%s", rec.seq_name);
      cl->n = sg->last - sg->first + 1;
      cl->frames = malloc((size_t)cl->n * sizeof(mm_skeleton_t));
      if (!cl->frames) {
        rc = MM_ENOMEM;
        break;
      }
      memcpy(cl->frames, rec.frames + sg->first, (size_t)cl->n * sizeof(mm_skeleton_t));
      if (!rec.has_orientation)
        c->has_orientation = 0;
      c->n++;
    }
    mm_rec_free(&rec);
  }
  for (int i = 0; i < nn; i++)
    free(names[i]);
  if (!rc && c->n == 0) {
    snprintf(err, errlen, "%s: no labelled UTKinect segment found (joints_sNN_eMM.txt + %s)", dir, labels);
    rc = MM_EEMPTY;
  }
  if (rc)
    mm_eval_clips_free(c);
  return rc;
}

void mm_eval_clips_free(mm_eval_clips_t *c)
{
  for (int i = 0; i < c->n; i++)
    free(c->clip[i].frames);
  free(c->clip);
  memset(c, 0, sizeof *c);
}

int mm_eval_describe(const mm_eval_clips_t *c, const mm_desc_cfg_t *cfg, mm_eval_set_t *s)
{
  int dim = mm_desc_seq_dim(cfg);
  if (dim < 0)
    return dim;
  int rc = mm_eval_set_init(s, dim, c->n > 0 ? c->n : 1);
  if (rc)
    return rc;
  s->n_classes = c->n_classes;
  memcpy(s->class_name, c->class_name, sizeof s->class_name);
  float *buf = malloc((size_t)dim * sizeof(float));
  if (!buf) {
    mm_eval_set_free(s);
    return MM_ENOMEM;
  }
  for (int i = 0; i < c->n && !rc; i++) {
    rc = mm_desc_sequence(cfg, c->clip[i].frames, c->clip[i].n, buf);
    if (!rc)
      rc = mm_eval_set_add(s, buf, c->clip[i].label, c->clip[i].subject);
  }
  free(buf);
  if (rc)
    mm_eval_set_free(s);
  return rc;
}
