/* SUMFLOW descriptors of the labelled segments of an RGB-D recording set
 * (mm_eval.h, mm_rgbdrec.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include "mm_error.h"
#include "mm_eval.h"
#include "mm_rgbdrec.h"

/* Fill the caches of the recordings that have segments in `jobs` child
 * processes (recording i goes to child i % jobs). A child's failure is
 * not fatal here: the parent recomputes and reports it. */
static void fill_caches(const mm_rgbdrec_set_t *s, const uint8_t *need, int reject, int jobs)
{
  pid_t pid[64];
  int np = 0;
  for (int j = 0; j < jobs && j < 64; j++) {
    fflush(NULL);
    pid_t p = fork();
    if (p < 0)
      break;
    if (p == 0) {
      for (int r = j; r < s->n_rec; r += jobs) {
        char err[256];
        float *raw = NULL;
        if (need[r] && mm_rgbdrec_sumflow(s, r, reject, &raw, err, sizeof err) == 0)
          free(raw);
      }
      _exit(0);
    }
    pid[np++] = p;
  }
  for (int i = 0; i < np; i++)
    waitpid(pid[i], NULL, 0);
}

int mm_eval_flows_load(const char *dir, int reject, int jobs, mm_eval_flows_t *f, char *err, size_t errlen)
{
  memset(f, 0, sizeof *f);
  mm_rgbdrec_set_t *s = calloc(1, sizeof *s);
  if (!s)
    return MM_ENOMEM;
  int rc = mm_rgbdrec_open(dir, s, err, errlen);
  if (rc) {
    free(s);
    return rc;
  }
  f->set = s;
  f->raw = calloc((size_t)s->n_rec, sizeof *f->raw);
  uint8_t *need = calloc((size_t)s->n_rec, 1);
  if (!f->raw || !need) {
    free(need);
    mm_eval_flows_free(f);
    return MM_ENOMEM;
  }
  for (int i = 0; i < s->n_seg; i++)
    need[s->seg[i].rec] = 1;
  if (jobs > 1)
    fill_caches(s, need, reject, jobs);
  for (int r = 0; r < s->n_rec && !rc; r++)
    if (need[r])
      rc = mm_rgbdrec_sumflow(s, r, reject, &f->raw[r], err, errlen);
  free(need);
  if (!rc && s->n_seg == 0) {
    snprintf(err, errlen, "%s/segments.txt: no labelled segment", dir);
    rc = MM_EEMPTY;
  }
  if (rc)
    mm_eval_flows_free(f);
  return rc;
}

int mm_eval_flows_describe(const mm_eval_flows_t *f, int frames, int pool, mm_eval_set_t *out)
{
  const mm_rgbdrec_set_t *s = f->set;
  if (frames < 1 || frames > MM_DESC_MAX_FRAMES)
    return MM_EINVAL;
  int dim = frames * MM_SUMFLOW_DIM;
  int rc = mm_eval_set_init(out, dim, s->n_seg > 0 ? s->n_seg : 1);
  float *desc = malloc((size_t)dim * sizeof(float));
  if (rc || !desc) {
    free(desc);
    mm_eval_set_free(out);
    return rc ? rc : MM_ENOMEM;
  }
  for (int i = 0; i < s->n_seg && !rc; i++) {
    const mm_rgbdrec_seg_t *g = &s->seg[i];
    const mm_rgbdrec_t *r = &s->rec[g->rec];
    int lab = mm_eval_class(out, g->action);
    if (lab < 0)
      rc = lab;
    if (!rc)
      rc = mm_rgbdrec_descriptor(f->raw[g->rec], r->utime, r->n_frames, g->t0, g->t1, frames, pool, desc);
    if (!rc)
      rc = mm_eval_set_add(out, desc, lab, g->subject);
  }
  free(desc);
  if (rc)
    mm_eval_set_free(out);
  return rc;
}

void mm_eval_flows_free(mm_eval_flows_t *f)
{
  mm_rgbdrec_set_t *s = f->set;
  if (s) {
    for (int r = 0; f->raw && r < s->n_rec; r++)
      free(f->raw[r]);
    mm_rgbdrec_close(s);
    free(s);
  }
  free(f->raw);
  memset(f, 0, sizeof *f);
}
