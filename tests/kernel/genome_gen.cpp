#include "genome_gen.h"

#include <cstdio>
#include <sstream>

namespace sds::test {

std::string GenomeGenerator::literal() {
  static const char* lits[] = {"0", "1", "0.5", "2", "0.25", "3", "1e-3", "2.5E+0", ".75", "10"};
  return lits[pick(10)];
}

std::string GenomeGenerator::num(int depth) {
  int choice = depth <= 0 ? pick(4) : pick(24);
  auto P = [&] { return "P" + std::to_string(pick(proteins_)); };
  if (in_field_) {
    // Fields: positions, time, params, earlier fields and pure arithmetic.
    switch (depth <= 0 ? pick(3) : pick(9)) {
      case 0: return literal();
      case 1: { static const char* v[] = {"x", "y", "z", "time", "dt"}; return v[pick(dims_ == 3 ? 5 : 4)]; }
      case 2: return params_ && chance(0.5) ? "p" + std::to_string(pick(params_))
                     : field_limit_ ? "F" + std::to_string(pick(field_limit_)) : literal();
      case 3: return "(" + num(depth - 1) + " + " + num(depth - 1) + ")";
      case 4: return "(" + num(depth - 1) + " * " + num(depth - 1) + ")";
      case 5: return "clamp(" + num(depth - 1) + ", 0, 1)";
      case 6: return "sin(" + num(depth - 1) + ")";
      case 7: return "position." + std::string(pick(2) ? "x" : "y");
      default: return "-" + num(depth - 1);
    }
  }
  switch (choice) {
    case 0: return literal();
    case 1: return P();
    case 2: {
      static const char* v[] = {"radius", "mass", "volume", "age", "generation", "neighbours", "x", "y", "time", "dt", "z"};
      return v[pick(dims_ == 3 ? 11 : 10)];
    }
    case 3: return states_ ? "s" + std::to_string(pick(states_)) : params_ ? "p0" : literal();
    case 4: return fields_ ? "F" + std::to_string(pick(fields_)) : "g" + std::to_string(pick(genes_));
    case 5: return "g" + std::to_string(pick(genes_));  // a gene read as a number
    case 6: { static const char* op[] = {" + ", " - ", " * ", " / "}; return "(" + num(depth - 1) + op[pick(4)] + num(depth - 1) + ")"; }
    case 7: return "(" + num(depth - 1) + " ^ " + literal() + ")";
    case 8: return "-" + num(depth - 1);
    case 9: { static const char* f[] = {"min", "max", "pow"}; return std::string(f[pick(3)]) + "(" + num(depth - 1) + ", " + num(depth - 1) + ")"; }
    case 10: { static const char* f[] = {"abs", "exp", "log", "sqrt", "sin", "cos", "floor", "sigmoid"};
               return std::string(f[pick(8)]) + "(" + num(depth - 1) + ")"; }
    case 11: return "clamp(" + num(depth - 1) + ", " + num(depth - 1) + ", " + num(depth - 1) + ")";
    case 12: return "hill(" + num(depth - 1) + ", " + literal() + ", " + std::to_string(1 + pick(4)) + ")";
    case 13: return "step(" + num(depth - 1) + ", " + num(depth - 1) + ")";
    case 14: return "smoothstep(" + num(depth - 1) + ", " + num(depth - 1) + ", " + num(depth - 1) + ")";
    case 15: return "random()";
    case 16: return "length(" + vec(depth - 1) + ")";
    case 17: return "dot(" + vec(depth - 1) + ", " + vec(depth - 1) + ")";
    case 18: { static const char* f[] = {"mean", "max_neighbour", "min_neighbour"}; return std::string(f[pick(3)]) + "(" + P() + ")"; }
    case 19: { const char* c[] = {".x", ".y", ".z"}; return vec(depth - 1) + c[pick(dims_)]; }
    case 20: return "grad(" + P() + ")." + std::string(pick(2) ? "x" : "y");
    case 21: return "position.y";
    case 22: return params_ ? "p" + std::to_string(pick(params_)) : literal();
    default: return "(" + num(depth - 1) + ")";
  }
}

std::string GenomeGenerator::boolean(int depth) {
  switch (depth <= 0 ? pick(4) : pick(10)) {
    case 0: { static const char* op[] = {" < ", " <= ", " > ", " >= ", " == ", " != "}; return num(0) + op[pick(6)] + literal(); }
    case 1: return "on_boundary";
    case 2: return "g" + std::to_string(pick(genes_));  // a gene name alone: activity >= 0.5
    case 3: return "is T" + std::to_string(pick(tissues_));
    case 4: return "(" + boolean(depth - 1) + " and " + boolean(depth - 1) + ")";
    case 5: return "(" + boolean(depth - 1) + " or " + boolean(depth - 1) + ")";
    case 6: return "not " + boolean(depth - 1);
    case 7: return num(depth - 1) + " in [" + num(0) + ", " + num(0) + "]";
    case 8: return chance(0.5) ? "true" : "false";
    default: return "(" + num(depth - 1) + " < " + num(depth - 1) + ")";
  }
}

std::string GenomeGenerator::vec(int depth) {
  auto lit = [&] {
    return dims_ == 3 ? "(" + num(0) + ", " + num(0) + ", " + num(0) + ")" : "(" + num(0) + ", " + num(0) + ")";
  };
  switch (depth <= 0 ? pick(3) : pick(9)) {
    case 0: return lit();
    case 1: return "position";
    case 2: return "grad(P" + std::to_string(pick(proteins_)) + ")";
    case 3: return "normalize(" + vec(depth - 1) + ")";
    case 4: return "(" + vec(depth - 1) + (pick(2) ? " + " : " - ") + vec(depth - 1) + ")";
    case 5: return "(" + vec(depth - 1) + " * " + num(depth - 1) + ")";
    case 6: return "(" + num(depth - 1) + " * " + vec(depth - 1) + ")";
    case 7: return "(" + vec(depth - 1) + " / " + num(depth - 1) + ")";
    default: return "-" + vec(depth - 1);
  }
}

std::string GenomeGenerator::action() {
  int d = 2;
  auto P = [&] { return "P" + std::to_string(pick(proteins_)); };
  auto dir = [&] {
    switch (pick(3)) {
      case 0: return " along " + vec(d);
      case 1: return " toward " + vec(d);
      default: return " away from " + vec(d);
    }
  };
  switch (pick(9)) {
    case 0: return "produce " + P() + " " + num(d) + ";";
    case 1: return "consume " + P() + " " + num(d) + ";";
    case 2: return "grow " + num(d) + ";";
    case 3: return "die;";
    case 4: return chance(0.3) ? "divide;" : "divide" + dir() + ";";
    case 5: return "move" + dir() + (chance(0.7) ? " speed " + num(d) : "") + ";";
    case 6: return "become T" + std::to_string(pick(tissues_)) + ";";
    case 7: return states_ ? "set s" + std::to_string(pick(states_)) + " = " + num(d) + ";" : "die;";
    default: return "set " + P() + " = " + num(d) + ";";
  }
}

std::string GenomeGenerator::genome() {
  dims_ = pick(2) ? 3 : 2;
  proteins_ = 1 + pick(4);
  states_ = pick(3);
  fields_ = pick(3);
  genes_ = 1 + pick(5);
  tissues_ = 1 + pick(3);
  params_ = pick(3);
  std::ostringstream os;
  for (int p = 0; p < params_; ++p) os << "param p" << p << " = " << literal() << ";\n";
  for (int p = 0; p < proteins_; ++p) os << "protein P" << p << " { diffusion = 0.1; decay = 0.01; }\n";
  os << "tissue";
  for (int t = 0; t < tissues_; ++t) os << (t ? ", " : " ") << "T" << t;
  os << ";\n";
  for (int s = 0; s < states_; ++s) os << "state s" << s << " = " << literal() << ";\n";
  in_field_ = true;
  for (int f = 0; f < fields_; ++f) {
    field_limit_ = f;
    os << "field F" << f << " = " << num(2) << ";\n";
  }
  in_field_ = false;
  for (int g = 0; g < genes_; ++g) {
    os << "gene g" << g << " {\n";
    int kind = pick(3);
    if (kind == 0) os << "  when " << boolean(3) << ";\n";
    if (kind == 1) os << "  activity " << num(3) << ";\n";
    int n = 1 + pick(3);
    bool divided = false;
    for (int a = 0; a < n; ++a) {
      std::string act = action();
      if (act.rfind("divide", 0) == 0) {
        if (divided) act = "grow 0.01;";  // at most one divide per gene
        divided = true;
      }
      os << "  " << act << "\n";
    }
    os << "}\n";
  }
  os << "world { dimensions = " << dims_ << "; }\n";
  os << "embryo { shape = " << (dims_ == 3 ? "sphere(radius = 5)" : "disk(radius = 5)") << "; }\n";
  return os.str();
}

}  // namespace sds::test
