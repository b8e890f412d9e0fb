/* mm_sumflow: the SUMFLOW frame descriptor (thesis section 2.4.1, eq. 2.3).
 * A 4x4x4 grid is centred on the person cloud and scaled to the person's
 * height; each flow vector is added to the cell holding its point; the 64
 * sums (x, y, z each) are concatenated and L2-normalised: 192 values.
 *
 * Choices where the thesis is silent (docs/recognition.md):
 * - height = extent of the cloud along the up axis; the grid is a box of
 *   side `scale` * height on every axis (default 1.0: arm span ~ height),
 *   centred at the centre of the cloud's bounding box;
 * - points outside the box are clamped into the border cells (a hand that
 *   reaches out still counts); cell index = ix + 4 * (iy + 4 * iz);
 * - all sums zero (no motion) -> the zero descriptor (nothing to normalise).
 * Pure functions, no allocation. */
#ifndef MM_SUMFLOW_H
#define MM_SUMFLOW_H

#include "mm_flow.h"
#include "mm_voxel.h"

#define MM_SUMFLOW_CELLS 4
#define MM_SUMFLOW_DIM (3 * MM_SUMFLOW_CELLS * MM_SUMFLOW_CELLS * MM_SUMFLOW_CELLS)

typedef struct {
  float centre[3];
  float size[3];     /* box side per axis, m */
} mm_sumflow_grid_t;

/* Grid from a person cloud: up_axis 0/1/2 (1 = y for both the skeleton frame
 * and the Kinect optical frame), scale = box side / height. MM_EINVAL for an
 * empty cloud or a flat one (height 0). */
int mm_sumflow_grid(const mm_cloud_t *c, int up_axis, float scale, mm_sumflow_grid_t *g);
/* The descriptor of n flow vectors. Returns 0 or MM_EINVAL. */
int mm_sumflow(const mm_flow_vec_t *v, int n, const mm_sumflow_grid_t *g, float out[MM_SUMFLOW_DIM]);
/* The cell sums before normalisation, added into acc (so that the sums of
 * several frames can be pooled); mm_sumflow() = zero, accumulate, normalise.
 * Returns 0 or MM_EINVAL. */
int mm_sumflow_accumulate(const mm_flow_vec_t *v, int n, const mm_sumflow_grid_t *g, float acc[MM_SUMFLOW_DIM]);
/* L2-normalise in place; all zeros stay zeros. */
void mm_sumflow_normalise(float v[MM_SUMFLOW_DIM]);
/* Cell index (0..63) of point p. */
int mm_sumflow_cell(const mm_sumflow_grid_t *g, const float p[3]);

#endif
