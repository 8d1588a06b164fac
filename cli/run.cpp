#include "run.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "embryo.h"
#include "interp/interp.h"
#include "io/series.h"
#include "io/stats_csv.h"
#include "jit/jit.h"
#include "lower/lower.h"
#include "sim/simulation.h"
#include "surface/output.h"
#include "support/diagnostics.h"

namespace fs = std::filesystem;

namespace sds {
namespace {

RunOutcome usage(std::string msg) { return RunOutcome{2, std::move(msg)}; }
RunOutcome failed(std::string msg) { return RunOutcome{3, std::move(msg)}; }

// The 3D surface of a frame (spec §7): its cells, tetrahedra, radii (the Loop surface is
// inflated by them) and the --color array as the per-vertex scalar.
surface::TetMesh surface_mesh(const io::Frame& f, const std::string& color, std::vector<double>& scalar) {
  scalar.clear();
  for (const io::NamedArray& a : f.point_data)
    if (a.name == color) scalar = a.values;
  for (const io::NamedIntArray& a : f.int_point_data)
    if (a.name == color) scalar.assign(a.values.begin(), a.values.end());
  if (scalar.empty() && color == "radius") scalar = f.radius;
  return surface::TetMesh{f.x, f.y, f.z, f.simplices, f.radius, scalar};
}

// Parameter values with --set applied (names checked, ranges enforced).
bool apply_sets(const model::Model& m, const RunOptions& opt, std::vector<double>& params, std::string* err) {
  params = model::default_params(m);
  for (const auto& [name, value] : opt.set) {
    size_t i = 0;
    while (i < m.params.size() && m.params[i].name != name) ++i;
    if (i == m.params.size()) {
      std::vector<std::string> names;
      for (const auto& p : m.params) names.push_back(p.name);
      std::string s = closest_name(name, names);
      *err = "--set " + name + ": the genome has no param '" + name + "'" +
             (s.empty() ? "" : "; did you mean '" + s + "'?");
      return false;
    }
    const model::Param& p = m.params[i];
    if (p.has_range && !(value >= p.lo && value <= p.hi)) {
      *err = "--set " + name + "=" + std::to_string(value) + ": outside the param's range [" + std::to_string(p.lo) +
             ", " + std::to_string(p.hi) + "]";
      return false;
    }
    params[i] = value;
  }
  return true;
}

io::Frame make_frame(const Simulation& sim, const model::Model& m, const std::vector<double>& params) {
  const Organism& org = sim.organism();
  const Complex& k = org.complex;
  io::Frame f;
  f.dimensions = k.dim();
  f.step = sim.steps_done();
  f.time = sim.time();
  std::vector<CellIndex> live = k.cells();
  std::vector<int32_t> index(k.cell_slots(), -1);
  for (size_t i = 0; i < live.size(); ++i) index[live[i]] = static_cast<int32_t>(i);
  for (CellIndex c : live) {
    const double* p = k.position_data(c);
    f.x.push_back(p[0]);
    f.y.push_back(p[1]);
    if (k.dim() == 3) f.z.push_back(p[2]);
    f.radius.push_back(k.radius(c));
  }
  for (SimplexIndex s : k.simplices()) {
    std::array<int32_t, 4> t{-1, -1, -1, -1};
    for (int j = 0; j < k.simplex_size(); ++j) t[static_cast<size_t>(j)] = index[k.simplex(s)[static_cast<size_t>(j)]];
    f.simplices.push_back(t);
  }
  auto column = [&](const std::vector<double>& a) {
    std::vector<double> v;
    for (CellIndex c : live) v.push_back(c < a.size() ? a[c] : 0.0);
    return v;
  };
  for (size_t p = 0; p < m.proteins.size(); ++p) f.point_data.push_back({m.proteins[p].name, column(org.protein[p])});
  for (size_t s = 0; s < m.states.size(); ++s) f.point_data.push_back({m.states[s].name, column(org.state[s])});
  for (size_t g = 0; g < m.genes.size(); ++g) f.point_data.push_back({"gene." + m.genes[g].name, column(org.gene[g])});
  for (size_t fi = 0; fi < m.fields.size(); ++fi) {
    std::vector<double> v;
    for (CellIndex c : live) {
      const double* p = k.position_data(c);
      double pos[3] = {p[0], p[1], k.dim() == 3 ? p[2] : 0.0};
      v.push_back(eval_field(m, fi, pos, sim.time(), params));
    }
    f.point_data.push_back({"field." + m.fields[fi].name, v});
  }
  f.point_data.push_back({"age", column(org.age)});
  std::vector<int32_t> tissue, generation;
  for (CellIndex c : live) {
    tissue.push_back(org.tissue[c]);
    generation.push_back(org.generation[c]);
  }
  f.int_point_data.push_back({"tissue", tissue});
  f.int_point_data.push_back({"generation", generation});
  return f;
}

}  // namespace

void fill_genome_spec(const model::Model& m, const std::vector<double>& params, const ir::Kernel& kernel,
                      GenomeSpec& spec) {
  spec.reads_volume = kernel.reads(ir::Op::Volume);
  spec.dimensions = m.world.dimensions;
  spec.dt = m.world.dt;
  spec.seed = m.world.seed;
  spec.spring = m.world.spring;
  spec.volume = m.world.volume;
  spec.damping = m.world.damping;
  spec.collisions = m.world.collisions;
  spec.max_cells = m.world.max_cells;
  for (const auto& p : m.proteins)
    spec.proteins.push_back({p.name, model::eval_const(p.diffusion, params), model::eval_const(p.decay, params)});
  for (const auto& t : m.tissues) spec.tissues.push_back(t.name);
  for (const auto& s : m.states) spec.states.push_back(s.name);
  for (const auto& g : m.genes) spec.genes.push_back(g.name);
  for (const auto& f : m.fields) spec.fields.push_back(f.name);
  spec.params = params;
}

RunOutcome run_genome(const model::Model& m, const std::string& genome_path, const RunOptions& opt) {
  if (!m.runnable) return usage(genome_path + " is a library module (no world/embryo block): nothing to run");
  std::vector<double> params;
  std::string err;
  if (!apply_sets(m, opt, params, &err)) return usage(err);
  std::string name = fs::path(genome_path).stem().string();
  RunOutcome out;
  out.out_dir = opt.out_dir.empty() ? (fs::path("out") / name).string() : opt.out_dir;

  // Formats (spec §7): vtu, csv and svg/png pictures in 2D; vtu (tetrahedra), csv and the
  // smoothed surface as ply/obj with a png preview in 3D.
  const bool three_d = m.world.dimensions == 3;
  std::vector<std::string> formats = opt.formats;
  if (formats.empty()) formats = three_d ? std::vector<std::string>{"vtu", "csv", "ply"} : std::vector<std::string>{"vtu", "csv", "svg"};
  io::SeriesFormats sf{false, false, false};
  surface::OutputFormats surf{false, false, false};
  bool csv = false;
  for (const std::string& f : formats) {
    if (f == "vtu") sf.vtu = true;
    else if (f == "csv") csv = true;
    else if (f == "svg" && three_d) return usage("--format svg: a 2D picture; a 3D organism's preview is --format png (its surface)");
    else if (f == "svg") sf.svg = true;
    else if (f == "png") (three_d ? surf.png : sf.png) = true;
    else if ((f == "ply" || f == "obj") && !three_d)
      return usage("--format " + f + ": surfaces are written for 3D organisms (world.dimensions = 3); this genome is 2D");
    else if (f == "ply") surf.ply = true;
    else if (f == "obj") surf.obj = true;
    else return usage("--format: unknown format '" + f + "' (vtu, ply, obj, svg, png, csv)");
  }
  if (!opt.color.empty()) {
    bool known = opt.color == "radius" || opt.color == "tissue" || opt.color == "age" || opt.color == "generation";
    for (const auto& p : m.proteins) known |= p.name == opt.color;
    for (const auto& s : m.states) known |= s.name == opt.color;
    if (!known) return usage("--color " + opt.color + ": not a protein, state, radius, tissue, age or generation");
  }

  // The genome's kernel: JIT-compiled, or the reference interpreter.
  ir::Kernel kernel = lower(m, name);
  GenomeSpec spec;
  fill_genome_spec(m, params, kernel, spec);
  if (opt.seed >= 0) spec.seed = static_cast<uint64_t>(opt.seed);
  std::unique_ptr<Jit> jit;
  std::unique_ptr<CompiledKernel> compiled;
  if (opt.interpret) {
    spec.kernel = [kernel](const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t b, int64_t e) {
      interpret(kernel, *c, *g, *o, b, e);
    };
  } else {
    jit = Jit::create(2, &err);
    if (jit) compiled = jit->compile(kernel, &err);
    if (!compiled) throw InternalError("JIT: " + err);
    SdsKernelFn fn = compiled->fn;
    spec.kernel = [fn](const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t b, int64_t e) {
      fn(c, g, o, b, e);
    };
  }

  model::Shape shape = m.shape;
  if (!resolve_shape(shape, params, &err)) return failed("cannot build the embryo: " + err);
  std::optional<Organism> embryo = make_embryo(m, shape, params, spec.seed, &err);
  if (!embryo) return failed("cannot build the embryo: " + err);
  if (static_cast<int64_t>(embryo->complex.cell_count()) > m.world.max_cells)
    return failed("the embryo has " + std::to_string(embryo->complex.cell_count()) + " cells, more than world.max_cells = " +
                  std::to_string(m.world.max_cells));
  Simulation sim(spec, std::move(*embryo), opt.threads);

  int64_t steps = opt.steps >= 0 ? opt.steps : m.world.steps;
  int64_t every = opt.every > 0 ? opt.every : std::max<int64_t>(1, steps / 50);
  io::PictureOptions pic;
  pic.color_by = !opt.color.empty() ? opt.color : !m.proteins.empty() ? m.proteins[0].name : "radius";
  pic.title = name;
  std::error_code ec;
  fs::create_directories(out.out_dir, ec);
  if (ec) return failed("cannot create the output directory '" + out.out_dir + "': " + ec.message());
  io::FrameSeries series(out.out_dir, sf, pic);
  surface::OutputOptions surface_options;
  surface_options.scalar_name = pic.color_by;
  surface_options.picture.title = name;
  bool protein_colour = false;
  for (const auto& p : m.proteins) protein_colour |= p.name == pic.color_by;
  if (protein_colour) {  // concentrations: the same colours in every frame
    surface_options.range_min = 0.0;
    surface_options.range_max = 1.0;
  }
  surface::SurfaceOutput surfaces(out.out_dir, surf, surface_options);
  std::vector<double> surface_scalar;
  std::vector<std::string> columns = {"step", "time", "cells", "simplices"};
  for (const auto& p : m.proteins) columns.push_back("total_" + p.name);
  columns.push_back("mean_radius");
  columns.push_back("elastic_energy");
  io::StatsCsv stats(fs::path(out.out_dir) / "stats.csv", columns);

  auto write = [&]() -> bool {
    const bool surfaces_on = surf.ply || surf.obj || surf.png;
    if (sf.vtu || sf.svg || sf.png || surfaces_on) {
      const io::Frame frame = make_frame(sim, m, params);
      io::Result r = sf.vtu || sf.svg || sf.png ? series.write(frame) : io::Result::success();
      if (r && surfaces_on) r = surfaces.write(surface_mesh(frame, pic.color_by, surface_scalar), frame.step, frame.time);
      if (!r) {
        out = failed("step " + std::to_string(sim.steps_done()) + ": cannot write the frame: " + r.message());
        return false;
      }
    }
    if (csv) {
      std::vector<double> row = {static_cast<double>(sim.steps_done()), sim.time(),
                                 static_cast<double>(sim.organism().complex.cell_count()),
                                 static_cast<double>(sim.organism().complex.simplex_count())};
      for (size_t p = 0; p < m.proteins.size(); ++p) row.push_back(sim.protein_amount(p));
      row.push_back(sim.mean_radius());
      row.push_back(sim.elastic_energy());
      io::Result r = stats.append(row);
      if (!r) {
        out = failed("step " + std::to_string(sim.steps_done()) + ": cannot write stats.csv: " + r.message());
        return false;
      }
    }
    ++out.frames;
    return true;
  };

  std::string dir = out.out_dir;
  if (!write()) return out;
  auto t0 = std::chrono::steady_clock::now();
  for (int64_t s = 1; s <= steps; ++s) {
    if (!sim.step()) {
      const SimError& e = sim.error();
      std::string msg = "the simulation failed at step " + std::to_string(e.step) + " (stage " + e.stage + ")";
      if (e.has_cell) msg += ", cell " + std::to_string(e.cell);
      msg += ": " + e.message + "; frames written so far are kept in " + dir;
      RunOutcome f = failed(msg);
      f.frames = out.frames;
      f.out_dir = dir;
      return f;
    }
    if (s % every == 0 || s == steps)
      if (!write()) return out;
    if (opt.progress) {
      double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "\r%s: step %lld/%lld  cells %zu  %.1f s", name.c_str(), static_cast<long long>(s),
                   static_cast<long long>(steps), sim.organism().complex.cell_count(), el);
      std::fflush(stderr);
    }
  }
  if (opt.progress) std::fprintf(stderr, "\n");
  if (const Simulation::ActionCounts& a = sim.action_counts(); a.refused_divisions + a.refused_deaths > 0)
    std::fprintf(stderr,
                 "%s: note: %lld of %lld divisions and %lld of %lld deaths were refused when asked (the complex could "
                 "not keep its invariants; such a cell stays as it was and tries again while its genes ask); the first "
                 "at step %lld, cell %llu\n",
                 name.c_str(), static_cast<long long>(a.refused_divisions),
                 static_cast<long long>(a.divisions + a.refused_divisions), static_cast<long long>(a.refused_deaths),
                 static_cast<long long>(a.deaths + a.refused_deaths), static_cast<long long>(a.first_refused_step),
                 static_cast<unsigned long long>(a.first_refused_cell));
  if (const Simulation::PositionRestores& r = sim.position_restores(); r.steps > 0)
    std::fprintf(stderr,
                 "%s: note: in %lld of %lld steps physics inverted simplices that flips could not repair, and %lld cell "
                 "positions were put back to where the step's physics started (those cells did not move that step); "
                 "the first at step %lld, cell %llu\n",
                 name.c_str(), static_cast<long long>(r.steps), static_cast<long long>(sim.steps_done()),
                 static_cast<long long>(r.cells), static_cast<long long>(r.first_step),
                 static_cast<unsigned long long>(r.first_cell));
  if (const Simulation::DiffusionStats& d = sim.diffusion_stats(); d.unconverged > 0)
    std::fprintf(stderr,
                 "%s: note: %lld of %lld diffusion solves stopped before converging (worst relative residual %.3g); "
                 "protein amounts stay balanced, but values are less accurate than a full solve\n",
                 name.c_str(), static_cast<long long>(d.unconverged), static_cast<long long>(d.solves), d.worst_residual);
  out.steps = steps;
  out.state_hash = sim.state_hash();
  out.cells = static_cast<int64_t>(sim.organism().complex.cell_count());
  out.out_dir = dir;
  return out;
}

}  // namespace sds
