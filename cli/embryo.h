// The initial organism of a genome: the embryo's shape meshed with cells, then
// its `tissue`/`set ... where` rules applied in file order. Bridges the
// checked model (compiler side) and the organism (runtime side).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "model/model.h"
#include "sim/organism.h"

namespace sds {

// Builds the embryo with the given parameter values; nullopt with *error set
// when the shape cannot be built.
std::optional<Organism> make_embryo(const model::Model& m, const std::vector<double>& params, std::string* error);
// The same with another shape (the genome's, resolved by resolve_shape() for a run) and the
// run's seed (`--seed`; the first overload uses world.seed), which `random()` in the embryo's
// `set`/`tissue` rules draws from.
std::optional<Organism> make_embryo(const model::Model& m, const model::Shape& shape, const std::vector<double>& params,
                                    std::uint64_t seed, std::string* error);
// The shape's sizes and cell count evaluated with the run's params (`--set`): the checked
// model folded them with the params' defaults. False with *error when a value is out of range.
bool resolve_shape(model::Shape& shape, const std::vector<double>& params, std::string* error);

// Evaluates a field at a point and time (fields read x, y, z, time, params, fields).
double eval_field(const model::Model& m, size_t field, const double pos[3], double time,
                  const std::vector<double>& params);

}  // namespace sds
