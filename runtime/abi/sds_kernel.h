/* The kernel ABI: the one header the compiler (JIT code, interpreter) and the
 * runtime share. A kernel evaluates the genome for cells [begin, end) of a
 * structure-of-arrays cell table; disjoint ranges may run on different threads. */
#ifndef SDS_KERNEL_H
#define SDS_KERNEL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SDS_KERNEL_ABI_VERSION 1

/* Read-only inputs: the state at the start of the step. Every per-cell array
 * has one entry per cell slot; per-protein/state/gene arrays are [k][cell]. */
typedef struct SdsCells {
  const double* x;
  const double* y;
  const double* z;             /* all zero in 2D (kernels of 2D genomes never read it) */
  const double* radius;
  const double* mass;
  const double* volume;        /* measure of the cell's dual region */
  const double* age;
  const int32_t* generation;
  const int32_t* tissue;       /* index into the genome's tissues */
  const uint8_t* on_boundary;  /* 1 on the boundary of the complex */
  const uint64_t* id;          /* stable cell id: keys random() */
  const double* const* protein;    /* [protein][cell], in [0, 1] */
  const double* const* state;      /* [state][cell] */
  const double* const* gene_prev;  /* [gene][cell]: last step's activity */
  /* Neighbours in compressed-row form: the neighbours of cell i are
   * nbr_index[nbr_begin[i] .. nbr_begin[i + 1]). */
  const int32_t* nbr_begin;
  const int32_t* nbr_index;
} SdsCells;

typedef struct SdsGlobals {
  const double* params;  /* every param's value, in declaration order */
  double time;
  double dt;
  uint64_t seed;
  uint64_t step;
} SdsGlobals;

/* Outputs: what every cell asks for this step. The kernel writes every output
 * entry of every cell in [begin, end) (no need to clear them first). */
typedef struct SdsOutputs {
  double* const* gene_activity;  /* [gene][cell]: this step's activity in [0, 1] */
  double* const* protein_rate;   /* [protein][cell]: sum of a*produce - a*consume */
  double* const* field;          /* [field][cell]: the field's value at the cell */
  double* growth;                /* dr/dt: sum of a*grow */
  double* move_x;                /* active force: sum of a*speed*unit(direction) */
  double* move_y;
  double* move_z;
  uint8_t* die;                  /* 1: the cell asks to die */
  uint8_t* divide;               /* 1: the cell asks to divide */
  double* divide_x;              /* the division direction; (0,0,0): least resistance */
  double* divide_y;
  double* divide_z;
  int32_t* become;               /* tissue to become, or -1 */
  double* const* state_value;    /* [state][cell]: value written by `set` ... */
  uint8_t* const* state_set;     /* ... where this is 1 */
  double* const* protein_value;  /* [protein][cell]: value written by `set` ... */
  uint8_t* const* protein_set;   /* ... where this is 1 */
} SdsOutputs;

typedef void (*SdsKernelFn)(const SdsCells* cells, const SdsGlobals* globals, const SdsOutputs* out,
                            int64_t begin, int64_t end);

/* The name the JIT gives every genome's kernel. */
#define SDS_KERNEL_SYMBOL "sds_kernel"

/* random(): a counter-based generator, uniform in [0, 1), a pure function of
 * (seed, cell id, step, call site), so every engine and thread count agrees.
 * SplitMix64's finaliser over the four keys. */
static inline uint64_t sds_mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

static inline double sds_random(uint64_t seed, uint64_t cell, uint64_t step, uint64_t site) {
  uint64_t h = sds_mix64(seed ^ 0x9e3779b97f4a7c15ULL);
  h = sds_mix64(h ^ (cell * 0xd1b54a32d192ed03ULL));
  h = sds_mix64(h ^ (step * 0xaef17502108ef2d9ULL));
  h = sds_mix64(h ^ (site * 0xf58476d1ce4e5b9bULL));
  return (double)(h >> 11) * (1.0 / 9007199254740992.0);
}

#ifdef __cplusplus
}
#endif

#endif /* SDS_KERNEL_H */
