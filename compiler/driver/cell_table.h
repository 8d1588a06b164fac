// A structure-of-arrays cell table that owns its storage and hands out the
// kernel ABI's views. Used by `sdsc bench`, the JIT/interpreter equivalence
// tests, and anything else that runs a kernel outside the simulation.
#pragma once
#include <cstdint>
#include <vector>

#include "abi/sds_kernel.h"
#include "ir/ir.h"

namespace sds {

struct CellTable {
  int64_t n = 0;
  std::vector<double> x, y, z, radius, mass, volume, age;
  std::vector<int32_t> generation, tissue;
  std::vector<uint8_t> on_boundary;
  std::vector<uint64_t> id;
  std::vector<std::vector<double>> protein, state, gene_prev;
  std::vector<int32_t> nbr_begin, nbr_index;
  std::vector<double> params;

  SdsCells view();  // pointers stay valid while the table is not resized

 private:
  std::vector<const double*> protein_ptr_, state_ptr_, gene_ptr_;
};

// Output arrays for n cells of a kernel's shape.
struct OutputTable {
  OutputTable(const ir::Kernel& k, int64_t n);
  std::vector<std::vector<double>> gene_activity, protein_rate, field, state_value, protein_value;
  std::vector<std::vector<uint8_t>> state_set, protein_set;
  std::vector<double> growth, move_x, move_y, move_z, divide_x, divide_y, divide_z;
  std::vector<uint8_t> die, divide;
  std::vector<int32_t> become;

  SdsOutputs view();
  // Every output value of cell i, in a fixed order (for comparisons).
  std::vector<double> values(int64_t i) const;

 private:
  std::vector<double*> ga_, pr_, fi_, sv_, pv_;
  std::vector<uint8_t*> ss_, ps_;
};

// n cells on a jittered lattice (triangular in 2D, face-centred cubic-like in
// 3D) with lattice neighbours, random proteins in [0, 1], states, last-step
// activities (mostly 0/1), tissues, radii and boundary flags, from `seed`.
CellTable synthetic_cells(const ir::Kernel& k, int64_t n, uint64_t seed);

}  // namespace sds
