/* mm_rteval: offline run of the loop's stage chain; see mm_rteval.h. */
#include <stdlib.h>
#include <string.h>
#include "mm_bench.h"
#include "mm_error.h"
#include "mm_rteval.h"
#include "mm_stage_smooth.h"

void mm_rteval_defaults(mm_rteval_opts_t *o)
{
  o->rate_hz = 30.0;
  o->stale_ms = 200;
  o->smooth = true;
  o->csv = NULL;
}

/* Nearest-rank percentile of a sorted array. */
static double pct(const double *v, int n, double p)
{
  if (n <= 0) return NAN;
  int i = (int)(p * (n - 1) + 0.5);
  return v[i < 0 ? 0 : (i >= n ? n - 1 : i)];
}

static void stat_of(double *v, int n, int excluded, mm_dirstat_t *s)
{
  qsort(v, (size_t)n, sizeof *v, mm_bench_cmp_double);
  s->n = n;
  s->excluded = excluded;
  s->median_deg = pct(v, n, 0.5) * 180.0 / M_PI;
  s->p95_deg = pct(v, n, 0.95) * 180.0 / M_PI;
}

static int64_t ctr(const mm_chain_t *ch, const char *stage, const char *name)
{
  int64_t v = mm_chain_counter(ch, stage, name);
  return v < 0 ? 0 : v;
}

/* Group 0: arms (for the Comau only its "arm" bone), 1: legs, -1: none. */
static int group_of(const char *name)
{
  if (strstr(name, "thigh") || strstr(name, "shank")) return 1;
  if (strcmp(name, "arm_from_axis2") == 0) return -1;
  return 0;
}

int mm_rteval_run(mm_chain_t *ch, const mm_robot_t *r, const mm_rec_t *rec,
                  const mm_rteval_opts_t *o, mm_rteval_result_t *res)
{
  mm_rteval_opts_t def;
  if (!o) {
    mm_rteval_defaults(&def);
    o = &def;
  }
  if (!ch || !r || !rec || !res || !(o->rate_hz > 0)) return MM_EINVAL;
  memset(res, 0, sizeof *res);
  res->min_margin = NAN;
  res->files = 1;
  res->frames = rec->n_frames;
  if (rec->n_frames < 1) return MM_OK;

  /* Large state: heap, once. */
  mm_tick_t *t = calloc(1, sizeof *t);
  mm_stage_smooth_t *sm = calloc(1, sizeof *sm);
  mm_bones_t *bones = calloc(1, sizeof *bones);
  mm_kin_state_t *kin = calloc(1, sizeof *kin);
  mm_collide_t *col = calloc(1, sizeof *col);
  mm_balance_t bal;
  double tick_us = 1e6 / o->rate_hz;
  int n_ticks = (int)(rec->frames[rec->n_frames - 1].utime / tick_us) + 2;
  double *errs = calloc((size_t)n_ticks * MM_CHAIN_MAX_BONES + 1, sizeof *errs);
  double *pool = calloc((size_t)n_ticks * MM_CHAIN_MAX_BONES + 1, sizeof *pool);
  int nb[MM_CHAIN_MAX_BONES] = {0}, ex[MM_CHAIN_MAX_BONES] = {0};
  bool *used = calloc((size_t)rec->n_frames, sizeof *used);
  int rc = MM_ENOMEM;
  if (!t || !sm || !bones || !kin || !col || !errs || !pool || !used) goto out;
  rc = mm_bones_init(bones, ch->kind, r);
  if (rc < 0) goto out;
  rc = mm_collide_init(col, r, 0.0);
  if (rc < 0) goto out;
  if (o->smooth) {
    rc = mm_stage_smooth_init(sm, MM_SMOOTH_EQ315);
    if (rc < 0) goto out;
  }
  res->n_bones = bones->n;
  for (int b = 0; b < bones->n; b++) res->bone_name[b] = bones->name[b];

  mm_validator_t val;
  mm_validate_cfg_t vc;
  mm_validate_defaults(&vc);
  mm_validator_init(&val, &vc);
  int64_t smooth_ctr[MM_STAGE_MAX_COUNTERS] = {0};
  mm_skeleton_t raw;            /* newest accepted frame, unsmoothed */
  int raw_idx = -1, next = 0;
  bool have = false, was_fresh = false;
  double prev_q[MM_MAX_DOF];
  bool have_prev = false;
  const mm_comau_ref_t *cref = ch->kind == MM_ROBOT_COMAU ? &ch->comau.ref : NULL;
  double stale_us = o->stale_ms * 1000.0;
  double e[MM_CHAIN_MAX_BONES];
  bool lim[MM_CHAIN_MAX_BONES];

  for (int k = 0; k < n_ticks; k++) {
    double now_us = k * tick_us;
    while (next < rec->n_frames && rec->frames[next].utime <= now_us) {
      if (mm_validate(&val, &rec->frames[next]) == MM_REJ_NONE) {
        raw = rec->frames[next];
        raw_idx = next;
        have = true;
      } else {
        res->frames_rejected++;
      }
      next++;
    }
    t->tick = k;
    t->now_ns = (int64_t)(now_us * 1000.0);
    t->mode = 0;
    t->have_skel = have;
    t->skel_fresh = have && now_us - (double)raw.utime <= stale_us;
    if (was_fresh && !t->skel_fresh) mm_validator_reset(&val);
    was_fresh = t->skel_fresh;
    if (have) t->skel = raw;
    if (o->smooth) mm_stage_smooth_ops.update(sm, t, smooth_ctr);
    res->stage_errors += mm_chain_run(ch, t);
    res->ticks++;
    if (!t->cmd_valid) continue;
    res->ticks_commanded++;
    if (raw_idx >= 0) used[raw_idx] = true;

    /* Independent checks of what would be sent. */
    bool nan = false;
    for (int d = 0; d < r->n_dof; d++) {
      const mm_joint_model_t *j = &r->joints[r->dof_joint[d]];
      double q = t->q[d];
      if (!isfinite(q)) nan = true;
      else if (q < j->lower - 1e-9 || q > j->upper + 1e-9) res->limit_violations++;
      if (have_prev && fabs(q - prev_q[d]) > j->max_velocity * ch->safety.cfg.speed_scale / o->rate_hz + 1e-9)
        res->speed_violations++;
    }
    if (nan) {
      res->nan_outputs++;
      continue;
    }
    for (int d = 0; d < r->n_dof; d++) prev_q[d] = t->q[d];
    have_prev = true;
    if (mm_kin_fk(r, t->q, kin) == 0 && mm_collide_check(col, kin, NULL) > 0) res->collisions_commanded++;
    if (ch->safety.humanoid) {
      if (mm_kin_balance(r, kin, MM_FEET_BOTH, &bal) == 0) {
        if (!(bal.margin >= ch->safety.cfg.margin_min)) res->balance_violations++;
        if (isnan(res->min_margin) || bal.margin < res->min_margin) res->min_margin = bal.margin;
      } else {
        res->balance_violations++;
      }
    }
    if (o->csv) {
      fprintf(o->csv, "%d,%.6f,%d", k, now_us * 1e-6, raw_idx);
      for (int d = 0; d < r->n_dof; d++) fprintf(o->csv, ",%.6f", t->q[d]);
      fprintf(o->csv, ",%.6f\n", t->margin_valid ? t->margin : NAN);
    }
    if (!t->skel_fresh) continue;
    mm_bones_error(bones, r, &t->skel, t->q, cref, e, lim);
    for (int b = 0; b < bones->n; b++) {
      if (lim[b] || !isfinite(e[b])) {
        ex[b]++;
        continue;
      }
      errs[(size_t)b * n_ticks + nb[b]++] = e[b];
      int g = group_of(bones->name[b]);
      if (g >= 0) {
        int bin = (int)(e[b] * 180.0 / M_PI * 10.0);
        res->hist[g][bin < 0 ? 0 : (bin >= MM_RTEVAL_BINS ? MM_RTEVAL_BINS - 1 : bin)]++;
      }
    }
  }
  for (int i = 0; i < rec->n_frames; i++) res->frames_used += used[i];
  res->clamps = ctr(ch, "clamp", "clamps");
  res->speed_limits = ctr(ch, "speed", "limited");
  res->collisions_prevented = ctr(ch, "collide", "prevented");
  res->balance_corrections = ctr(ch, "balance", "corrections");
  /* Per bone, then pooled over arms and legs. */
  for (int grp = 0; grp < 2; grp++) {
    int n = 0, x = 0;
    for (int b = 0; b < bones->n; b++) {
      if (group_of(bones->name[b]) != grp) continue;
      for (int i = 0; i < nb[b]; i++) pool[n++] = errs[(size_t)b * n_ticks + i];
      x += ex[b];
    }
    stat_of(pool, n, x, grp ? &res->legs : &res->arms);
  }
  for (int b = 0; b < bones->n; b++) stat_of(errs + (size_t)b * n_ticks, nb[b], ex[b], &res->bone[b]);
  rc = MM_OK;
out:
  free(t);
  free(sm);
  free(bones);
  free(kin);
  free(col);
  free(errs);
  free(pool);
  free(used);
  return rc;
}

static double hist_pct(const uint32_t *h, int64_t n, double p)
{
  if (n <= 0) return NAN;
  int64_t want = (int64_t)(p * (double)(n - 1) + 0.5), seen = 0;
  for (int i = 0; i < MM_RTEVAL_BINS; i++) {
    seen += h[i];
    if (seen > want) return (i + 0.5) * 0.1;
  }
  return 180.0;
}

static void merge_stat(mm_dirstat_t *d, const mm_dirstat_t *s, const uint32_t *h)
{
  d->n += s->n;
  d->excluded += s->excluded;
  d->median_deg = hist_pct(h, d->n, 0.5);
  d->p95_deg = hist_pct(h, d->n, 0.95);
}

void mm_rteval_merge(mm_rteval_result_t *d, const mm_rteval_result_t *s)
{
  d->files += s->files;
  d->frames += s->frames;
  d->frames_used += s->frames_used;
  d->frames_rejected += s->frames_rejected;
  d->ticks += s->ticks;
  d->ticks_commanded += s->ticks_commanded;
  d->nan_outputs += s->nan_outputs;
  d->limit_violations += s->limit_violations;
  d->speed_violations += s->speed_violations;
  d->collisions_commanded += s->collisions_commanded;
  d->balance_violations += s->balance_violations;
  d->clamps += s->clamps;
  d->speed_limits += s->speed_limits;
  d->collisions_prevented += s->collisions_prevented;
  d->balance_corrections += s->balance_corrections;
  d->stage_errors += s->stage_errors;
  if (isfinite(s->min_margin) && (!isfinite(d->min_margin) || s->min_margin < d->min_margin))
    d->min_margin = s->min_margin;
  for (int g = 0; g < 2; g++)
    for (int i = 0; i < MM_RTEVAL_BINS; i++) d->hist[g][i] += s->hist[g][i];
  merge_stat(&d->arms, &s->arms, d->hist[0]);
  merge_stat(&d->legs, &s->legs, d->hist[1]);
  d->n_bones = 0;
}

static void jnum(FILE *f, double v)
{
  if (isfinite(v)) fprintf(f, "%.4f", v);
  else fprintf(f, "null");
}

static void jstat(FILE *f, const char *name, const mm_dirstat_t *s)
{
  int all = s->n + s->excluded;
  fprintf(f, "\"%s\":{\"n\":%d,\"excluded\":%d,\"excluded_share\":", name, s->n, s->excluded);
  jnum(f, all ? (double)s->excluded / all : NAN);
  fprintf(f, ",\"median_deg\":");
  jnum(f, s->median_deg);
  fprintf(f, ",\"p95_deg\":");
  jnum(f, s->p95_deg);
  fprintf(f, "}");
}

void mm_rteval_json(FILE *f, const mm_rteval_result_t *r)
{
  fprintf(f, "\"files\":%d,", r->files);
  fprintf(f,
          "\"frames\":%d,\"frames_used\":%d,\"frames_rejected\":%d,\"ticks\":%d,"
          "\"ticks_commanded\":%d,\"nan_outputs\":%lld,\"limit_violations\":%lld,"
          "\"speed_violations\":%lld,\"collisions_commanded\":%lld,\"balance_violations\":%lld,"
          "\"clamps\":%lld,\"speed_limits\":%lld,\"collisions_prevented\":%lld,"
          "\"balance_corrections\":%lld,\"stage_errors\":%lld,\"min_margin_m\":",
          r->frames, r->frames_used, r->frames_rejected, r->ticks, r->ticks_commanded,
          (long long)r->nan_outputs, (long long)r->limit_violations, (long long)r->speed_violations,
          (long long)r->collisions_commanded, (long long)r->balance_violations, (long long)r->clamps,
          (long long)r->speed_limits, (long long)r->collisions_prevented,
          (long long)r->balance_corrections, (long long)r->stage_errors);
  jnum(f, r->min_margin);
  fprintf(f, ",\"direction\":{");
  jstat(f, "arms", &r->arms);
  if (r->legs.n + r->legs.excluded > 0) {
    fprintf(f, ",");
    jstat(f, "legs", &r->legs);
  }
  for (int b = 0; b < r->n_bones; b++) {
    fprintf(f, ",");
    jstat(f, r->bone_name[b], &r->bone[b]);
  }
  fprintf(f, "}");
}
