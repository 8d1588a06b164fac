// What a kernel computes, construct by construct (spec §5 steps 1-4), checked
// on hand-made cells with the interpreter and with the JIT at -O0 and -O2.
#include <catch2/catch.hpp>

#include <cmath>

#include "kernel_harness.h"

using namespace sds;
using Catch::Matchers::WithinAbs;

namespace {

// A table of n cells on the x axis, no neighbours, every array sized.
CellTable cells(const ir::Kernel& k, int64_t n) {
  CellTable t = synthetic_cells(k, n, 1);
  for (int64_t i = 0; i < n; ++i) {
    size_t s = static_cast<size_t>(i);
    t.x[s] = static_cast<double>(i);
    t.y[s] = 0;
    t.z[s] = 5;  // a 2D kernel must read z as 0 whatever the array holds
    t.on_boundary[s] = 0;
    t.tissue[s] = 0;
  }
  t.nbr_begin.assign(static_cast<size_t>(n) + 1, 0);
  t.nbr_index.clear();
  for (auto& g : t.gene_prev) std::fill(g.begin(), g.end(), 0.0);
  t.params.clear();
  return t;
}

// Runs the three engines; returns their outputs (interpreter first).
std::vector<OutputTable> run(const ir::Kernel& k, CellTable& t, uint64_t step = 1) {
  SdsCells in = t.view();
  SdsGlobals g{t.params.data(), 2.0, 0.01, 99, step};
  std::vector<OutputTable> outs;
  outs.emplace_back(k, t.n);
  SdsOutputs o = outs.back().view();
  interpret(k, in, g, o, 0, t.n);
  for (int level : {0, 2}) {
    std::string err;
    auto ck = test::jit(level).compile(k, &err);
    REQUIRE(ck);
    outs.emplace_back(k, t.n);
    SdsOutputs oj = outs.back().view();
    ck->fn(&in, &g, &oj, 0, t.n);
  }
  return outs;
}

ir::Kernel compile(const std::string& body, int dims = 2) {
  std::string text = body + "\nworld { dimensions = " + std::to_string(dims) + "; }\nembryo { shape = " +
                     (dims == 3 ? "sphere(radius = 3)" : "disk(radius = 3)") + "; }\n";
  std::string errors;
  auto k = test::kernel_of(text, &errors);
  INFO(errors);
  REQUIRE(k);
  return *k;
}

}  // namespace

TEST_CASE("when gives activity 1 or 0 and scales production", "[kernel][semantics]") {
  auto k = compile("protein A { diffusion = 0; decay = 0; }\n gene g { when A > 0.3; produce A 0.2; }");
  CellTable t = cells(k, 2);
  t.protein[0] = {0.5, 0.1};
  for (auto& o : run(k, t)) {
    CHECK(o.gene_activity[0] == std::vector<double>{1, 0});
    CHECK(o.protein_rate[0] == std::vector<double>{0.2, 0});
  }
}

TEST_CASE("activity is clamped to [0, 1] and multiplies every rate", "[kernel][semantics]") {
  auto k = compile("protein A { diffusion = 0; decay = 0; }\n state s = 0;\n"
                   "gene g { activity 2 * A - 0.5; produce A 0.4; grow 0.1; consume A 0.1; }");
  CellTable t = cells(k, 3);
  t.protein[0] = {1, 0, 0.5};
  for (auto& o : run(k, t)) {
    CHECK(o.gene_activity[0] == std::vector<double>{1, 0, 0.5});
    CHECK_THAT(o.protein_rate[0][0], WithinAbs(0.3, 1e-15));
    CHECK(o.protein_rate[0][1] == 0);
    CHECK_THAT(o.protein_rate[0][2], WithinAbs(0.15, 1e-15));
    CHECK_THAT(o.growth[2], WithinAbs(0.05, 1e-15));
  }
}

TEST_CASE("a gene with neither when nor activity is always on; rates add up", "[kernel][semantics]") {
  auto k = compile("protein A { diffusion = 0; decay = 0; }\n gene a { produce A 0.5; }\n gene b { consume A 0.2; }");
  CellTable t = cells(k, 1);
  for (auto& o : run(k, t)) {
    CHECK(o.gene_activity[0][0] == 1);
    CHECK_THAT(o.protein_rate[0][0], WithinAbs(0.3, 1e-15));
  }
}

TEST_CASE("gene names read last step's activity", "[kernel][semantics]") {
  auto k = compile("state s = 0;\n gene g { when false; }\n gene h { when g; set s = g; }");
  CellTable t = cells(k, 3);
  t.gene_prev[0] = {1, 0.4, 0.6};
  for (auto& o : run(k, t)) {
    CHECK(o.gene_activity[0] == std::vector<double>{0, 0, 0});  // g itself is off now
    CHECK(o.gene_activity[1] == std::vector<double>{1, 0, 1});  // h saw g >= 0.5
    CHECK(o.state_set[0] == std::vector<uint8_t>{1, 0, 1});
    CHECK(o.state_value[0][0] == 1);
    CHECK(o.state_value[0][2] == 0.6);
  }
}

TEST_CASE("die, divide, become and set: discrete actions, last gene in file order wins", "[kernel][semantics]") {
  auto k = compile("protein A { diffusion = 0; decay = 0; }\n tissue T0, T1, T2;\n state s = 0;\n"
                   "gene a { when A > 0.5; die; become T1; set s = 1; set A = 0.25; }\n"
                   "gene b { when A > 0.8; become T2; set s = 2; }\n"
                   "gene c { activity A; divide; }");
  CellTable t = cells(k, 3);
  t.protein[0] = {0.9, 0.6, 0.2};
  for (auto& o : run(k, t)) {
    CHECK(o.die == std::vector<uint8_t>{1, 1, 0});
    CHECK(o.become == std::vector<int32_t>{2, 1, -1});
    CHECK(o.state_set[0] == std::vector<uint8_t>{1, 1, 0});
    CHECK(o.state_value[0][0] == 2);
    CHECK(o.state_value[0][1] == 1);
    CHECK(o.protein_set[0] == std::vector<uint8_t>{1, 1, 0});
    CHECK(o.protein_value[0][0] == 0.25);
    // A continuous activity fires discrete actions at >= 0.5.
    CHECK(o.divide == std::vector<uint8_t>{1, 1, 0});
    CHECK(o.divide_x[0] == 0);  // no direction: least resistance (0, 0, 0)
  }
}

TEST_CASE("divide along, toward and away from", "[kernel][semantics]") {
  auto k = compile("gene a { when x < 0.5; divide along (3, 4); }\n"
                   "gene b { when x > 0.5 and x < 1.5; divide toward (4, 1); }\n"
                   "gene c { when x > 1.5; divide away from (0, 0); }");
  CellTable t = cells(k, 3);
  for (auto& o : run(k, t)) {
    CHECK(o.divide == std::vector<uint8_t>{1, 1, 1});
    CHECK(o.divide_x == std::vector<double>{3, 3, 2});
    CHECK(o.divide_y == std::vector<double>{4, 1, 0});
    CHECK(o.divide_z == std::vector<double>{0, 0, 0});
  }
}

TEST_CASE("move adds activity * speed * unit direction", "[kernel][semantics]") {
  auto k = compile("protein A { diffusion = 0; decay = 0; }\n"
                   "gene m { activity A; move along (3, 4) speed 2; }\n gene n { move toward (10, 0); }");
  CellTable t = cells(k, 2);
  t.protein[0] = {0.5, 0};
  for (auto& o : run(k, t)) {
    CHECK_THAT(o.move_x[0], WithinAbs(0.6 + 1, 1e-15));
    CHECK_THAT(o.move_y[0], WithinAbs(0.8, 1e-15));
    CHECK_THAT(o.move_x[1], WithinAbs(1, 1e-15));
    CHECK(o.move_y[1] == 0);
    CHECK(o.move_z[0] == 0);
  }
}

TEST_CASE("builtins compute what the spec says", "[kernel][semantics]") {
  auto k = compile("protein A { diffusion = 0; decay = 0; }\n"
                   "state h = 0; state st = 0; state sm = 0; state sg = 0; state cl = 0; state mn = 0;\n"
                   "state mx = 0; state pw = 0; state fl = 0; state ln = 0; state dt2 = 0; state nz = 0;\n"
                   "gene g { set h = hill(A, 0.5, 2); set st = step(A, 0.5); set sm = smoothstep(0, 1, A);\n"
                   "  set sg = sigmoid(A - 0.5); set cl = clamp(A * 4, 0, 1); set mn = min(A, 0.3);\n"
                   "  set mx = max(A, 0.3); set pw = pow(2, A * 4) + 2 ^ 3 ^ 0; set fl = floor(A * 3.9);\n"
                   "  set ln = length((3, 4)); set dt2 = dot((1, 2), (3, 4)); set nz = normalize((0, 0)).x; }");
  CellTable t = cells(k, 1);
  t.protein[0] = {0.5};
  for (auto& o : run(k, t)) {
    auto s = [&](int i) { return o.state_value[static_cast<size_t>(i)][0]; };
    CHECK_THAT(s(0), WithinAbs(0.5, 1e-15));   // hill(k, k, n) = 1/2
    CHECK(s(1) == 1);                          // step(x, t) = x >= t
    CHECK_THAT(s(2), WithinAbs(0.5, 1e-15));
    CHECK_THAT(s(3), WithinAbs(0.5, 1e-15));
    CHECK(s(4) == 1);
    CHECK(s(5) == 0.3);
    CHECK(s(6) == 0.5);
    CHECK_THAT(s(7), WithinAbs(4 + 2, 1e-12));  // 2^(3^0) = 2: ^ is right-associative
    CHECK(s(8) == 1);
    CHECK(s(9) == 5);
    CHECK(s(10) == 11);
    CHECK(s(11) == 0);  // normalize of the zero vector is zero
  }
}

TEST_CASE("neighbour builtins: grad, mean, max_neighbour, min_neighbour", "[kernel][semantics]") {
  auto k = compile("protein P { diffusion = 0; decay = 0; }\n state gx = 0; state gy = 0; state me = 0;\n"
                   "state ma = 0; state mi = 0; state nb = 0;\n"
                   "gene g { set gx = grad(P).x; set gy = grad(P).y; set me = mean(P); set ma = max_neighbour(P);\n"
                   "  set mi = min_neighbour(P); set nb = neighbours; }");
  CellTable t = cells(k, 3);
  t.x = {0, 2, 0};
  t.y = {0, 0, 1};
  t.protein[0] = {0, 1, 0.5};
  t.nbr_begin = {0, 2, 2, 2};  // cell 0 sees 1 and 2; the others see nobody
  t.nbr_index = {1, 2};
  for (auto& o : run(k, t)) {
    CHECK_THAT(o.state_value[0][0], WithinAbs(1.0, 1e-15));   // (1 - 0) * (2 / 2)
    CHECK_THAT(o.state_value[1][0], WithinAbs(0.5, 1e-15));   // (0.5 - 0) * (1 / 1)
    CHECK_THAT(o.state_value[2][0], WithinAbs(0.75, 1e-15));
    CHECK(o.state_value[3][0] == 1);
    CHECK(o.state_value[4][0] == 0.5);
    CHECK(o.state_value[5][0] == 2);
    CHECK(o.state_value[2][1] == 1);  // no neighbours: the cell's own value
    CHECK(o.state_value[0][1] == 0);
  }
}

TEST_CASE("random() is uniform, deterministic, and keyed by cell, step and call site", "[kernel][semantics]") {
  auto k = compile("state a = 0; state b = 0;\n gene g { set a = random(); set b = random(); }");
  CellTable t = cells(k, 2000);
  auto o1 = run(k, t, 5);
  auto o2 = run(k, t, 5);
  auto o3 = run(k, t, 6);
  double sum = 0;
  for (int64_t i = 0; i < t.n; ++i) {
    size_t s = static_cast<size_t>(i);
    double a = o1[0].state_value[0][s], b = o1[0].state_value[1][s];
    REQUIRE(a >= 0);
    REQUIRE(a < 1);
    CHECK(a != b);                                   // two call sites
    CHECK(a == o2[0].state_value[0][s]);             // same step: same numbers
    CHECK(a != o3[0].state_value[0][s]);             // next step: new numbers
    CHECK(a == o1[2].state_value[0][s]);             // the JIT agrees exactly
    sum += a;
  }
  CHECK_THAT(sum / static_cast<double>(t.n), WithinAbs(0.5, 0.03));
}

TEST_CASE("cell built-ins, tissues and fields", "[kernel][semantics]") {
  auto k = compile("tissue T0, T1;\n state a = 0; state b = 0; state c = 0; state d = 0;\n"
                   "field F = x * 10 + time;\n"
                   "gene g { when is T1 and on_boundary; set a = generation; set b = F; set c = z; set d = position.x; }");
  CellTable t = cells(k, 2);
  t.tissue = {1, 1};
  t.on_boundary = {1, 0};
  t.generation = {7, 3};
  for (auto& o : run(k, t)) {
    CHECK(o.gene_activity[0] == std::vector<double>{1, 0});
    CHECK(o.state_value[0][0] == 7);
    CHECK(o.state_value[1][0] == 2);  // x = 0, time = 2
    CHECK(o.field[0] == std::vector<double>{2, 12});
    CHECK(o.state_value[2][0] == 0);  // 2D: z reads 0
  }
}

TEST_CASE("3D kernels read z and take 3-component vectors", "[kernel][semantics]") {
  auto k = compile("state a = 0;\n gene g { set a = z + length((1, 2, 2)); divide along (0, 0, 1); }", 3);
  CellTable t = cells(k, 1);
  for (auto& o : run(k, t)) {
    CHECK(o.state_value[0][0] == 8);
    CHECK(o.divide_z[0] == 1);
  }
}

TEST_CASE("Kernel::reads tells whether a cell input is read (the runtime computes volume only then)",
          "[kernel][semantics]") {
  auto with = compile("protein A { diffusion = 0; decay = 0; }\n gene g { when volume > 0.3; produce A 0.2; }");
  auto without = compile("protein A { diffusion = 0; decay = 0; }\n gene g { when radius > 0.3; produce A 0.2; }");
  CHECK(with.reads(ir::Op::Volume));
  CHECK_FALSE(without.reads(ir::Op::Volume));
  CHECK(without.reads(ir::Op::Radius));
  CHECK_FALSE(with.reads(ir::Op::Radius));
}
