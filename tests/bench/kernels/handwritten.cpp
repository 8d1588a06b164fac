#include "handwritten.h"

#include <cmath>

namespace {

inline double clamp01(double v) {
  double m = v < 0 ? 0 : v;  // max(v, 0) as the IR defines it: v < 0 ? 0 : v
  return 1 < m ? 1 : m;      // min(m, 1): 1 < m ? 1 : m
}

// ((P_j - P_i) / |x_j - x_i|) * (x_j - x_i) summed over neighbours.
template <bool Three>
inline void grad(const double* __restrict P, const double* __restrict x, const double* __restrict y,
                 const double* __restrict z, const int32_t* __restrict nb, const int32_t* __restrict ni, int64_t i,
                 double& gx, double& gy, double& gz) {
  gx = gy = gz = 0;
  for (int32_t k = nb[i]; k < nb[i + 1]; ++k) {
    int32_t j = ni[k];
    double dx = x[j] - x[i], dy = y[j] - y[i], dz = Three ? z[j] - z[i] : 0.0;
    double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(len > 0)) continue;
    double w = (P[j] - P[i]) / len;
    gx += w * dx;
    gy += w * dy;
    if (Three) gz += w * dz;
  }
}

}  // namespace

extern "C" void sds_hand_spec_example(const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t begin,
                                      int64_t end) {
  const double* __restrict B = c->protein[0];
  const double* __restrict H = c->protein[1];
  const double* __restrict Death = c->protein[3];
  const double* __restrict F8 = c->protein[4];
  const double* __restrict F10 = c->protein[5];
  const double* __restrict timer = c->state[0];
  const double* __restrict kr_prev = c->gene_prev[1];
  const double* __restrict radius = c->radius;
  const double* __restrict x = c->x;
  const double* __restrict y = c->y;
  const int32_t* __restrict tissue = c->tissue;
  const uint8_t* __restrict onb = c->on_boundary;
  const int32_t* __restrict nb = c->nbr_begin;
  const int32_t* __restrict ni = c->nbr_index;
  double* __restrict act[9];
  for (int k = 0; k < 9; ++k) act[k] = o->gene_activity[k];
  double* __restrict rate[7];
  double* __restrict pval[7];
  uint8_t* __restrict pset[7];
  for (int k = 0; k < 7; ++k) {
    rate[k] = o->protein_rate[k];
    pval[k] = o->protein_value[k];
    pset[k] = o->protein_set[k];
  }
  double* __restrict light = o->field[0];
  double* __restrict growth = o->growth;
  double* __restrict mx = o->move_x;
  double* __restrict my = o->move_y;
  double* __restrict mz = o->move_z;
  uint8_t* __restrict die = o->die;
  uint8_t* __restrict divide = o->divide;
  double* __restrict dx = o->divide_x;
  double* __restrict dy = o->divide_y;
  double* __restrict dz = o->divide_z;
  int32_t* __restrict become = o->become;
  double* __restrict tval = o->state_value[0];
  uint8_t* __restrict tset = o->state_set[0];
  const double dt = g->dt;
  for (int64_t i = begin; i < end; ++i) {
    bool hb = B[i] > 0.3;
    bool kr = H[i] >= 0.2 && H[i] <= 0.5;
    double grn = clamp01(1 / (1 + std::exp(-(4 * B[i] - 2 * H[i]))));
    bool kr_on = kr_prev[i] >= 0.5;
    bool mit = kr_on && radius[i] > 1.2;
    bool apo = Death[i] > 0.8;
    bool chem = tissue[i] == 1;
    bool aer = onb[i] != 0 && F10[i] > 0.4;
    bool band = H[i] >= 0.3 && H[i] <= 0.5;
    act[0][i] = hb; act[1][i] = kr; act[2][i] = grn; act[3][i] = mit; act[4][i] = kr_on;
    act[5][i] = apo; act[6][i] = chem; act[7][i] = aer; act[8][i] = band;
    rate[0][i] = 0;
    rate[1][i] = (hb ? 0.1 : 0.0) + (grn > 0 ? grn * 0.3 : 0.0);
    rate[2][i] = kr ? 0.2 : 0.0;
    rate[3][i] = rate[4][i] = rate[5][i] = 0;
    rate[6][i] = band ? 0.2 : 0.0;
    double l = y[i] / 10;
    light[i] = clamp01(l);
    growth[i] = kr_on ? 0.02 : 0.0;
    double bx = 0, by = 0, bz = 0, fx = 0, fy = 0, fz = 0;
    if (mit) grad<false>(B, x, y, nullptr, nb, ni, i, bx, by, bz);
    if (chem) grad<false>(F8, x, y, nullptr, nb, ni, i, fx, fy, fz);
    double flen = std::sqrt(fx * fx + fy * fy);
    bool moving = chem && flen > 0;
    double k = 0.1 / flen;
    mx[i] = moving ? k * fx : 0.0;
    my[i] = moving ? k * fy : 0.0;
    mz[i] = 0;
    die[i] = apo;
    divide[i] = mit;
    dx[i] = mit ? bx : 0.0;
    dy[i] = mit ? by : 0.0;
    dz[i] = 0;
    become[i] = aer ? 0 : -1;
    tval[i] = aer ? timer[i] + dt : 0.0;
    tset[i] = aer;
    for (int p = 0; p < 7; ++p) {
      pval[p][i] = 0;
      pset[p][i] = 0;
    }
  }
}

extern "C" void sds_hand_limb(const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t begin,
                              int64_t end) {
  const double* __restrict F8 = c->protein[0];
  const double* __restrict F10 = c->protein[1];
  const double* __restrict pz_prev = c->gene_prev[1];
  const double* __restrict radius = c->radius;
  const double* __restrict x = c->x;
  const double* __restrict y = c->y;
  const double* __restrict z = c->z;
  const int32_t* __restrict tissue = c->tissue;
  const int32_t* __restrict nb = c->nbr_begin;
  const int32_t* __restrict ni = c->nbr_index;
  const double pz_level = g->params[1], growth_rate = g->params[2], time = g->time;
  double* __restrict act[4];
  for (int k = 0; k < 4; ++k) act[k] = o->gene_activity[k];
  for (int64_t i = begin; i < end; ++i) {
    bool is_aer = tissue[i] == 2;
    bool ridge = (is_aer && F10[i] > 0.05) || (is_aer && time < 5);
    bool pz = tissue[i] == 0 && F8[i] > pz_level;
    bool prolif = pz_prev[i] >= 0.5 && radius[i] > 0.6;
    double mxn = -HUGE_VAL;
    for (int32_t k = nb[i]; k < nb[i + 1]; ++k) {
      double v = F10[ni[k]];
      mxn = mxn < v ? v : mxn;
    }
    if (nb[i] == nb[i + 1]) mxn = F10[i];
    bool spread = tissue[i] == 1 && mxn > 0.3 && x[i] > 0;
    act[0][i] = ridge; act[1][i] = pz; act[2][i] = prolif; act[3][i] = spread;
    o->protein_rate[0][i] = ridge ? 0.5 : 0.0;
    o->protein_rate[1][i] = pz ? 0.3 : 0.0;
    o->growth[i] = pz ? growth_rate : 0.0;
    double gx = 0, gy = 0, gz = 0;
    if (prolif) grad<true>(F8, x, y, z, nb, ni, i, gx, gy, gz);
    o->move_x[i] = o->move_y[i] = o->move_z[i] = 0;
    o->die[i] = 0;
    o->divide[i] = prolif;
    o->divide_x[i] = prolif ? gx : 0.0;
    o->divide_y[i] = prolif ? gy : 0.0;
    o->divide_z[i] = prolif ? gz : 0.0;
    o->become[i] = spread ? 2 : -1;
    for (int p = 0; p < 2; ++p) {
      o->protein_value[p][i] = 0;
      o->protein_set[p][i] = 0;
    }
  }
}
