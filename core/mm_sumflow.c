#include "mm_sumflow.h"
#include <math.h>
#include "mm_error.h"

int mm_sumflow_grid(const mm_cloud_t *c, int up_axis, float scale, mm_sumflow_grid_t *g)
{
  if (!c || !g || up_axis < 0 || up_axis > 2 || !(scale > 0.0f) || c->n <= 0 || !c->pts)
    return MM_EINVAL;
  float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
  int any = 0;
  for (int i = 0; i < c->n; i++) {
    const float p[3] = {c->pts[i].x, c->pts[i].y, c->pts[i].z};
    if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
      continue;
    any = 1;
    for (int d = 0; d < 3; d++) {
      mn[d] = fminf(mn[d], p[d]);
      mx[d] = fmaxf(mx[d], p[d]);
    }
  }
  if (!any)
    return MM_EINVAL;
  float h = mx[up_axis] - mn[up_axis];
  if (!(h > 0.0f))
    return MM_EINVAL;
  for (int d = 0; d < 3; d++) {
    g->centre[d] = 0.5f * (mn[d] + mx[d]);
    g->size[d] = scale * h;
  }
  return 0;
}

int mm_sumflow_cell(const mm_sumflow_grid_t *g, const float p[3])
{
  int ix[3];
  for (int d = 0; d < 3; d++) {
    float u = (p[d] - g->centre[d]) / g->size[d] + 0.5f; /* 0..1 inside the box */
    int i = (int)floorf(u * MM_SUMFLOW_CELLS);
    if (!(u == u) || i < 0) /* NaN or below: first cell */
      i = 0;
    if (i >= MM_SUMFLOW_CELLS)
      i = MM_SUMFLOW_CELLS - 1;
    ix[d] = i;
  }
  return ix[0] + MM_SUMFLOW_CELLS * (ix[1] + MM_SUMFLOW_CELLS * ix[2]);
}

int mm_sumflow(const mm_flow_vec_t *v, int n, const mm_sumflow_grid_t *g, float out[MM_SUMFLOW_DIM])
{
  if (!out)
    return MM_EINVAL;
  for (int i = 0; i < MM_SUMFLOW_DIM; i++)
    out[i] = 0.0f;
  int rc = mm_sumflow_accumulate(v, n, g, out);
  if (!rc)
    mm_sumflow_normalise(out);
  return rc;
}

int mm_sumflow_accumulate(const mm_flow_vec_t *v, int n, const mm_sumflow_grid_t *g, float acc[MM_SUMFLOW_DIM])
{
  if ((!v && n > 0) || n < 0 || !g || !acc)
    return MM_EINVAL;
  for (int d = 0; d < 3; d++)
    if (!(g->size[d] > 0.0f))
      return MM_EINVAL;
  for (int i = 0; i < n; i++) {
    int c = mm_sumflow_cell(g, v[i].p);
    for (int d = 0; d < 3; d++)
      acc[3 * c + d] += v[i].v[d];
  }
  return 0;
}

void mm_sumflow_normalise(float v[MM_SUMFLOW_DIM])
{
  double ss = 0.0;
  for (int i = 0; i < MM_SUMFLOW_DIM; i++)
    ss += (double)v[i] * v[i];
  double inv = ss > 0.0 ? 1.0 / sqrt(ss) : 0.0;
  for (int i = 0; i < MM_SUMFLOW_DIM; i++)
    v[i] = (float)(v[i] * inv);
}
