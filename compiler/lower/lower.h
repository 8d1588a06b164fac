// Lowering: the checked model to the kernel IR of one step of one cell
// (spec §5 steps 1-4, the per-cell part). Vectors become three scalars here.
#pragma once
#include <string>

#include "ir/ir.h"
#include "model/model.h"

namespace sds {

ir::Kernel lower(const model::Model& m, const std::string& name);

}  // namespace sds
