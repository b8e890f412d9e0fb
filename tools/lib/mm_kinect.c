/* Temporally stable Kinect depth model (contract and reasons in mm_kinect.h). */
#include "mm_kinect.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include "mm_error.h"

#define GAUSS_N 4096

void mm_kinect_defaults(mm_kinect_cfg_t *c)
{
  c->min_range = 0.5;
  c->max_range = 8.0;
  c->baseline_fx = 0.075 * 580.0;
  c->disparity_step = 1.0 / 8.0;
  c->disparity_sigma = 0.05;
  c->edge_jump = 0.05;
  c->edge_flicker = 0.3;
  c->color_sigma = 3.0;
  c->seed = 1;
}

/* xorshift64* (same generator family as mm_rgbd's). */
static uint64_t xrand(uint64_t *s)
{
  uint64_t x = *s;
  x ^= x >> 12;
  x ^= x << 25;
  x ^= x >> 27;
  *s = x;
  return x * 2685821657736338717ULL;
}

static double unit(uint64_t *s) { return ((double)(xrand(s) >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

/* One standard normal sample (Box-Muller; init only). */
static double gauss(uint64_t *s)
{
  return sqrt(-2.0 * log(unit(s))) * cos(2.0 * M_PI * unit(s));
}

int mm_kinect_init(mm_kinect_t *k, const mm_kinect_cfg_t *cfg, int w, int h)
{
  if (!k || !cfg || w <= 0 || h <= 0 || !(cfg->disparity_step > 0) || !(cfg->baseline_fx > 0))
    return MM_EINVAL;
  memset(k, 0, sizeof *k);
  k->cfg = *cfg;
  k->w = w;
  k->h = h;
  size_t n = (size_t)w * (size_t)h;
  k->fixed = malloc(n * sizeof(float));
  k->clean = malloc(n * sizeof(float));
  k->edge = malloc(n);
  k->gauss = malloc(GAUSS_N * sizeof(float));
  if (!k->fixed || !k->clean || !k->edge || !k->gauss) {
    mm_kinect_free(k);
    return MM_ENOMEM;
  }
  uint64_t s = (cfg->seed ? cfg->seed : 1) * 0x9E3779B97F4A7C15ULL;
  for (size_t i = 0; i < n; i++)
    k->fixed[i] = (float)(cfg->disparity_sigma * gauss(&s));
  /* colour noise table: per-frame draws index it (no libm per pixel) */
  uint64_t g = 0x2545F4914F6CDD1DULL;
  for (int i = 0; i < GAUSS_N; i++)
    k->gauss[i] = (float)gauss(&g);
  k->rng = s ^ 0xD1B54A32D192ED03ULL;
  return 0;
}

void mm_kinect_free(mm_kinect_t *k)
{
  if (!k)
    return;
  free(k->fixed);
  free(k->clean);
  free(k->edge);
  free(k->gauss);
  k->fixed = k->clean = k->gauss = NULL;
  k->edge = NULL;
}

void mm_kinect_apply(mm_kinect_t *k, float *depth, uint8_t *rgb)
{
  const mm_kinect_cfg_t *c = &k->cfg;
  const int w = k->w, h = k->h;
  const size_t n = (size_t)w * (size_t)h;
  memcpy(k->clean, depth, n * sizeof(float));
  const float *z0 = k->clean;
  const float jump = (float)c->edge_jump;
  /* edges: a pixel whose 4-neighbour jumps or has no depth */
  for (int v = 0; v < h; v++)
    for (int u = 0; u < w; u++) {
      size_t i = (size_t)v * w + u;
      float z = z0[i];
      bool e = false;
      if (z > 0) {
        if (u > 0) e |= z0[i - 1] <= 0 || fabsf(z0[i - 1] - z) > jump;
        if (u + 1 < w) e |= z0[i + 1] <= 0 || fabsf(z0[i + 1] - z) > jump;
        if (v > 0) e |= z0[i - w] <= 0 || fabsf(z0[i - w] - z) > jump;
        if (v + 1 < h) e |= z0[i + w] <= 0 || fabsf(z0[i + w] - z) > jump;
      }
      k->edge[i] = e ? 1 : 0;
    }
  /* the ring next to an edge */
  for (int v = 0; v < h; v++)
    for (int u = 0; u < w; u++) {
      size_t i = (size_t)v * w + u;
      if (k->edge[i] || z0[i] <= 0)
        continue;
      bool r = (u > 0 && k->edge[i - 1] == 1) || (u + 1 < w && k->edge[i + 1] == 1) ||
               (v > 0 && k->edge[i - w] == 1) || (v + 1 < h && k->edge[i + w] == 1);
      k->edge[i] = r ? 2 : 0;
    }
  const double bf = c->baseline_fx, step = c->disparity_step, inv_step = 1.0 / step;
  const uint64_t flick = (uint64_t)(c->edge_flicker * 65536.0);
  const float csig = (float)c->color_sigma;
  for (size_t i = 0; i < n; i++) {
    float z = z0[i], out = 0.0f;
    uint64_t r = xrand(&k->rng);
    if (!(z > 0)) { /* no surface: nothing to quantise, and no cloud point to colour */
      depth[i] = 0.0f;
      continue;
    }
    if (z >= c->min_range && z <= c->max_range && k->edge[i] != 1 &&
        !(k->edge[i] == 2 && (r & 0xFFFFu) < flick)) {
      /* fixed-pattern error, then the deterministic quantiser */
      double d = bf / z + k->fixed[i];
      double dq = (double)lrint(d * inv_step) * step;
      if (dq > 0)
        out = (float)(bf / dq);
    }
    depth[i] = out;
    if (rgb && csig > 0) {
      uint8_t *px = rgb + 3 * i;
      for (int j = 0; j < 3; j++) {
        int x = px[j] + (int)lrintf(csig * k->gauss[(r >> (16 + 12 * j)) & (GAUSS_N - 1)]);
        px[j] = (uint8_t)(x < 0 ? 0 : x > 255 ? 255 : x);
      }
    }
  }
}
