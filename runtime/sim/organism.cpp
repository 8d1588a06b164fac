#include "sim/organism.h"

#include <cmath>

namespace sds {

void Organism::resize(size_t proteins, size_t states, size_t genes) {
  size_t n = complex.cell_slots();
  velocity.resize(n * static_cast<size_t>(complex.dim()), 0.0);
  mass.resize(n, 0.0);
  age.resize(n, 0.0);
  generation.resize(n, 0);
  tissue.resize(n, 0);
  protein.resize(proteins);
  state.resize(states);
  gene.resize(genes);
  for (auto* arrays : {&protein, &state, &gene})
    for (auto& a : *arrays) a.resize(n, 0.0);
}

void Organism::inherit(CellIndex from, CellIndex to) {
  resize();
  size_t d = static_cast<size_t>(complex.dim());
  for (size_t k = 0; k < d; ++k) velocity[to * d + k] = velocity[from * d + k];
  tissue[to] = tissue[from];
  generation[to] = generation[from];
  age[to] = age[from];
  mass[to] = mass[from];
  for (auto* arrays : {&protein, &state, &gene})
    for (auto& a : *arrays) a[to] = a[from];
}

double cell_mass(int dim, double r) {
  return dim == 2 ? M_PI * r * r : 4.0 / 3.0 * M_PI * r * r * r;
}

}  // namespace sds
