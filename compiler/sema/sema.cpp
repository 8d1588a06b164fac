// Sema in two passes per scope: declare every item (so order never matters),
// then check bodies. Module instances are elaborated lazily, on first use, into
// their own scope whose parent is the module's defining scope (lexical scoping).
#include "sema/sema.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>

namespace fs = std::filesystem;

namespace sds {
namespace {

using model::Expr;
using model::Op;
using model::Type;

enum class SymKind { Param, Protein, Tissue, State, Field, Gene, Module, Namespace, Instance, Value };

const char* kind_name(SymKind k);
// "a protein", "an imported namespace".
std::string a_kind(SymKind k) {
  std::string n = kind_name(k);
  return (std::string("aeiou").find(n[0]) != std::string::npos ? "an " : "a ") + n;
}

const char* kind_name(SymKind k) {
  static const char* n[] = {"param", "protein", "tissue", "state", "field", "gene", "module",
                            "imported namespace", "module instance", "module parameter"};
  return n[static_cast<int>(k)];
}

struct Env;

struct Symbol {
  SymKind kind = SymKind::Param;
  int32_t index = -1;
  SourceRange def;
  const ast::Module* module = nullptr;  // Module
  Env* owner = nullptr;                 // Module: its defining scope; Instance: the using scope
  Env* ns = nullptr;                    // Namespace/Instance: the scope it names
  const ast::Use* use = nullptr;        // Instance
  int state = 0;                        // Instance: 0 pending, 1 in progress, 2 done
  Expr value;                           // Value: a module argument (constant expression)
  bool module_param = false;            // bound by a module's parameter list
  model::Model* model = nullptr;        // the model `index` is into (the result, or the scratch
                                        // model of a module checked without a user)
};

// A module parameter whose argument was wrong (or missing): already reported,
// so every use of it fails silently instead of repeating the error.
bool poisoned(const Symbol* s) { return s && s->kind == SymKind::Value && s->value.type == Type::Error; }

struct Env {
  Env* parent = nullptr;
  std::string prefix;  // for qualified names of what is declared here
  FileId file = kNoFile;
  std::string path;    // the file this scope's text is in
  std::map<std::string, Symbol> names;
};

enum class Ctx { Const, Field, Gene, Embryo };

const char* ctx_name(Ctx c) {
  switch (c) {
    case Ctx::Const: return "a constant expression";
    case Ctx::Field: return "a field";
    case Ctx::Gene: return "a gene";
    case Ctx::Embryo: return "the embryo";
  }
  return "";
}

struct BuiltinInfo {
  model::Builtin fn;
  std::vector<Type> args;  // Type::Error marks "a protein name"
  Type result;
};

const std::map<std::string, BuiltinInfo>& builtins() {
  using B = model::Builtin;
  const Type N = Type::Number, V = Type::Vec, P = Type::Error;
  static const std::map<std::string, BuiltinInfo> t = {
      {"min", {B::Min, {N, N}, N}},          {"max", {B::Max, {N, N}, N}},
      {"clamp", {B::Clamp, {N, N, N}, N}},   {"pow", {B::Pow, {N, N}, N}},
      {"abs", {B::Abs, {N}, N}},             {"exp", {B::Exp, {N}, N}},
      {"log", {B::Log, {N}, N}},             {"sqrt", {B::Sqrt, {N}, N}},
      {"sin", {B::Sin, {N}, N}},             {"cos", {B::Cos, {N}, N}},
      {"floor", {B::Floor, {N}, N}},         {"sigmoid", {B::Sigmoid, {N}, N}},
      {"hill", {B::Hill, {N, N, N}, N}},     {"step", {B::Step, {N, N}, N}},
      {"smoothstep", {B::Smoothstep, {N, N, N}, N}}, {"random", {B::Random, {}, N}},
      {"length", {B::Length, {V}, N}},       {"dot", {B::Dot, {V, V}, N}},
      {"normalize", {B::Normalize, {V}, V}}, {"grad", {B::Grad, {P}, V}},
      {"mean", {B::Mean, {P}, N}},           {"max_neighbour", {B::MaxNeighbour, {P}, N}},
      {"min_neighbour", {B::MinNeighbour, {P}, N}},
  };
  return t;
}

const std::map<std::string, model::CellVar>& cell_vars() {
  using C = model::CellVar;
  static const std::map<std::string, C> t = {
      {"radius", C::Radius}, {"mass", C::Mass}, {"volume", C::Volume}, {"age", C::Age},
      {"generation", C::Generation}, {"neighbours", C::Neighbours}, {"on_boundary", C::OnBoundary},
      {"position", C::Position}, {"x", C::X}, {"y", C::Y}, {"z", C::Z}, {"time", C::Time}, {"dt", C::Dt}};
  return t;
}

Type cell_var_type(model::CellVar v) {
  if (v == model::CellVar::Position) return Type::Vec;
  if (v == model::CellVar::OnBoundary) return Type::Bool;
  return Type::Number;
}

bool cell_var_allowed(model::CellVar v, Ctx c) {
  using C = model::CellVar;
  switch (c) {
    case Ctx::Const: return false;
    case Ctx::Field: return v == C::X || v == C::Y || v == C::Z || v == C::Position || v == C::Time || v == C::Dt;
    case Ctx::Embryo: return v != C::Age && v != C::Generation && v != C::Time;
    case Ctx::Gene: return true;
  }
  return false;
}

struct ShapeInfo {
  model::ShapeKind kind;
  int dims;  // 2, 3, or 0 for both
  std::vector<std::string> args;  // required size arguments, in positional order
};

const std::map<std::string, ShapeInfo>& shapes() {
  using S = model::ShapeKind;
  static const std::map<std::string, ShapeInfo> t = {
      {"disk", {S::Disk, 2, {"radius"}}},          {"ellipse", {S::Ellipse, 2, {"rx", "ry"}}},
      {"rect", {S::Rect, 2, {"width", "height"}}}, {"sphere", {S::Sphere, 3, {"radius"}}},
      {"ellipsoid", {S::Ellipsoid, 3, {"rx", "ry", "rz"}}},
      {"box", {S::Box, 3, {"width", "height", "depth"}}}, {"mesh", {S::Mesh, 0, {"file"}}}};
  return t;
}

std::vector<std::string> keys_of(const std::map<std::string, ShapeInfo>& m) {
  std::vector<std::string> v;
  for (const auto& [k, _] : m) v.push_back(k);
  return v;
}

Expr make_const(double v, Type t, SourceRange r) {
  Expr e;
  e.op = Op::Const;
  e.type = t;
  e.value = v;
  e.range = r;
  return e;
}

Expr error_expr(SourceRange r) {
  Expr e;
  e.type = Type::Error;
  e.range = r;
  return e;
}

class Sema {
 public:
  Sema(FileLoader& loader, const SemaOptions& opt, Diagnostics& diags)
      : loader_(loader), opt_(opt), diags_(diags) {}

  model::Model run(const ast::File& main, const std::string& main_path) {
    model_ = &result_;
    main_file_ = main.id;
    find_dimensions(main);
    Env* env = new_env(nullptr, "", main.id, main_path);
    main_env_ = env;
    in_progress_.push_back(canonical(main_path));
    import_sites_.push_back(SourceRange{});
    files_[canonical(main_path)] = env;
    elaborate(env, main.items, Where::Main);
    in_progress_.pop_back();
    import_sites_.pop_back();
    check_world_and_embryo(main);
    check_unused_modules();
    check_field_cycles();
    if (!diags_.has_errors()) check_unique_names();
    return std::move(result_);
  }

  // Outputs, --set and the runtime know things by their qualified names, so a
  // checked model never has two of one kind with the same name.
  void check_unique_names() {
    auto unique = [](const auto& items, const char* what) {
      std::set<std::string> seen;
      for (const auto& x : items)
        SDS_CHECK(seen.insert(x.name).second, std::string("two ") + what + " named '" + x.name + "' in the model");
    };
    unique(result_.params, "params");
    unique(result_.proteins, "proteins");
    unique(result_.tissues, "tissues");
    unique(result_.states, "states");
    unique(result_.fields, "fields");
    unique(result_.genes, "genes");
  }

 private:
  enum class Where { Main, Imported, ModuleBody };

  FileLoader& loader_;
  const SemaOptions& opt_;
  Diagnostics& diags_;
  model::Model result_, scratch_;
  model::Model* model_ = nullptr;
  FileId main_file_ = kNoFile;
  Env* main_env_ = nullptr;
  int dims_ = 0;  // 0: a library, checked for both
  bool dims_invalid_ = false;  // world.dimensions is not 2 or 3 (reported once, there)
  std::deque<std::unique_ptr<Env>> envs_;
  std::map<std::string, Env*> files_;        // canonical path -> its scope
  std::vector<std::string> in_progress_;     // import chain, for cycles
  std::vector<SourceRange> import_sites_;    // where each file of the chain was imported
  std::set<const ast::Module*> used_modules_;
  std::vector<std::pair<const ast::Module*, Env*>> all_modules_;
  std::vector<const ast::Module*> instantiating_;
  // Params are evaluated on demand (they may refer to each other).
  struct ParamWork { const ast::Param* decl; Env* env; int state; };
  std::unordered_map<const model::Model*, std::vector<ParamWork>> param_work_;
  // Field dependencies, for cycle detection: field -> fields it reads.
  std::map<int32_t, std::set<int32_t>> field_deps_;
  int32_t current_field_ = -1;

  // Bounds on the work one genome can ask of the checker. Real genomes are far
  // inside them; generated or hostile input gets one error instead of a stack
  // overflow, a hang or exhausted memory.
  static constexpr int kMaxParamDepth = 10000;          // params evaluated inside params
  static constexpr size_t kMaxInstanceDepth = 1000;     // module instances inside instances
  static constexpr size_t kMaxInstanceItems = 300000;   // instance_cost() over all instances (or more, see instance_budget)
  static constexpr size_t kMaxValueNodes = 2000000;     // nodes copied substituting module arguments
  static constexpr size_t kMaxSuggestWork = 10000000;   // names looked at for "did you mean"
  int param_depth_ = 0;
  size_t instance_items_ = 0, value_nodes_ = 0, suggest_work_ = 0;
  bool instances_capped_ = false, values_capped_ = false;
  struct Depth {  // counts a recursion level while in scope
    int& d;
    explicit Depth(int& x) : d(x) { ++d; }
    ~Depth() { --d; }
  };
  std::map<int32_t, SourceRange> field_names_;  // field -> its declared name, for messages
  std::vector<std::pair<const model::Model*, int32_t>> param_stack_;  // params being evaluated

  const ast::World* world_ = nullptr;
  const ast::Embryo* embryo_ = nullptr;

  static std::string canonical(const std::string& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(p, ec);
    return (ec ? fs::path(p).lexically_normal() : c).string();
  }

  Env* new_env(Env* parent, std::string prefix, FileId file, std::string path) {
    envs_.push_back(std::make_unique<Env>());
    Env* e = envs_.back().get();
    e->parent = parent;
    e->prefix = std::move(prefix);
    e->file = file;
    e->path = std::move(path);
    return e;
  }

  // --- world dimensions first: vector arity and shapes depend on them ---
  void find_dimensions(const ast::File& f) {
    for (const auto& it : f.items) {
      if (it->kind != ast::ItemKind::World) continue;
      for (const ast::Setting& s : ast::as<ast::World>(*it).settings) {
        if (s.key != "dimensions") continue;
        if (s.value->kind == ast::ExprKind::Number && (s.value->number == 2 || s.value->number == 3))
          dims_ = static_cast<int>(s.value->number);
        else
          dims_invalid_ = true;
      }
      if (dims_ == 0) dims_ = 2;  // the default, or an invalid value reported later
    }
  }

  // --- declaring ---
  bool declare(Env* env, const std::string& name, SourceRange where, Symbol sym) {
    if (cell_vars().count(name)) {
      diags_.error(where, "'" + name + "' is a built-in cell variable and cannot be declared");
      return false;
    }
    auto it = env->names.find(name);
    if (it != env->names.end()) {
      if (it->second.module_param) {
        size_t d = diags_.error(where, "duplicate definition of '" + name + "': the module has a parameter '" + name + "'");
        diags_.note(d, it->second.def, "parameter declared here");
        return false;
      }
      size_t d = diags_.error(where, "duplicate definition of '" + name + "'");
      diags_.note(d, it->second.def, "'" + name + "' was first defined here (as " +
                                         a_kind(it->second.kind) + ")");
      return false;
    }
    sym.def = where;
    env->names.emplace(name, std::move(sym));
    return true;
  }

  Symbol sym(SymKind k, int32_t index = -1) {
    Symbol s;
    s.kind = k;
    s.index = index;
    s.model = model_;
    return s;
  }

  void elaborate(Env* env, const std::vector<ast::ItemPtr>& items, Where where) {
    // Pass 1: declare every name.
    std::vector<const ast::Param*> params;
    for (const auto& itp : items) {
      const ast::Item& it = *itp;
      std::string qual = env->prefix + it.name;
      switch (it.kind) {
        case ast::ItemKind::Import:
          if (where == Where::ModuleBody) {
            diags_.error(it.range, "'import' is only allowed at the top level of a file");
            break;
          }
          import(env, ast::as<ast::Import>(it));
          break;
        case ast::ItemKind::Param: {
          model::Param p;
          p.name = qual;
          p.range = it.range;
          int32_t idx = static_cast<int32_t>(model_->params.size());
          model_->params.push_back(p);
          param_work_[model_].push_back({&ast::as<ast::Param>(it), env, 0});
          declare(env, it.name, it.name_range, sym(SymKind::Param, idx));
          break;
        }
        case ast::ItemKind::Protein: {
          int32_t idx = static_cast<int32_t>(model_->proteins.size());
          model::Protein p;
          p.name = qual;
          p.range = it.range;
          model_->proteins.push_back(p);
          declare(env, it.name, it.name_range, sym(SymKind::Protein, idx));
          break;
        }
        case ast::ItemKind::Tissue:
          for (const auto& n : ast::as<ast::TissueDecl>(it).names) {
            int32_t idx = static_cast<int32_t>(model_->tissues.size());
            model_->tissues.push_back({env->prefix + n.name, n.range});
            declare(env, n.name, n.range, sym(SymKind::Tissue, idx));
          }
          break;
        case ast::ItemKind::State: {
          int32_t idx = static_cast<int32_t>(model_->states.size());
          model::State s;
          s.name = qual;
          s.range = it.range;
          model_->states.push_back(s);
          declare(env, it.name, it.name_range, sym(SymKind::State, idx));
          break;
        }
        case ast::ItemKind::Field: {
          int32_t idx = static_cast<int32_t>(model_->fields.size());
          model::Field f;
          f.name = qual;
          f.range = it.range;
          model_->fields.push_back(f);
          declare(env, it.name, it.name_range, sym(SymKind::Field, idx));
          break;
        }
        case ast::ItemKind::Gene: {
          int32_t idx = static_cast<int32_t>(model_->genes.size());
          model::Gene g;
          g.name = qual;
          g.range = it.range;
          model_->genes.push_back(g);
          declare(env, it.name, it.name_range, sym(SymKind::Gene, idx));
          break;
        }
        case ast::ItemKind::Module: {
          Symbol s = sym(SymKind::Module);
          s.module = &ast::as<ast::Module>(it);
          s.owner = env;
          if (declare(env, it.name, it.name_range, s)) all_modules_.push_back({s.module, env});
          break;
        }
        case ast::ItemKind::Use: {
          Symbol s = sym(SymKind::Instance);
          s.use = &ast::as<ast::Use>(it);
          s.owner = env;
          declare(env, it.name, it.name_range, s);
          break;
        }
        case ast::ItemKind::World:
        case ast::ItemKind::Embryo: {
          const char* what = it.kind == ast::ItemKind::World ? "world" : "embryo";
          if (where != Where::Main) {
            diags_.error(it.name_range, std::string(it.kind == ast::ItemKind::World ? "a '" : "an '") + what +
                                            "' block is only allowed in the main genome" +
                                            (where == Where::ModuleBody ? ", not inside a module" : ", not in an imported file"));
            break;
          }
          const ast::Item* slot = it.kind == ast::ItemKind::World ? static_cast<const ast::Item*>(world_) : embryo_;
          if (slot) {
            size_t d = diags_.error(it.name_range, std::string("duplicate '") + what + "' block");
            diags_.note(d, slot->name_range, std::string("the first '") + what + "' block is here");
          } else if (it.kind == ast::ItemKind::World) {
            world_ = &ast::as<ast::World>(it);
          } else {
            embryo_ = &ast::as<ast::Embryo>(it);
          }
          break;
        }
      }
    }
    // Pass 2: instances (in order; a reference may force one earlier), then bodies.
    for (const auto& itp : items)
      if (itp->kind == ast::ItemKind::Use) {
        auto f = env->names.find(itp->name);
        if (f != env->names.end() && f->second.kind == SymKind::Instance && f->second.use == itp.get())
          force_instance(f->second);
      }
    for (const auto& itp : items) check_item(env, *itp);
  }

  void import(Env* env, const ast::Import& imp) {
    std::string bind = import_binding_name(imp);
    bool ident = !bind.empty() && (std::isalpha(static_cast<unsigned char>(bind[0])) || bind[0] == '_');
    for (char c : bind) ident = ident && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!ident) {
      diags_.error(imp.path_range, "the file name '" + bind + "' is not a name; add 'as NAME'");
      return;
    }
    ImportResolution res = resolve_import(env->path, imp, opt_.paths);
    SourceRange site = imp.is_path ? imp.path_range : imp.module.range;
    // After a failed import its name is still bound (to nothing), so its uses
    // do not each report "unknown name": the import's error says it all.
    auto bind_failed = [&] {
      Symbol s = sym(SymKind::Namespace);
      declare(env, bind, imp.alias.empty() ? site : imp.alias_range, s);
    };
    if (res.path.empty()) {
      std::string what = imp.is_path ? "\"" + imp.path + "\"" : "'" + imp.module.str() + "'";
      size_t d = diags_.error(site, "cannot find imported module " + what);
      std::string tried;
      for (const std::string& t : res.tried) tried += (tried.empty() ? "" : ", ") + t;
      diags_.note(d, site, "looked for: " + tried);
      bind_failed();
      return;
    }
    for (size_t i = 0; i < in_progress_.size(); ++i) {
      if (in_progress_[i] != res.path) continue;
      auto file_name = [](const std::string& p) { return fs::path(p).filename().string(); };
      std::string chain;
      for (size_t k = i; k < in_progress_.size(); ++k) chain += file_name(in_progress_[k]) + " -> ";
      chain += file_name(res.path);
      size_t d = diags_.error(site, "import cycle: " + chain);
      for (size_t k = i + 1; k < in_progress_.size(); ++k)
        if (import_sites_[k].valid())
          diags_.note(d, import_sites_[k], file_name(in_progress_[k - 1]) + " imports " + file_name(in_progress_[k]) + " here");
      bind_failed();
      return;
    }
    Env* ns = nullptr;
    auto known = files_.find(res.path);
    if (known != files_.end()) {
      ns = known->second;
    } else {
      const ast::File* f = loader_.load(res.path, site);
      if (!f) {
        bind_failed();
        return;
      }
      ns = new_env(nullptr, env->prefix + bind + ".", f->id, res.path);
      files_[res.path] = ns;
      in_progress_.push_back(res.path);
      import_sites_.push_back(site);
      elaborate(ns, f->items, Where::Imported);
      in_progress_.pop_back();
      import_sites_.pop_back();
    }
    SourceRange bind_range = imp.alias.empty() ? site : imp.alias_range;
    auto again = env->names.find(bind);
    if (again != env->names.end() && again->second.kind == SymKind::Namespace && again->second.ns == ns) {
      size_t d = diags_.warning(bind_range, "'" + bind + "' is imported twice; the second import has no effect");
      diags_.note(d, again->second.def, "first imported here");
      return;
    }
    Symbol s = sym(SymKind::Namespace);
    s.ns = ns;
    declare(env, bind, bind_range, s);
  }

  // --- module instances ---
  void force_instance(Symbol& s) {
    if (s.state == 2) return;
    if (s.state == 1) {
      diags_.error(s.use->range, "module instance '" + s.use->name + "' depends on itself");
      return;
    }
    s.state = 1;
    Env* inst = instantiate(s.owner, *s.use);
    s.ns = inst;
    s.state = 2;
  }

  const Symbol* resolve_module(Env* env, const ast::QualName& q) {
    Kinds want = {SymKind::Module};
    const Symbol* m = lookup_path(env, q, "module", nullptr, &want);
    if (!m) return nullptr;
    if (m->kind != SymKind::Module) {
      size_t d = diags_.error(q.range, "'" + q.str() + "' is " + a_kind(m->kind) + ", not a module");
      diags_.note(d, m->def, "'" + q.str() + "' is defined here");
      return nullptr;
    }
    return m;
  }

  Env* instantiate(Env* env, const ast::Use& use) {
    const Symbol* msym = resolve_module(env, use.module);
    // Arguments are checked even when the module is unknown.
    if (!msym) {
      for (const ast::Arg& a : use.args)
        if (a.value->kind != ast::ExprKind::Name) check(*a.value, env, Ctx::Const, Type::Error);
      return nullptr;
    }
    const ast::Module& mod = *msym->module;
    for (const ast::Module* m : instantiating_)
      if (m == &mod) {
        diags_.error(use.range, "module '" + mod.name + "' instantiates itself");
        return nullptr;
      }
    size_t cost = instance_cost(mod), budget = instance_budget();
    if (instantiating_.size() >= kMaxInstanceDepth || instance_items_ + cost > budget) {
      if (!instances_capped_)
        diags_.error(use.range, instantiating_.size() >= kMaxInstanceDepth
                                    ? "module instances nested too deeply (more than " +
                                          std::to_string(kMaxInstanceDepth) + " levels of 'use' inside modules)"
                                    : "too many module instances: the modules' uses of each other expand to more than " +
                                          std::to_string(budget) + " declarations (counting long ones as several)");
      instances_capped_ = true;
      return nullptr;  // like an instance that failed: already reported, uses of it stay silent
    }
    instance_items_ += cost;
    used_modules_.insert(&mod);
    Env* inst = new_env(msym->owner, env->prefix + use.name + ".", msym->owner->file, msym->owner->path);
    bind_arguments(env, use, mod, inst);
    instantiating_.push_back(&mod);
    elaborate(inst, mod.body, Where::ModuleBody);
    instantiating_.pop_back();
    return inst;
  }

  // Roughly what elaborating one instance of `mod` costs: one per item, plus
  // one per 16 bytes of its text (about the same time: a long expression is
  // checked again in every instance, so counting items alone is not enough).
  size_t instance_cost(const ast::Module& mod) const {
    size_t cost = std::max<size_t>(1, mod.body.size());
    const SourceRange& r = mod.range;
    if (!r.valid() || static_cast<size_t>(r.file) >= diags_.sources().size()) return cost;
    const SourceFile& f = diags_.sources().file(r.file);
    auto offset = [&](SourcePos p) -> size_t {
      if (p.line < 1 || static_cast<size_t>(p.line) > f.line_starts.size()) return f.text.size();
      return f.line_starts[static_cast<size_t>(p.line - 1)] + static_cast<size_t>(std::max(p.col, 1) - 1);
    };
    size_t b = offset(r.begin), e = offset(r.end);
    return e > b ? cost + (e - b) / 16 : cost;
  }

  // A big genome may use modules a lot, but instances may only add about as
  // much again as its own text: an exponential expansion passes any factor.
  size_t instance_budget() const {
    size_t bytes = 0;
    for (size_t i = 0; i < diags_.sources().size(); ++i) bytes += diags_.sources().file(static_cast<FileId>(i)).text.size();
    return std::max(kMaxInstanceItems, bytes / 16);
  }

  // The kind a module parameter takes: protein, tissue, number or bool.
  std::string param_kind(const ast::ModuleParam& p) {
    if (!p.type.empty()) return p.type;
    if (p.default_value && p.default_value->kind == ast::ExprKind::Bool) return "bool";
    return "number";
  }

  void check_module_params(const ast::Module& mod) {
    std::map<std::string, SourceRange> seen;
    for (const ast::ModuleParam& p : mod.params) {
      if (!p.type.empty() && p.type != "protein" && p.type != "tissue" && p.type != "number" && p.type != "bool") {
        std::string s = closest_name(p.type, {"protein", "tissue", "number", "bool"});
        diags_.error(p.type_range, "unknown parameter kind '" + p.type + "'; a module parameter is a protein, tissue, number or bool" +
                                       (s.empty() ? "" : "; did you mean '" + s + "'?"));
      }
      if (cell_vars().count(p.name))
        diags_.error(p.name_range, "'" + p.name + "' is a built-in cell variable and cannot be a module parameter");
      auto [it, fresh] = seen.emplace(p.name, p.name_range);
      if (!fresh) {
        size_t d = diags_.error(p.name_range, "duplicate module parameter '" + p.name + "'");
        diags_.note(d, it->second, "first declared here");
      }
    }
  }

  // Binds each parameter of `mod` in `inst` from the use's arguments (checked in
  // the using scope `env`) or the parameter's default (in the module's scope).
  void bind_arguments(Env* env, const ast::Use& use, const ast::Module& mod, Env* inst) {
    check_module_params(mod);
    std::vector<const ast::Arg*> bound(mod.params.size(), nullptr);
    size_t positional = 0;
    bool named_seen = false;
    for (const ast::Arg& a : use.args) {
      if (a.name.empty()) {
        if (named_seen) {
          diags_.error(a.value->range, "positional argument after a named one");
          continue;
        }
        if (positional >= mod.params.size()) {
          diags_.error(a.value->range, "too many arguments: module '" + mod.name + "' takes " +
                                           std::to_string(mod.params.size()));
          continue;
        }
        bound[positional++] = &a;
        continue;
      }
      named_seen = true;
      size_t k = 0;
      while (k < mod.params.size() && mod.params[k].name != a.name) ++k;
      if (k == mod.params.size()) {
        std::vector<std::string> names;
        for (const auto& p : mod.params) names.push_back(p.name);
        std::string s = closest_name(a.name, names);
        diags_.error(a.name_range, "module '" + mod.name + "' has no parameter '" + a.name + "'" +
                                       (s.empty() ? "" : "; did you mean '" + s + "'?"));
        continue;
      }
      if (bound[k]) {
        diags_.error(a.name_range, "parameter '" + a.name + "' is given twice");
        continue;
      }
      bound[k] = &a;
    }
    for (size_t k = 0; k < mod.params.size(); ++k) {
      const ast::ModuleParam& p = mod.params[k];
      std::string kind = param_kind(p);
      Symbol s = sym(SymKind::Value);
      if (bound[k]) {
        s = argument(env, *bound[k]->value, kind, p, mod);
      } else if (p.default_value) {
        s = argument(inst->parent, *p.default_value, kind, p, mod);
      } else {
        size_t d = diags_.error(use.range, "missing argument for parameter '" + p.name + "' of module '" + mod.name + "'");
        diags_.note(d, p.name_range, "parameter declared here");
        s.value = error_expr(use.range);
        if (kind == "protein" || kind == "tissue") s.kind = SymKind::Value;
      }
      s.def = p.name_range;
      s.module_param = true;
      inst->names[p.name] = s;
    }
  }

  Symbol argument(Env* env, const ast::Expr& e, const std::string& kind, const ast::ModuleParam& p,
                  const ast::Module& mod) {
    Symbol s = sym(SymKind::Value);
    if (kind == "protein" || kind == "tissue") {
      SymKind want = kind == "protein" ? SymKind::Protein : SymKind::Tissue;
      const Symbol* found = nullptr;
      Kinds kinds = {want};
      if (e.kind == ast::ExprKind::Name) found = lookup_path(env, e.name, kind.c_str(), nullptr, &kinds);
      if (found && found->kind == want) {
        s.kind = want;
        s.index = found->index;
        return s;
      }
      if (e.kind != ast::ExprKind::Name || (found && !poisoned(found))) {
        std::string got = found ? a_kind(found->kind) : "an expression";
        size_t d = diags_.error(e.range, "module argument of the wrong kind: parameter '" + p.name + "' of '" +
                                             mod.name + "' takes a " + kind + ", but this is " + got);
        diags_.note(d, p.name_range, "parameter declared here");
      }
      s.value = error_expr(e.range);
      return s;
    }
    Type want = kind == "bool" ? Type::Bool : Type::Number;
    s.value = check(e, env, Ctx::Const, want);
    if (!expect(s.value, want, "module parameter '" + p.name + "'")) s.value = error_expr(e.range);
    return s;
  }

  // Checks modules that nothing instantiates, with placeholder arguments, into
  // a scratch model: a library's errors are found without a user of it.
  void check_unused_modules() {
    for (size_t i = 0; i < all_modules_.size(); ++i) {
      auto [mod, env] = all_modules_[i];
      if (used_modules_.count(mod)) continue;
      used_modules_.insert(mod);
      model::Model* saved = model_;
      model_ = &scratch_;
      check_module_params(*mod);
      Env* inst = new_env(env, env->prefix + mod->name + ".", env->file, env->path);
      for (const ast::ModuleParam& p : mod->params) {
        std::string kind = param_kind(p);
        Symbol s = sym(SymKind::Value);
        if (kind == "protein") {
          s.kind = SymKind::Protein;
          s.index = static_cast<int32_t>(scratch_.proteins.size());
          scratch_.proteins.push_back({p.name, make_const(0, Type::Number, {}), make_const(0, Type::Number, {}), {}});
        } else if (kind == "tissue") {
          s.kind = SymKind::Tissue;
          s.index = static_cast<int32_t>(scratch_.tissues.size());
          scratch_.tissues.push_back({p.name, {}});
        } else {
          Type t = kind == "bool" ? Type::Bool : Type::Number;
          if (p.default_value) {
            Expr d = check(*p.default_value, env, Ctx::Const, t);
            expect(d, t, "module parameter '" + p.name + "'");
          }
          model::Param sp;
          sp.name = p.name;
          sp.type = t;
          s.value.op = Op::Param;
          s.value.type = t;
          s.value.index = static_cast<int32_t>(scratch_.params.size());
          scratch_.params.push_back(sp);
          param_work_[&scratch_].push_back({nullptr, env, 2});
        }
        s.def = p.name_range;
        s.module_param = true;
        inst->names[p.name] = s;
      }
      instantiating_.push_back(mod);
      elaborate(inst, mod->body, Where::ModuleBody);
      instantiating_.pop_back();
      model_ = saved;
    }
  }

  // --- name lookup ---
  const Symbol* find(Env* env, const std::string& name) {
    for (Env* e = env; e; e = e->parent) {
      auto it = e->names.find(name);
      if (it != e->names.end()) return &it->second;
    }
    return nullptr;
  }

  using Kinds = std::vector<SymKind>;
  static bool kind_in(SymKind k, const Kinds* kinds) {
    return !kinds || kinds->empty() || std::find(kinds->begin(), kinds->end(), k) != kinds->end();
  }

  // Names visible from `env` (of the given kinds only, when given): the
  // candidates for "did you mean".
  std::vector<std::string> visible_names(Env* env, bool with_cell_vars, const Kinds* kinds = nullptr) {
    std::vector<std::string> v;
    if (suggest_work_ >= kMaxSuggestWork) return v;  // no more suggestions (see suggest)
    for (Env* e = env; e; e = e->parent) suggest_work_ += e->names.size();
    for (Env* e = env; e; e = e->parent)
      for (const auto& [n, sym] : e->names)
        if (kind_in(sym.kind, kinds)) v.push_back(n);
    if (with_cell_vars)
      for (const auto& [n, _] : cell_vars()) v.push_back(n);
    return v;
  }

  static size_t node_count(const Expr& e) {
    size_t n = 1;
    for (const Expr& k : e.kids) n += node_count(k);
    return n;
  }

  // A module argument is copied into every use of its parameter, and an
  // argument built from arguments can double at every level of modules.
  bool value_budget(const Expr& e, SourceRange r) {
    if (values_capped_) return false;
    value_nodes_ += node_count(e);
    if (value_nodes_ <= kMaxValueNodes) return true;
    diags_.error(r, "module arguments expand to more than " + std::to_string(kMaxValueNodes) +
                        " operations once substituted (arguments built from arguments, level after level)");
    values_capped_ = true;
    return false;
  }

  std::string suggest(const std::string& name, const std::vector<std::string>& cands) {
    // Past the budget, no more suggestions: a flood of unknown names in a huge
    // genome would otherwise compare every visible name for each of them.
    if (suggest_work_ >= kMaxSuggestWork) return "";
    suggest_work_ += cands.size();
    // Only names of about the same length can be close enough (what
    // closest_name accepts), and a very long name gets no suggestion: edit
    // distance is quadratic (a 10^6-character name once took minutes).
    if (name.size() > 64) return "";
    size_t allowed = std::max<size_t>(1, name.size() / 3);
    std::vector<std::string> near;
    for (const std::string& c : cands)
      if (c.size() + allowed >= name.size() && c.size() <= name.size() + allowed) near.push_back(c);
    const std::vector<std::string>& cands_near = near;
    std::string s = closest_name(name, cands_near);
    if (s.empty()) {
      // Two swapped neighbouring letters (Lihgt, raet) count as one typo.
      for (const std::string& c : cands_near) {
        if (c.size() != name.size() || c == name || name.size() < 3) continue;
        size_t i = 0;
        while (i < c.size() && c[i] == name[i]) ++i;
        if (i + 1 < c.size() && c[i] == name[i + 1] && c[i + 1] == name[i] &&
            c.compare(i + 2, std::string::npos, name, i + 2, std::string::npos) == 0) {
          s = c;
          break;
        }
      }
    }
    return s.empty() ? "" : "; did you mean '" + s + "'?";
  }

  // Resolves a whole qualified name to a symbol (through namespaces and
  // instances), reporting failures. `what` names the expected kind for messages.
  // `kinds`, when given, are the kinds wanted: suggestions are only of those.
  const Symbol* lookup_path(Env* env, const ast::QualName& q, const char* what, size_t* consumed = nullptr,
                            const Kinds* kinds = nullptr) {
    const Symbol* s = find(env, q.parts[0]);
    if (!s) {
      std::string hint;
      if (q.parts.size() == 1) hint = suggest(q.parts[0], visible_names(env, false, kinds));
      if (hint.empty()) {  // perhaps the first part is a misspelt namespace or instance
        Kinds scopes = {SymKind::Namespace, SymKind::Instance};
        if (q.parts.size() > 1) hint = suggest(q.parts[0], visible_names(env, false, &scopes));
      }
      diags_.error(q.range, std::string("unknown ") + what + " '" + q.parts[0] + "'" + hint);
      return nullptr;
    }
    size_t i = 1;
    std::string so_far = q.parts[0];
    while (i < q.parts.size() && (s->kind == SymKind::Namespace || s->kind == SymKind::Instance)) {
      if (s->kind == SymKind::Instance) force_instance(const_cast<Symbol&>(*s));
      Env* ns = s->ns;
      if (!ns) return nullptr;  // the instance failed; already reported
      auto it = ns->names.find(q.parts[i]);
      if (it == ns->names.end()) {
        std::vector<std::string> cands;
        if (suggest_work_ < kMaxSuggestWork)  // no more suggestions past the budget (see suggest)
        for (const auto& [n, sym] : ns->names)
          if (i + 1 < q.parts.size() || kind_in(sym.kind, kinds)) cands.push_back(n);
        diags_.error(q.range, "'" + so_far + "' has no member '" + q.parts[i] + "'" + suggest(q.parts[i], cands));
        return nullptr;
      }
      so_far += "." + q.parts[i];
      s = &it->second;
      ++i;
    }
    if (consumed) {
      *consumed = i;
    } else if (i < q.parts.size()) {
      diags_.error(q.range, "'" + so_far + "' is " + a_kind(s->kind) + " and has no member '" + q.parts[i] + "'");
      return nullptr;
    }
    return s;
  }

  // A name used as a target (produce X, become T, set s, grad(P), tissue T).
  const Symbol* target(Env* env, const ast::QualName& q, std::initializer_list<SymKind> kinds, const char* what) {
    Kinds wanted(kinds);
    const Symbol* s = lookup_path(env, q, what, nullptr, &wanted);
    if (!s || poisoned(s)) return nullptr;
    for (SymKind k : kinds)
      if (s->kind == k) return s;
    size_t d = diags_.error(q.range, "'" + q.str() + "' is " + a_kind(s->kind) + ", not a " + what);
    if (s->def.valid()) diags_.note(d, s->def, "'" + q.str() + "' is defined here");
    return nullptr;
  }

  // --- items ---
  void check_item(Env* env, const ast::Item& it) {
    switch (it.kind) {
      case ast::ItemKind::Param: {
        auto f = env->names.find(it.name);
        if (f != env->names.end() && f->second.kind == SymKind::Param) ensure_param(f->second.model, f->second.index);
        break;
      }
      case ast::ItemKind::Protein: check_protein(env, ast::as<ast::Protein>(it)); break;
      case ast::ItemKind::State: {
        int32_t idx = index_of(env, it.name, SymKind::State);
        Expr init = check(*ast::as<ast::State>(it).value, env, Ctx::Const, Type::Number);
        expect(init, Type::Number, "a state's initial value");
        if (idx >= 0) model_->states[static_cast<size_t>(idx)].init = std::move(init);
        break;
      }
      case ast::ItemKind::Field: {
        int32_t idx = index_of(env, it.name, SymKind::Field);
        if (idx >= 0 && model_ == &result_) field_names_[idx] = it.name_range;
        current_field_ = idx;
        Expr v = check(*ast::as<ast::Field>(it).value, env, Ctx::Field, Type::Number);
        current_field_ = -1;
        expect(v, Type::Number, "a field");
        if (idx >= 0) model_->fields[static_cast<size_t>(idx)].value = std::move(v);
        break;
      }
      case ast::ItemKind::Gene: check_gene(env, ast::as<ast::Gene>(it)); break;
      default: break;  // imports, modules, uses were handled while declaring
    }
  }

  int32_t index_of(Env* env, const std::string& name, SymKind k) {
    auto f = env->names.find(name);
    return f != env->names.end() && f->second.kind == k ? f->second.index : -1;
  }

  // Evaluates param `idx` of model `m` (once; params may refer to each other).
  void ensure_param(model::Model* m, int32_t idx) {
    if (!m) return;
    model::Model* saved = model_;
    model_ = m;
    ensure_param_here(idx);
    model_ = saved;
  }

  void ensure_param_here(int32_t idx) {
    auto& work = param_work_[model_];
    if (idx < 0 || static_cast<size_t>(idx) >= work.size()) return;
    ParamWork& w = work[static_cast<size_t>(idx)];
    if (w.state == 2) return;
    model::Param& out = model_->params[static_cast<size_t>(idx)];
    if (w.state == 1) {
      auto at = std::find(param_stack_.begin(), param_stack_.end(), std::pair<const model::Model*, int32_t>(model_, idx));
      std::vector<std::string> names;
      for (auto k = at; k != param_stack_.end(); ++k) names.push_back(model_->params[static_cast<size_t>(k->second)].name);
      if (at == param_stack_.end() || at + 1 == param_stack_.end())
        diags_.error(w.decl->name_range, "param '" + w.decl->name + "' depends on itself");
      else
        diags_.error(w.decl->name_range, "params depend on each other in a cycle: " + cycle_text(names, "params"));
      out.type = Type::Error;
      w.state = 2;
      return;
    }
    if (param_depth_ >= kMaxParamDepth) {
      diags_.error(w.decl->name_range, "param '" + w.decl->name + "' ends a chain of more than " +
                                           std::to_string(kMaxParamDepth) +
                                           " params that each depend on the next; sdsc cannot evaluate chains that long");
      out.type = Type::Error;
      w.state = 2;
      return;
    }
    w.state = 1;
    Depth depth(param_depth_);
    param_stack_.push_back({model_, idx});
    const ast::Param& p = *w.decl;
    Env* env = w.env;
    Expr v = check(*p.value, env, Ctx::Const, Type::Error);
    if (v.type == Type::Vec) {
      diags_.error(p.value->range, "a param is a number or a bool, not a vec");
      v.type = Type::Error;
    }
    model::Param& o = model_->params[static_cast<size_t>(idx)];
    o.type = v.type;
    if (v.type != Type::Error) {
      o.value = eval_const(v);
      if (!std::isfinite(o.value)) diags_.error(p.value->range, "param '" + p.name + "' is not a finite number");
    }
    if (p.lo) {
      Expr lo = check(*p.lo, env, Ctx::Const, Type::Number), hi = check(*p.hi, env, Ctx::Const, Type::Number);
      bool ok = expect(lo, Type::Number, "a range bound") & expect(hi, Type::Number, "a range bound");
      if (v.type == Type::Bool) {
        diags_.error(p.lo->range, "a bool param cannot have a range");
      } else if (ok && v.type == Type::Number) {
        o.has_range = true;
        o.lo = eval_const(lo);
        o.hi = eval_const(hi);
        if (!(o.lo <= o.hi))
          diags_.error(SourceRange{p.lo->range.file, p.lo->range.begin, p.hi->range.end},
                       "empty range: the lower bound is above the upper bound");
        else if (!(o.value >= o.lo && o.value <= o.hi))
          diags_.error(p.value->range, "param '" + p.name + "' = " + num(o.value) + " is outside its range [" +
                                           num(o.lo) + ", " + num(o.hi) + "]");
      }
    }
    // Not `w`: checking the value may have elaborated module instances, which
    // grows param_work_ (and the model's params) and moves their elements.
    param_work_[model_][static_cast<size_t>(idx)].state = 2;
    param_stack_.pop_back();
  }

  static std::string num(double v) { return ast::format_number(v); }

  // Only the params `e` reads are filled in: copying every param's value per
  // call made checking quadratic in the number of params.
  double eval_const(const Expr& e) {
    const_params_.resize(model_->params.size());
    fill_const_params(e);
    return model::eval_const(e, const_params_);
  }
  void fill_const_params(const Expr& e) {
    if (e.op == Op::Param && e.index >= 0 && static_cast<size_t>(e.index) < const_params_.size())
      const_params_[static_cast<size_t>(e.index)] = model_->params[static_cast<size_t>(e.index)].value;
    for (const Expr& k : e.kids) fill_const_params(k);
  }
  std::vector<double> const_params_;

  void check_protein(Env* env, const ast::Protein& p) {
    int32_t idx = index_of(env, p.name, SymKind::Protein);
    Expr diffusion = make_const(0, Type::Number, p.range), decay = make_const(0, Type::Number, p.range);
    std::map<std::string, SourceRange> seen;
    for (const ast::Setting& s : p.settings) {
      if (s.key != "diffusion" && s.key != "decay") {
        diags_.error(s.key_range, "unknown protein setting '" + s.key + "'; a protein has 'diffusion' and 'decay'" +
                                      suggest(s.key, {"diffusion", "decay"}));
        check(*s.value, env, Ctx::Const, Type::Number);
        continue;
      }
      if (!first_setting(seen, s)) continue;
      Expr v = check(*s.value, env, Ctx::Const, Type::Number);
      if (expect(v, Type::Number, "'" + s.key + "'")) {
        double val = eval_const(v);
        if (!(val >= 0) || !std::isfinite(val))
          diags_.error(s.value->range, "'" + s.key + "' must be a finite number >= 0, not " + num(val));
      }
      (s.key == "diffusion" ? diffusion : decay) = std::move(v);
    }
    if (idx >= 0) {
      model_->proteins[static_cast<size_t>(idx)].diffusion = std::move(diffusion);
      model_->proteins[static_cast<size_t>(idx)].decay = std::move(decay);
    }
  }

  bool first_setting(std::map<std::string, SourceRange>& seen, const ast::Setting& s) {
    auto [it, fresh] = seen.emplace(s.key, s.key_range);
    if (fresh) return true;
    size_t d = diags_.error(s.key_range, "'" + s.key + "' is set twice");
    diags_.note(d, it->second, "first set here");
    return false;
  }

  void check_gene(Env* env, const ast::Gene& g) {
    int32_t idx = index_of(env, g.name, SymKind::Gene);
    model::Gene out;
    const ast::GeneStmt* activation = nullptr;
    for (const ast::GeneStmt& s : g.stmts) {
      if (s.kind == ast::GeneStmtKind::Action) {
        if (auto a = check_action(env, s.action)) out.actions.push_back(std::move(*a));
        continue;
      }
      bool is_when = s.kind == ast::GeneStmtKind::When;
      Type want = is_when ? Type::Bool : Type::Number;
      Expr e = check(*s.expr, env, Ctx::Gene, want);
      expect(e, want, is_when ? "'when' (a condition)" : "'activity' (a number, clamped to [0, 1])");
      if (activation) {
        size_t d = diags_.error(s.range, "gene '" + g.name + "' already has " +
                                             (activation->kind == ast::GeneStmtKind::When ? "a 'when'" : "an 'activity'") +
                                             "; a gene has at most one 'when' or 'activity'");
        diags_.note(d, activation->range, "the first one is here");
        continue;
      }
      activation = &s;
      out.activation = is_when ? model::Activation::When : model::Activation::Activity;
      out.condition = std::move(e);
    }
    const ast::Action* first_divide = nullptr;
    for (const ast::GeneStmt& s : g.stmts) {
      if (s.kind != ast::GeneStmtKind::Action || s.action.kind != ast::ActionKind::Divide) continue;
      if (!first_divide) {
        first_divide = &s.action;
        continue;
      }
      size_t d = diags_.error(s.action.range, "gene '" + g.name + "' divides twice; a gene has at most one 'divide'");
      diags_.note(d, first_divide->range, "the first 'divide' is here");
    }
    if (idx >= 0) {
      out.name = model_->genes[static_cast<size_t>(idx)].name;
      out.range = g.range;
      model_->genes[static_cast<size_t>(idx)] = std::move(out);
    }
  }

  std::optional<model::Action> check_action(Env* env, const ast::Action& a) {
    model::Action out;
    out.range = a.range;
    bool ok = true;
    switch (a.kind) {
      case ast::ActionKind::Produce:
      case ast::ActionKind::Consume: {
        out.kind = a.kind == ast::ActionKind::Produce ? model::ActionKind::Produce : model::ActionKind::Consume;
        const Symbol* p = target(env, a.target, {SymKind::Protein}, "protein");
        ok = p != nullptr;
        if (p) out.target = p->index;
        out.value = check(*a.value, env, Ctx::Gene, Type::Number);
        ok &= expect(out.value, Type::Number, "a rate");
        break;
      }
      case ast::ActionKind::Grow:
        out.kind = model::ActionKind::Grow;
        out.value = check(*a.value, env, Ctx::Gene, Type::Number);
        ok = expect(out.value, Type::Number, "a growth rate");
        break;
      case ast::ActionKind::Die: out.kind = model::ActionKind::Die; break;
      case ast::ActionKind::Divide:
      case ast::ActionKind::Move:
        out.kind = a.kind == ast::ActionKind::Divide ? model::ActionKind::Divide : model::ActionKind::Move;
        out.dir = static_cast<model::DirKind>(a.dir);
        if (a.direction) {
          out.direction = check(*a.direction, env, Ctx::Gene, Type::Vec);
          ok = expect(out.direction, Type::Vec, a.dir == ast::DirKind::Along ? "a direction" : "a point");
        }
        if (out.kind == model::ActionKind::Move) {
          if (a.speed) {
            out.speed = check(*a.speed, env, Ctx::Gene, Type::Number);
            ok &= expect(out.speed, Type::Number, "a speed");
          } else {
            out.speed = make_const(1, Type::Number, a.range);
          }
        }
        break;
      case ast::ActionKind::Become: {
        out.kind = model::ActionKind::Become;
        const Symbol* t = target(env, a.target, {SymKind::Tissue}, "tissue");
        ok = t != nullptr;
        if (t) out.target = t->index;
        break;
      }
      case ast::ActionKind::Set: {
        out.kind = model::ActionKind::Set;
        ok = set_target(env, a.target, out.target, out.set_target);
        out.value = check(*a.value, env, Ctx::Gene, Type::Number);
        ok &= expect(out.value, Type::Number, "a value to set");
        break;
      }
    }
    if (!ok) return std::nullopt;
    return out;
  }

  bool set_target(Env* env, const ast::QualName& q, int32_t& index, model::SetTarget& kind) {
    Kinds kinds = {SymKind::State, SymKind::Protein};
    const Symbol* s = lookup_path(env, q, "state or protein", nullptr, &kinds);
    if (!s || poisoned(s)) return false;
    if (s->kind == SymKind::State || s->kind == SymKind::Protein) {
      index = s->index;
      kind = s->kind == SymKind::State ? model::SetTarget::State : model::SetTarget::Protein;
      return true;
    }
    size_t d = diags_.error(q.range, "cannot set '" + q.str() + "': it is " + a_kind(s->kind) +
                                         "; only states and proteins can be set");
    if (s->def.valid()) diags_.note(d, s->def, "'" + q.str() + "' is defined here");
    return false;
  }

  // --- world and embryo ---
  void check_world_and_embryo(const ast::File& main) {
    (void)main;
    Env* env = main_env_;
    if (!world_ && !embryo_) return;
    if (!world_ || !embryo_) {
      const ast::Item* have = world_ ? static_cast<const ast::Item*>(world_) : embryo_;
      diags_.error(have->name_range, std::string("a runnable genome needs both 'world' and 'embryo'; this file has no '") +
                                         (world_ ? "embryo" : "world") + "' block");
    }
    model_->runnable = world_ && embryo_;
    if (world_) check_world(env, *world_);
    if (embryo_) check_embryo(env, *embryo_);
  }

  void check_world(Env* env, const ast::World& w) {
    static const std::vector<std::string> keys = {"dimensions", "dt", "steps", "seed", "spring",
                                                  "volume", "damping", "collisions", "max_cells"};
    std::map<std::string, SourceRange> seen;
    model::World& out = model_->world;
    out.dimensions = dims_ ? dims_ : 2;
    for (const ast::Setting& s : w.settings) {
      if (std::find(keys.begin(), keys.end(), s.key) == keys.end()) {
        std::string hint = suggest(s.key, keys);
        if (hint.empty()) hint = "; the world settings are " + join(keys, "and");
        diags_.error(s.key_range, "unknown world setting '" + s.key + "'" + hint);
        check(*s.value, env, Ctx::Const, Type::Error);
        continue;
      }
      if (!first_setting(seen, s)) continue;
      Type want = s.key == "collisions" ? Type::Bool : Type::Number;
      Expr e = check(*s.value, env, Ctx::Const, want);
      if (!expect(e, want, "world." + s.key)) continue;
      double v = eval_const(e);
      auto bad = [&](const std::string& why) {
        diags_.error(s.value->range, "world." + s.key + " = " + num(v) + " is invalid: " + why);
      };
      bool integral = std::isfinite(v) && std::floor(v) == v;
      if (s.key == "dimensions") {
        if (v != 2 && v != 3) bad("it must be 2 or 3");
        else if (s.value->kind != ast::ExprKind::Number) bad("it must be written as the number 2 or 3");
      } else if (s.key == "dt") {
        if (!(v > 0) || !std::isfinite(v)) bad("it must be > 0");
        else out.dt = v;
      } else if (s.key == "steps" || s.key == "seed" || s.key == "max_cells") {
        double lo = s.key == "max_cells" ? 1 : 0;
        if (!integral || v < lo) bad(std::string("it must be a whole number >= ") + num(lo));
        else if (v > 9.2e18) bad("it is too large (at most 9.2e18)");
        else if (s.key == "steps") out.steps = static_cast<int64_t>(v);
        else if (s.key == "seed") out.seed = static_cast<uint64_t>(v);
        else out.max_cells = static_cast<int64_t>(v);
      } else if (s.key == "collisions") {
        out.collisions = v != 0;
      } else {
        if (!(v >= 0) || !std::isfinite(v)) bad("it must be a finite number >= 0");
        else (s.key == "spring" ? out.spring : s.key == "volume" ? out.volume : out.damping) = v;
      }
    }
  }

  void check_embryo(Env* env, const ast::Embryo& e) {
    const ast::EmbryoStmt* shape = nullptr;
    bool misspelt_shape = false;
    for (const ast::EmbryoStmt& s : e.stmts) {
      switch (s.kind) {
        case ast::EmbryoStmtKind::Assign:
          if (s.key != "shape") {
            std::string hint = suggest(s.key, {"shape"});
            diags_.error(s.key_range, "unknown embryo setting '" + s.key + "'; the embryo has 'shape = ...'" + hint);
            misspelt_shape |= !hint.empty();
            break;
          }
          if (shape) {
            size_t d = diags_.error(s.key_range, "the embryo's shape is set twice");
            diags_.note(d, shape->key_range, "first set here");
            break;
          }
          shape = &s;
          check_shape(env, *s.value);
          break;
        case ast::EmbryoStmtKind::Tissue: {
          model::EmbryoRule r;
          r.kind = model::EmbryoRuleKind::Tissue;
          r.range = s.range;
          const Symbol* t = target(env, s.target, {SymKind::Tissue}, "tissue");
          if (t) r.target = t->index;
          r.where = where_clause(env, s);
          if (t && r.where.type != Type::Error) model_->embryo.push_back(std::move(r));
          break;
        }
        case ast::EmbryoStmtKind::Set: {
          model::EmbryoRule r;
          r.range = s.range;
          model::SetTarget k = model::SetTarget::State;
          bool ok = set_target(env, s.target, r.target, k);
          r.kind = k == model::SetTarget::State ? model::EmbryoRuleKind::SetState : model::EmbryoRuleKind::SetProtein;
          r.value = check(*s.value, env, Ctx::Embryo, Type::Number);
          ok &= expect(r.value, Type::Number, "a value to set");
          r.where = where_clause(env, s);
          if (ok && r.where.type != Type::Error) model_->embryo.push_back(std::move(r));
          break;
        }
      }
    }
    if (!shape && !misspelt_shape)
      diags_.error(e.name_range, std::string("the embryo has no shape; add for example 'shape = ") +
                                     (dims_ == 3 ? "sphere(radius = 5, cells = 1000);'" : "disk(radius = 10, cells = 400);'"));
  }

  Expr where_clause(Env* env, const ast::EmbryoStmt& s) {
    if (!s.where) return make_const(1, Type::Bool, s.range);
    Expr w = check(*s.where, env, Ctx::Embryo, Type::Bool);
    expect(w, Type::Bool, "'where' (a condition)");
    return w;
  }

  void check_shape(Env* env, const ast::Expr& e) {
    if (e.kind != ast::ExprKind::Call || !shapes().count(e.text)) {
      std::string hint = e.kind == ast::ExprKind::Call ? suggest(e.text, keys_of(shapes())) : "";
      diags_.error(e.kind == ast::ExprKind::Call ? e.text_range : e.range,
                   "the embryo's shape must be one of disk, ellipse, rect, sphere, ellipsoid, box or mesh" + hint);
      return;
    }
    const ShapeInfo& info = shapes().at(e.text);
    model::Shape& out = model_->shape;
    out.kind = info.kind;
    out.range = e.range;
    int dims = dims_ ? dims_ : 2;
    if (info.dims && info.dims != dims && !dims_invalid_) {
      std::string alt = dims == 3 ? "sphere, ellipsoid, box or mesh" : "disk, ellipse, rect or mesh";
      diags_.error(e.text_range, "'" + e.text + "' is a " + std::to_string(info.dims) + "D shape, but world.dimensions is " +
                                     std::to_string(dims) + "; use " + alt);
    }
    std::vector<std::string> names = info.args;
    names.push_back("cells");
    std::vector<const ast::Arg*> got(names.size(), nullptr);
    size_t pos = 0;
    bool named_seen = false;
    for (const ast::Arg& a : e.args) {
      size_t k = pos;
      if (a.name.empty() && named_seen) {
        diags_.error(a.value->range, "positional argument after a named one; name it, e.g. '" +
                                         (pos < names.size() ? names[pos] : names.back()) + " = ...'");
        continue;
      }
      if (!a.name.empty()) {
        named_seen = true;
        k = std::find(names.begin(), names.end(), a.name) - names.begin();
        if (k == names.size()) {
          diags_.error(a.name_range, "'" + e.text + "' has no argument '" + a.name + "'; it takes " + join(names, "and") +
                                         suggest(a.name, names));
          continue;
        }
      } else if (pos >= names.size()) {
        diags_.error(a.value->range, "too many arguments to '" + e.text + "'; it takes " + join(names, "and"));
        continue;
      } else {
        ++pos;
      }
      if (got[k]) {
        diags_.error(a.value->range, "argument '" + names[k] + "' of '" + e.text + "' is given twice");
        continue;
      }
      got[k] = &a;
    }
    double vals[3] = {0, 0, 0};
    for (size_t k = 0; k < names.size(); ++k) {
      bool is_cells = names[k] == "cells";
      if (!got[k]) {
        if (!is_cells) diags_.error(e.range, "'" + e.text + "' needs the argument '" + names[k] + "'");
        continue;
      }
      const ast::Expr& v = *got[k]->value;
      if (names[k] == "file") {
        if (v.kind != ast::ExprKind::String) {
          diags_.error(v.range, "mesh(...) takes a file name in quotes, e.g. mesh(\"outline.obj\")");
          continue;
        }
        fs::path p(v.text);
        if (p.is_relative()) p = fs::path(diags_.sources().file(v.range.file).path).parent_path() / p;
        std::error_code ec;
        if (!fs::is_regular_file(p, ec)) diags_.error(v.range, "mesh file '" + v.text + "' not found (looked at " + p.string() + ")");
        out.mesh_path = p.lexically_normal().string();
        continue;
      }
      Expr x = check(v, env, Ctx::Const, Type::Number);
      if (!expect(x, Type::Number, "'" + names[k] + "'")) continue;
      double d = eval_const(x);
      if (is_cells) out.cells_expr = x;
      else if (k < 3) out.size_expr[k] = x;
      if (is_cells) {
        if (!(d >= 1) || std::floor(d) != d)
          diags_.error(v.range, "'cells' must be a whole number >= 1, not " + num(d));
        else if (d > 1e9)
          diags_.error(v.range, "'cells' = " + num(d) + " is too many (at most 1000000000)");
        else out.cells = static_cast<int64_t>(d);
      } else if (!(d > 0) || !std::isfinite(d)) {
        diags_.error(v.range, "'" + names[k] + "' must be > 0, not " + num(d));
      } else if (k < 3) {
        vals[k] = d;
      }
    }
    out.a = vals[0];
    out.b = vals[1];
    out.c = vals[2];
    if (out.cells == 0) {
      out.cells = dims == 3 ? 1000 : 400;
      out.cells_expr = Expr{};
      out.cells_expr.value = static_cast<double>(out.cells);
    }
  }

  // "a, b, c" or, with a conjunction, "a, b and c".
  static std::string join(const std::vector<std::string>& v, const std::string& last = "") {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i)
      s += (i == 0 ? "" : !last.empty() && i + 1 == v.size() ? " " + last + " " : ", ") + v[i];
    return s;
  }

  // "a -> b -> c -> a"; a long cycle shows its ends and its length.
  static std::string cycle_text(const std::vector<std::string>& names, const char* what) {
    std::string s;
    size_t n = names.size();
    for (size_t k = 0; k < n; ++k) {
      if (n > 12 && k == 6) {
        s += "... -> ";
        k = n - 4;
      }
      s += names[k] + " -> ";
    }
    s += names.front();
    if (n > 12) s += " (" + std::to_string(n) + " " + what + ")";
    return s;
  }

  // Every cycle among fields, each reported once at the name of the field
  // where it was entered, naming the chain.
  void check_field_cycles() {
    std::map<int32_t, int> color;  // 0 new, 1 on the stack, 2 done
    std::vector<int32_t> stack;
    std::set<int32_t> reported;
    auto name = [&](int32_t f) { return result_.fields[static_cast<size_t>(f)].name; };
    std::function<void(int32_t)> visit = [&](int32_t f) {
      color[f] = 1;
      stack.push_back(f);
      for (int32_t g : field_deps_[f]) {
        if (color[g] == 1) {
          size_t at = static_cast<size_t>(std::find(stack.begin(), stack.end(), g) - stack.begin());
          bool fresh = true;
          for (size_t k = at; k < stack.size(); ++k) fresh &= !reported.count(stack[k]);
          if (!fresh) continue;
          for (size_t k = at; k < stack.size(); ++k) reported.insert(stack[k]);
          auto site = field_names_.find(g);
          SourceRange r = site != field_names_.end() ? site->second : result_.fields[static_cast<size_t>(g)].range;
          if (at + 1 == stack.size()) {
            diags_.error(r, "field '" + name(g) + "' depends on itself");
          } else {
            std::vector<std::string> names;
            for (size_t k = at; k < stack.size(); ++k) names.push_back(name(stack[k]));
            diags_.error(r, "fields depend on each other in a cycle: " + cycle_text(names, "fields"));
          }
        } else if (color[g] == 0) {
          visit(g);
        }
      }
      stack.pop_back();
      color[f] = 2;
    };
    for (const auto& [f, _] : field_deps_)
      if (color[f] == 0) visit(f);
  }

  // --- expressions ---
  bool expect(const Expr& e, Type want, const std::string& what) {
    if (e.type == Type::Error || want == Type::Error) return e.type != Type::Error;
    if (e.type == want) return true;
    std::string hint;
    if (want == Type::Bool && e.type == Type::Number) hint = "; compare it, e.g. '... > 0.5'";
    diags_.error(e.range, "type mismatch: " + what + " must be a " + model::to_string(want) + ", but this is a " +
                              model::to_string(e.type) + hint);
    return false;
  }

  Expr check(const ast::Expr& e, Env* env, Ctx ctx, Type hint) {
    switch (e.kind) {
      case ast::ExprKind::Number:
        if (!std::isfinite(e.number)) {
          diags_.error(e.range, "number too large (the largest is about 1.8e308)");
          return error_expr(e.range);
        }
        return make_const(e.number, Type::Number, e.range);
      case ast::ExprKind::Bool: return make_const(e.boolean ? 1 : 0, Type::Bool, e.range);
      case ast::ExprKind::String:
        diags_.error(e.range, "a string is only allowed in 'import' and 'mesh(...)'");
        return error_expr(e.range);
      case ast::ExprKind::Name: return name(e, env, ctx, hint);
      case ast::ExprKind::Is: {
        if (ctx != Ctx::Gene) {
          diags_.error(e.range, std::string("'is' cannot be used in ") + ctx_name(ctx));
          return error_expr(e.range);
        }
        const Symbol* t = target(env, e.name, {SymKind::Tissue}, "tissue");
        if (!t) return error_expr(e.range);
        Expr out;
        out.op = Op::IsTissue;
        out.type = Type::Bool;
        out.index = t->index;
        out.range = e.range;
        return out;
      }
      case ast::ExprKind::Member: {
        Expr base = check(*e.kids[0], env, ctx, Type::Vec);
        return component(std::move(base), e.text, e.text_range, e.range);
      }
      case ast::ExprKind::Call: return call(e, env, ctx);
      case ast::ExprKind::Vec: {
        Expr out;
        out.op = Op::Vec;
        out.type = Type::Vec;
        out.range = e.range;
        bool ok = true;
        for (const auto& k : e.kids) {
          out.kids.push_back(check(*k, env, ctx, Type::Number));
          ok &= expect(out.kids.back(), Type::Number, "a vector component");
        }
        if (e.kids.size() == 3 && dims_ == 2 && !dims_invalid_) {
          diags_.error(e.range, "a 3-component vector in a 2D world (world.dimensions = 2); write (x, y)");
          ok = false;
        } else if (e.kids.size() == 3 && dims_ == 0) {
          // A library is checked for both dimensions of use: this only works in 3D.
          diags_.warning(e.range, "a 3-component vector: this library can only be used by a 3D genome "
                                  "(in a 2D world it is an error)");
        }
        if (!ok) out.type = Type::Error;
        return out;
      }
      case ast::ExprKind::Unary: {
        bool is_not = e.unop == ast::UnOp::Not;
        Expr x = check(*e.kids[0], env, ctx, is_not ? Type::Bool : Type::Number);
        Expr out;
        out.op = is_not ? Op::Not : Op::Neg;
        out.range = e.range;
        if (is_not) {
          out.type = expect(x, Type::Bool, "the operand of 'not'") ? Type::Bool : Type::Error;
        } else if (x.type == Type::Number || x.type == Type::Vec) {
          out.type = x.type;
        } else {
          if (x.type != Type::Error) expect(x, Type::Number, "the operand of '-'");
          out.type = Type::Error;
        }
        out.kids.push_back(std::move(x));
        return out;
      }
      case ast::ExprKind::Binary: return binary(e, env, ctx);
      case ast::ExprKind::In: {
        Expr out;
        out.op = Op::In;
        out.range = e.range;
        bool ok = true;
        const char* what[] = {"the value tested by 'in'", "the interval's lower bound", "the interval's upper bound"};
        for (int i = 0; i < 3; ++i) {
          out.kids.push_back(check(*e.kids[static_cast<size_t>(i)], env, ctx, Type::Number));
          ok &= expect(out.kids.back(), Type::Number, what[i]);
        }
        out.type = ok ? Type::Bool : Type::Error;
        return out;
      }
    }
    return error_expr(e.range);
  }

  Expr component(Expr base, const std::string& c, SourceRange crange, SourceRange whole) {
    if (base.type == Type::Error) return error_expr(whole);
    if (base.type != Type::Vec) {
      diags_.error(crange, "'." + c + "' needs a vec, but this is a " + std::string(model::to_string(base.type)));
      return error_expr(whole);
    }
    if (c != "x" && c != "y" && c != "z") {
      diags_.error(crange, "unknown vector component '." + c + "'; use .x, .y or .z");
      return error_expr(whole);
    }
    Expr out;
    out.op = Op::Component;
    out.type = Type::Number;
    out.range = whole;
    out.component = c == "x" ? 0 : c == "y" ? 1 : 2;
    out.kids.push_back(std::move(base));
    return out;
  }

  Expr name(const ast::Expr& e, Env* env, Ctx ctx, Type hint) {
    const ast::QualName& q = e.name;
    Expr out;
    out.range = e.range;
    size_t used = 1;
    const Symbol* s = find(env, q.parts[0]);
    if (!s) {
      auto cv = cell_vars().find(q.parts[0]);
      if (cv == cell_vars().end()) {
        std::string what = hint == Type::Bool ? "name" : "name";
        diags_.error(q.range, "unknown " + what + " '" + q.parts[0] + "'" + suggest(q.parts[0], visible_names(env, true)));
        return error_expr(e.range);
      }
      if (!cell_var_allowed(cv->second, ctx)) {
        diags_.error(q.range, "'" + q.parts[0] + "' cannot be used in " + ctx_name(ctx) + allowed_in(ctx));
        return error_expr(e.range);
      }
      out.op = Op::Cell;
      out.cell = cv->second;
      out.type = cell_var_type(cv->second);
    } else {
      s = lookup_path(env, q, "name", &used);
      if (!s) return error_expr(e.range);
      std::string shown;
      for (size_t i = 0; i < used; ++i) shown += (i ? "." : "") + q.parts[i];
      if (!value_of(*s, shown, e.range, ctx, hint, out)) return error_expr(e.range);
    }
    for (size_t i = used; i < q.parts.size(); ++i) {
      if (out.type != Type::Vec && out.type != Type::Error) {
        std::string base;
        for (size_t k = 0; k < i; ++k) base += (k ? "." : "") + q.parts[k];
        const std::string& part = q.parts[i];
        if (part == "x" || part == "y" || part == "z")
          diags_.error(q.range, "'." + part + "' needs a vec, but '" + base + "' is a " + model::to_string(out.type));
        else
          diags_.error(q.range, "'" + base + "' is " + (s && i == used ? a_kind(s->kind) : std::string("a ") + model::to_string(out.type)) +
                                    " and has no member '" + part + "'");
        return error_expr(e.range);
      }
      SourceRange whole = e.range;
      out = component(std::move(out), q.parts[i], q.range, whole);
      if (out.type == Type::Error) return out;
    }
    out.range = e.range;
    return out;
  }

  static std::string allowed_in(Ctx ctx) {
    switch (ctx) {
      case Ctx::Const: return " (only numbers, params and arithmetic are allowed here)";
      case Ctx::Field: return " (a field may use x, y, z, position, time, params and other fields)";
      case Ctx::Embryo: return " (the embryo may use positions, radius, on_boundary, random(), params and fields)";
      case Ctx::Gene: return "";
    }
    return "";
  }

  bool value_of(const Symbol& s, const std::string& shown, SourceRange r, Ctx ctx, Type hint, Expr& out) {
    auto refuse = [&](const char* what) {
      diags_.error(r, std::string(what) + " '" + shown + "' cannot be read in " + ctx_name(ctx) + allowed_in(ctx));
      return false;
    };
    out.index = s.index;
    switch (s.kind) {
      case SymKind::Param: {
        ensure_param(s.model, s.index);
        const model::Param& p = s.model->params[static_cast<size_t>(s.index)];
        if (s.model != model_) {
          // A module checked without a user (into the scratch model) reading a
          // param of the organism: its value, as the index means nothing here.
          out = make_const(p.value, p.type, r);
          return p.type != Type::Error;
        }
        out.op = Op::Param;
        out.type = p.type;
        return out.type != Type::Error;
      }
      case SymKind::Value:
        if (s.value.type == Type::Error || !value_budget(s.value, r)) return false;
        out = s.value;
        return true;
      case SymKind::Protein:
        if (ctx != Ctx::Gene) return refuse("protein");
        out.op = Op::Protein;
        out.type = Type::Number;
        return true;
      case SymKind::State:
        if (ctx != Ctx::Gene) return refuse("state");
        out.op = Op::State;
        out.type = Type::Number;
        return true;
      case SymKind::Field:
        if (ctx == Ctx::Const) return refuse("field");
        if (ctx == Ctx::Field && current_field_ >= 0 && model_ == &result_) field_deps_[current_field_].insert(s.index);
        out.op = Op::Field;
        out.type = Type::Number;
        return true;
      case SymKind::Gene:
        if (ctx != Ctx::Gene) return refuse("gene");
        out.op = hint == Type::Bool ? Op::GeneOn : Op::GeneActivity;
        out.type = hint == Type::Bool ? Type::Bool : Type::Number;
        return true;
      case SymKind::Tissue:
        diags_.error(r, "'" + shown + "' is a tissue; test a cell's tissue with 'is " + shown + "'");
        return false;
      default:
        diags_.error(r, "'" + shown + "' is " + a_kind(s.kind) + ", not a value");
        return false;
    }
  }

  Expr call(const ast::Expr& e, Env* env, Ctx ctx) {
    auto b = builtins().find(e.text);
    if (b == builtins().end()) {
      if (shapes().count(e.text)) {
        diags_.error(e.text_range, "'" + e.text + "' is an embryo shape; it is only valid in the embryo's 'shape = ...'");
      } else {
        std::vector<std::string> names;
        for (const auto& [n, _] : builtins()) names.push_back(n);
        diags_.error(e.text_range, "unknown function '" + e.text + "'" + suggest(e.text, names));
      }
      for (const ast::Arg& a : e.args)
        if (a.value->kind != ast::ExprKind::Name) check(*a.value, env, ctx, Type::Error);
      return error_expr(e.range);
    }
    const BuiltinInfo& info = b->second;
    Expr out;
    out.op = Op::Call;
    out.fn = info.fn;
    out.type = info.result;
    out.range = e.range;
    bool ok = true;
    for (const ast::Arg& a : e.args)
      if (!a.name.empty()) {
        diags_.error(a.name_range, "'" + e.text + "' takes positional arguments, not '" + a.name + " = ...'");
        ok = false;
      }
    if (e.args.size() != info.args.size()) {
      diags_.error(e.range, "'" + e.text + "' takes " + std::to_string(info.args.size()) + " argument" +
                                (info.args.size() == 1 ? "" : "s") + ", but " + std::to_string(e.args.size()) +
                                (e.args.size() == 1 ? " was" : " were") + " given");
      for (const ast::Arg& a : e.args)
        if (a.value->kind != ast::ExprKind::Name) check(*a.value, env, ctx, Type::Error);
      return error_expr(e.range);
    }
    bool neighbour = !info.args.empty() && info.args[0] == Type::Error;
    if (neighbour || info.fn == model::Builtin::Random) {
      bool allowed = neighbour ? ctx == Ctx::Gene : (ctx == Ctx::Gene || ctx == Ctx::Embryo);
      if (!allowed) {
        diags_.error(e.text_range, "'" + e.text + "' cannot be used in " + ctx_name(ctx) + allowed_in(ctx));
        return error_expr(e.range);
      }
    }
    if (neighbour) {
      const ast::Expr& a = *e.args[0].value;
      if (a.kind != ast::ExprKind::Name) {
        diags_.error(a.range, "'" + e.text + "' takes the name of a protein");
        return error_expr(e.range);
      }
      const Symbol* p = target(env, a.name, {SymKind::Protein}, "protein");
      if (!p) return error_expr(e.range);
      out.index = p->index;
      return ok ? out : error_expr(e.range);
    }
    if (info.fn == model::Builtin::Random) out.call_site = model_->random_sites++;
    for (size_t i = 0; i < info.args.size(); ++i) {
      out.kids.push_back(check(*e.args[i].value, env, ctx, info.args[i]));
      ok &= expect(out.kids.back(), info.args[i], "argument " + std::to_string(i + 1) + " of '" + e.text + "'");
    }
    if (!ok) out.type = Type::Error;
    return out;
  }

  Expr binary(const ast::Expr& e, Env* env, Ctx ctx) {
    using B = ast::BinOp;
    static const Op ops[] = {Op::Or, Op::And, Op::Lt, Op::Le, Op::Gt, Op::Ge, Op::Eq, Op::Ne,
                             Op::Add, Op::Sub, Op::Mul, Op::Div, Op::Pow};
    Expr out;
    out.op = ops[static_cast<int>(e.binop)];
    out.range = e.range;
    bool logical = e.binop == B::Or || e.binop == B::And;
    Type hint = logical ? Type::Bool : Type::Number;
    Expr l = check(*e.kids[0], env, ctx, hint);
    Expr r = check(*e.kids[1], env, ctx, hint);
    std::string op = std::string("'") + ast::to_string(e.binop) + "'";
    Type lt = l.type, rt = r.type;
    out.type = Type::Error;
    if (lt != Type::Error && rt != Type::Error) {
      const Type N = Type::Number, V = Type::Vec, Bo = Type::Bool;
      switch (e.binop) {
        case B::Or:
        case B::And:
          if (expect(l, Bo, "the left side of " + op) & expect(r, Bo, "the right side of " + op)) out.type = Bo;
          break;
        case B::Eq:
        case B::Ne:
          if (lt == rt && lt != V) out.type = Bo;
          else if (lt == V && rt == V)
            diags_.error(e.range, "type mismatch: " + op + " cannot compare two vecs; compare their components or, "
                                  "e.g., 'length(a - b) < 0.001'");
          else mismatch(e, op, lt, rt);
          break;
        case B::Lt: case B::Le: case B::Gt: case B::Ge:
          if (lt == N && rt == N) out.type = Bo;
          else mismatch(e, op, lt, rt);
          break;
        case B::Add:
        case B::Sub:
          if (lt == rt && (lt == N || lt == V)) out.type = lt;
          else mismatch(e, op, lt, rt);
          break;
        case B::Mul:
          if (lt == N && rt == N) out.type = N;
          else if ((lt == V && rt == N) || (lt == N && rt == V)) out.type = V;
          else mismatch(e, op, lt, rt);
          break;
        case B::Div:
          if (rt == N && (lt == N || lt == V)) out.type = lt;
          else mismatch(e, op, lt, rt);
          break;
        case B::Pow:
          if (lt == N && rt == N) out.type = N;
          else mismatch(e, op, lt, rt);
          break;
      }
    }
    out.kids.push_back(std::move(l));
    out.kids.push_back(std::move(r));
    return out;
  }

  void mismatch(const ast::Expr& e, const std::string& op, Type l, Type r) {
    diags_.error(e.range, "type mismatch: " + op + " cannot combine a " + model::to_string(l) + " and a " +
                              model::to_string(r));
  }
};

}  // namespace

model::Model analyze(const ast::File& main, const std::string& main_path, FileLoader& loader,
                     const SemaOptions& opt, Diagnostics& diags) {
  return Sema(loader, opt, diags).run(main, main_path);
}

}  // namespace sds
