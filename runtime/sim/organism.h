// The organism: the complex plus every per-cell array the genome needs
// (structure of arrays indexed by cell slot, resized with the complex).
#pragma once
#include <cstdint>
#include <vector>

#include "complex/complex.h"

namespace sds {

struct Organism {
  explicit Organism(Complex k) : complex(std::move(k)) {}

  Complex complex;
  // Per cell slot (dead slots hold stale values).
  std::vector<double> velocity;  // dim per cell; between steps half a kick short (physics::Physics::close())
  std::vector<double> mass, age;
  std::vector<int32_t> generation, tissue;
  std::vector<std::vector<double>> protein, state, gene;  // [k][slot]

  // Sizes every array to the complex's cell slots (new slots zeroed).
  void resize(size_t proteins, size_t states, size_t genes);
  void resize() { resize(protein.size(), state.size(), gene.size()); }
  // Copies everything a daughter inherits from `from` to `to`.
  void inherit(CellIndex from, CellIndex to);
};

// Mass of a cell of radius r (density 1): the disk's area in 2D, the ball's volume in 3D.
double cell_mass(int dim, double r);

}  // namespace sds
