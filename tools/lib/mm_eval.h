/* mm_eval: evaluation of the 1-NN action classifier the way the thesis did
 * it (section 2.5): leave-one-person-out (train on every subject but one,
 * test on that one, mean of the rounds' accuracies) and a train/test split
 * (train on one set of people, test on another); confusion matrix (rows =
 * true class, columns = predicted) and per-class accuracy (recall).
 *
 * A set holds raw sequence descriptors (allocated at load time; tools only).
 * Per-feature standardisation, when asked (skeleton descriptors), is fitted
 * on each round's training samples only and applied to both sides. */
#ifndef MM_EVAL_H
#define MM_EVAL_H

#include <jansson.h>
#include <stdint.h>
#include "mm_desc.h"
#include "mm_opts.h"
#include "mm_skeleton.h"

#define MM_EVAL_MAX_CLASSES 32
#define MM_EVAL_MAX_SUBJECTS 64

typedef struct {
  int dim, n, cap;
  float *x;            /* n * dim */
  int32_t *label, *subject;
  int n_classes;
  char class_name[MM_EVAL_MAX_CLASSES][MM_NAME_LEN];
} mm_eval_set_t;

typedef struct {
  int frames, frame_dim;  /* for standardisation: dim = frames * frame_dim */
  int standardise;        /* 1 = per-feature z-score from the training side */
  int pca_k;              /* 0 = no PCA */
} mm_eval_opts_t;

typedef struct {
  int n_classes, n_folds, n_test, n_correct;
  int32_t fold_subject[MM_EVAL_MAX_SUBJECTS];
  double fold_acc[MM_EVAL_MAX_SUBJECTS];
  int fold_n[MM_EVAL_MAX_SUBJECTS];
  double mean_acc;     /* mean over folds (thesis); for a split: the accuracy */
  double overall_acc;  /* correct / tested over everything */
  double class_acc[MM_EVAL_MAX_CLASSES];
  int confusion[MM_EVAL_MAX_CLASSES][MM_EVAL_MAX_CLASSES];
} mm_eval_result_t;

int mm_eval_set_init(mm_eval_set_t *s, int dim, int cap);
void mm_eval_set_free(mm_eval_set_t *s);
/* Class index of name, added when new (MM_EFULL past MM_EVAL_MAX_CLASSES). */
int mm_eval_class(mm_eval_set_t *s, const char *name);
int mm_eval_set_add(mm_eval_set_t *s, const float *x, int32_t label, int32_t subject);

int mm_eval_lopo(const mm_eval_set_t *s, const mm_eval_opts_t *o, mm_eval_result_t *r);
/* train and test must share dim and class numbering. */
int mm_eval_split(const mm_eval_set_t *train, const mm_eval_set_t *test, const mm_eval_opts_t *o,
                  mm_eval_result_t *r);
/* Labelled clips of a recording directory (UTKinect joints_sNN_eMM.txt
 * files and their actionLabel.txt): one clip per labelled segment, subject
 * NN. Classes in order of first appearance. Loading allocates. */
typedef struct {
  int32_t subject, label;
  char seq[MM_NAME_LEN];
  int n;
  mm_skeleton_t *frames;
} mm_eval_clip_t;

typedef struct {
  int n, cap;
  mm_eval_clip_t *clip;
  int n_classes;
  char class_name[MM_EVAL_MAX_CLASSES][MM_NAME_LEN];
  int has_orientation;   /* every clip has joint orientations */
  int n_files;
} mm_eval_clips_t;

/* Paths (malloc'd, sorted) of the UTKinect joints_s*.txt files in dir, up
 * to cap; returns the count or MM_EIO. */
int mm_eval_list_utk(const char *dir, char **paths, int cap);
/* labels: NULL = DIR/actionLabel.txt. "FILE:LINE: reason" into err. */
int mm_eval_load_utk(const char *dir, const char *labels, mm_eval_clips_t *c, char *err, size_t errlen);
void mm_eval_clips_free(mm_eval_clips_t *c);
/* Sequence descriptors of every clip into a new set (same class names). */
int mm_eval_describe(const mm_eval_clips_t *c, const mm_desc_cfg_t *cfg, mm_eval_set_t *s);

/* SUMFLOW on an RGB-D recording set (tools/lib/mm_rgbdrec.h, mimic
 * render-rgbd's output): the per-frame SUMFLOW sums of every recording that
 * has labelled segments (computed from the recorded clouds once, then read
 * from the set's cache; jobs > 1 forks that many processes to fill the
 * caches), then one sequence descriptor per labelled segment. reject = 0
 * switches off the flow's outlier rejection (thesis fig. 2.6b). */
typedef struct {
  void *set;             /* mm_rgbdrec_set_t */
  float **raw;           /* per recording: n_frames x MM_SUMFLOW_DIM, or NULL */
} mm_eval_flows_t;

int mm_eval_flows_load(const char *dir, int reject, int jobs, mm_eval_flows_t *f, char *err, size_t errlen);
/* frames F, pool as mm_rgbdrec_descriptor(). Classes in order of first appearance. */
int mm_eval_flows_describe(const mm_eval_flows_t *f, int frames, int pool, mm_eval_set_t *s);
void mm_eval_flows_free(mm_eval_flows_t *f);

/* {"mean_accuracy", "overall_accuracy", "classes", "per_class_accuracy",
 *  "confusion", "folds": [{"subject", "n", "accuracy"}]} */
json_t *mm_eval_json(const mm_eval_result_t *r, const mm_eval_set_t *s);
/* Text confusion matrix to f. */
void mm_eval_print(const mm_eval_result_t *r, const mm_eval_set_t *s, void *file);

#endif
