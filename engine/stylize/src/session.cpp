#include "r3m/stylize/session.h"

#include "session_optimizer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "r3m/core/angles.h"
#include "r3m/core/errors.h"
#include "r3m/core/memory.h"
#include "r3m/core/printable.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/nsf/displacement.h"
#include "r3m/nsf/style_field.h"
#include "r3m/remesh/continuation.h"
#include "r3m/remesh/density.h"
#include "r3m/remesh/density_energy.h"
#include "r3m/remesh/remesh_state.h"
#include "r3m/remesh/sizing.h"
#include "r3m/render/views.h"
#include "r3m/stylize/memory_model.h"
#include "r3m/stylize/run_log.h"

namespace r3m {

namespace {

using detail::stylize;
using detail::Stylized;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A scored run is scored with its render grids, and always at its end.
bool scores_at(const StylizeConfig& c, int64_t iteration) {
  return (c.render_every > 0 && iteration % c.render_every == 0) || iteration == c.iterations;
}

// A distinct, reproducible seed per (run seed, iteration, set).
std::uint64_t mix_seed(std::uint64_t seed, int64_t iteration, int set) {
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(iteration) * 0xBF58476D1CE4E5B9ull +
                    static_cast<std::uint64_t>(set) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return x * 0xD6E8FEB86659FD39ull;
}

constexpr int64_t kDraftViews = 2;  // views per set of the draft preset

// Rebuilds the mesh from its arrays so that its half-edge layout depends only
// on the vertex and face order: a mesh restored from a checkpoint is then
// identical to the one the uninterrupted run holds.
Mesh canonical(const Mesh& mesh) {
  const MeshTensors t = to_tensors(mesh);
  Mesh out = from_tensors(t.vertices, t.faces, t.ids);
  out.reserve_ids(mesh.next_id());
  return out;
}

}  // namespace

FrontViewOptions front_view_options(const StylizeConfig& c) {
  FrontViewOptions front;
  front.n_views = static_cast<int>(c.draft ? std::min<int64_t>(c.n_views, kDraftViews) : c.n_views);
  front.center_azim = c.center_azim_deg * kRadiansPerDegree;
  front.center_elev = c.center_elev_deg * kRadiansPerDegree;
  front.std = c.view_std;
  front.radius = c.radius;
  return front;
}

RenderOptions render_options(const StylizeConfig& c) {
  RenderOptions options;
  options.size = c.render_size;
  options.background = c.background;
  options.antialias = c.antialias;
  return options;
}

namespace {

// The graph of an iteration is cut at the NSF outputs and at each render, so
// its backward runs, and is timed, one stage at a time.
struct StageCuts {
  at::Tensor vertices, colors;          // NSF outputs: their graph reaches the NSF parameters
  at::Tensor vertices_cut, colors_cut;  // detached leaves the renders and the density energy read
  std::vector<at::Tensor> renders;      // rasterizer outputs, one per set
  std::vector<at::Tensor> render_cuts;  // detached leaves the guidance saw
};

at::Tensor cut(const at::Tensor& t) { return t.detach().requires_grad_(t.requires_grad()); }

// d outputs / d inputs for the inputs that require grad (undefined for the
// rest, and for inputs the outputs do not reach).
std::vector<at::Tensor> grads_to(const std::vector<at::Tensor>& outputs, const std::vector<at::Tensor>& grad_outputs,
                                 const std::vector<at::Tensor>& inputs) {
  std::vector<at::Tensor> wanted, out(inputs.size());
  std::vector<size_t> where;
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (inputs[i].requires_grad()) wanted.push_back(inputs[i]), where.push_back(i);
  }
  if (wanted.empty()) return out;
  const auto got = torch::autograd::grad(outputs, wanted, grad_outputs, /*retain_graph=*/false,
                                         /*create_graph=*/false, /*allow_unused=*/true);
  for (size_t k = 0; k < where.size(); ++k) out[where[k]] = got[k];
  return out;
}

at::Tensor sum_defined(const at::Tensor& a, const at::Tensor& b) { return !a.defined() ? b : !b.defined() ? a : a + b; }

// Guidance (+ density), then rasterizer, then NSF; accumulates into the NSF
// parameters' .grad exactly as total.backward() would. Returns the loss's
// gradient with respect to the stylized vertices (undefined when none).
at::Tensor staged_backward(const at::Tensor& total, const StageCuts& g, std::map<std::string, double>& seconds) {
  auto t = Clock::now();
  std::vector<at::Tensor> inputs = g.render_cuts;
  inputs.push_back(g.vertices_cut);
  inputs.push_back(g.colors_cut);
  const std::vector<at::Tensor> first = grads_to({total}, {}, inputs);
  seconds["guidance_backward"] = seconds_since(t);

  t = Clock::now();
  std::vector<at::Tensor> renders, render_grads;
  for (size_t s = 0; s < g.renders.size(); ++s) {
    if (first[s].defined() && g.renders[s].requires_grad())
      renders.push_back(g.renders[s]), render_grads.push_back(first[s]);
  }
  std::vector<at::Tensor> to_mesh(2);
  if (!renders.empty()) to_mesh = grads_to(renders, render_grads, {g.vertices_cut, g.colors_cut});
  const at::Tensor grad_vertices = sum_defined(to_mesh[0], first[g.renders.size()]);
  const at::Tensor grad_colors = sum_defined(to_mesh[1], first[g.renders.size() + 1]);
  seconds["render_backward"] = seconds_since(t);

  t = Clock::now();
  std::vector<at::Tensor> outputs, grads;
  if (grad_vertices.defined()) outputs.push_back(g.vertices), grads.push_back(grad_vertices);
  if (grad_colors.defined()) outputs.push_back(g.colors), grads.push_back(grad_colors);
  if (!outputs.empty()) torch::autograd::backward(outputs, grads);
  seconds["nsf_backward"] = seconds_since(t);
  return grad_vertices;
}

}  // namespace

namespace {

NsfOptions nsf_options(const StylizeConfig& config) {
  NsfOptions o = config.nsf;
  o.seed = config.seed;
  o.precision = effective_precision(config.precision);
  return o;
}

}  // namespace

Session::Optimizer::Optimizer(Mesh mesh, const StylizeConfig& config, std::unique_ptr<Guidance> g)
    : base(std::move(mesh)),
      nsf(nsf_options(config)),
      adam(nsf.parameters(), torch::optim::AdamOptions(config.learning_rate)),
      guidance(std::move(g)),
      remesh(base, config.remesh_options.crease_degrees) {
  refresh_base();
}

void Session::Optimizer::refresh_base() {
  tensors = to_tensors(base);
  normals = vertex_normals(tensors.vertices, tensors.faces);
  topology = build_edge_topology(tensors.faces, tensors.vertices.size(0));
  encoding = at::Tensor();
}

at::Tensor Session::Optimizer::encoding_at(int64_t at_iteration, int64_t total) {
  if (encoding.defined() && encoding_total == total) return encoding;
  const at::Tensor e = nsf.encode(tensors.vertices, at_iteration, total);
  encoding = nsf.encoding_settled(at_iteration, total) ? e : at::Tensor();
  encoding_total = total;
  return e;
}

Session::Session(Mesh base, StylizeConfig config, std::unique_ptr<Guidance> guidance) : config_(std::move(config)) {
  validate(config_);
  config_.precision = effective_precision(config_.precision);  // config.json records what ran
  if (!guidance) throw InputError("a stylization needs guidance: a prompt, an image or a target mesh");
  transform_ = normalize(base);
  opt_ = std::make_unique<Optimizer>(canonical(base), config_, std::move(guidance));
  opt_->stylized = opt_->tensors.vertices;
  opt_->colors = at::full_like(opt_->tensors.vertices, 0.5);
  publish(nullptr, at::Tensor());
}

Session::~Session() {
  stop();
  wait();
}

RunShape Session::run_shape() const {
  return shape_of(config_, static_cast<std::int64_t>(opt_->base.n_vertices()), opt_->guidance->footprint());
}

IterationLog Session::step() {
  apply_pending();
  Optimizer& o = *opt_;
  if (config_.memory_check) {
    const RunShape shape = run_shape();
    const MemoryNeed need = projected_iteration_memory(shape);
    if (!o.memory_held || need.resident > projected_iteration_memory(*o.memory_held).resident) {
      refuse_unless_it_fits(shape, need);
    }
  }
  try {
    IterationLog log = iterate();
    o.memory_held = run_shape();
    return log;
  } catch (const std::exception& e) {
    if (!is_allocation_failure(e)) throw;
    throw OutOfMemoryError(out_of_memory_line(e, o.stage));
  }
}

void Session::refuse_unless_it_fits(const RunShape& shape, const MemoryNeed& need) {
  const MemoryRoom room = memory_room();
  if (fits(need, room)) return;
  const bool address_bound = need.address * kMemoryMargin + kMemoryReserveMib > room.address;
  throw OutOfMemoryError(
      "this run does not fit in memory: an iteration of " + describe(shape) + " needs about " +
      describe_mib(address_bound ? need.address : need.resident) + (address_bound ? " of address space" : "") +
      " and " + describe_mib(address_bound ? room.address : room.resident) + " are free (" +
      (address_bound ? std::string("RLIMIT_AS") : room.resident_limit) +
      "); lower n_views, render_size or the mesh's vertex count (memory_check false runs it anyway)");
}

std::string Session::out_of_memory_line(const std::exception& e, const std::string& stage) const {
  const std::int64_t bytes = failed_allocation_bytes(e);
  return "out of memory in " + (stage.empty() ? std::string("iteration ") : stage + " of iteration ") +
         std::to_string(opt_->iteration + 1) + " at " + std::to_string(opt_->base.n_vertices()) + " vertices" +
         (bytes > 0 ? " (" + describe_mib(static_cast<double>(bytes) / (1024.0 * 1024.0)) + " asked for)" : "") +
         ": lower remesh_options.budget_factor, n_views or render_size";
}

// What one iteration's stages hand each other.
struct Session::IterationWork {
  IterationLog log;
  StageCuts cuts;         // where the staged backward cuts the graph: vertices_cut and colors_cut are M^S
  at::Tensor total;       // the loss so far
  at::Tensor full_views;  // the full set's renders, for the snapshot
};

IterationLog Session::iterate() {
  IterationWork w;
  w.log.iteration = opt_->iteration + 1;
  style_field_stage(w);
  guidance_stage(w);
  density_stage(w);
  w.log.loss = w.total.item<double>();
  backward_stage(w);
  remesh_stage(w);
  score_stage(w);
  Optimizer& o = *opt_;
  ++o.iteration;
  w.log.vertices = o.base.n_vertices();
  w.log.faces = o.base.n_faces();
  o.history.push_back(w.log);
  publish(&w.log, w.full_views);
  return w.log;
}

// M^S: the NSF's colors and displacements at the base vertices.
void Session::style_field_stage(IterationWork& w) {
  Optimizer& o = *opt_;
  const StylizeConfig& c = config_;
  const auto t0 = Clock::now();
  o.stage = "the style field";
  w.log.lambda = normal_weight(w.log.iteration, c.normal_r);
  const Stylized styled =
      stylize(o.nsf, o.encoding_at(o.iteration, c.iterations), o.tensors.vertices, o.normals, w.log.lambda);
  w.cuts.vertices = styled.vertices;
  w.cuts.colors = styled.colors;
  w.cuts.vertices_cut = cut(styled.vertices);
  w.cuts.colors_cut = cut(styled.colors);
  w.log.seconds["nsf"] = seconds_since(t0);
}

// The render sets with a weight, rendered, then scored by the guidance in one batch.
void Session::guidance_stage(IterationWork& w) {
  Optimizer& o = *opt_;
  const StylizeConfig& c = config_;
  const FrontViewOptions front = front_view_options(c);
  const RenderOptions options = render_options(c);
  const at::Tensor grey = at::full_like(w.cuts.colors, 0.5);
  w.total = at::zeros({});
  const double weights[] = {c.weight_full, c.weight_local, c.weight_displ};  // in kRenderSetKinds order
  std::vector<RenderSet> render_sets;
  std::vector<int> set_index;
  const auto tr = Clock::now();
  o.stage = "rendering";
  for (int s = 0; s < 3; ++s) {
    if (weights[s] == 0) continue;
    RenderSet set;
    set.kind = kRenderSetKinds[s];
    const ViewSet views = sample_view_set(set.kind, front, mix_seed(c.seed, w.log.iteration, s), c.local_min_radius);
    set.cameras = orbit_cameras(views.radius, views.elev, views.azim);
    set.render = options;
    set.vertices = w.cuts.vertices_cut;
    set.faces = o.tensors.faces;
    set.topology = o.topology;
    set.seed = mix_seed(c.seed, w.log.iteration, s + 3);
    w.cuts.renders.push_back(render(w.cuts.vertices_cut, o.tensors.faces, views.grey ? grey : w.cuts.colors_cut,
                                    set.cameras, options, o.topology)
                                 .image);
    set.images = cut(w.cuts.renders.back());
    w.cuts.render_cuts.push_back(set.images);
    if (s == 0) w.full_views = set.images.detach();
    render_sets.push_back(std::move(set));
    set_index.push_back(s);
  }
  const double render_seconds = seconds_since(tr);
  const auto tg = Clock::now();
  o.stage = "the guidance";
  const std::vector<at::Tensor> terms = o.guidance->losses(render_sets);  // one CLIP batch for all sets
  const double guidance_seconds = seconds_since(tg);
  for (size_t k = 0; k < terms.size(); ++k) {
    w.log.terms[render_set_name(kRenderSetKinds[set_index[k]])] = terms[k].item<double>();
    w.total = w.total + weights[set_index[k]] * terms[k];
  }
  w.log.seconds["render"] = render_seconds;
  w.log.seconds["guidance"] = guidance_seconds;
}

// Paper 3.3: the prior and the energy every n_iter iterations, against
// the prior of n_iter iterations ago; the pull is along the surface only.
void Session::density_stage(IterationWork& w) {
  Optimizer& o = *opt_;
  const StylizeConfig& c = config_;
  const auto t0 = Clock::now();
  if (c.density_weight > 0 && o.remesh.has_prior && w.log.iteration % c.prior_every == 0) {
    const at::Tensor along_surface =
        tangential_only(w.cuts.vertices_cut, vertex_normals(w.cuts.vertices_cut.detach(), o.tensors.faces));
    const at::Tensor energy =
        adaptive_density_energy(along_surface, edge_rows(o.base), match_targets(o.tensors.ids, o.remesh.prior),
                                static_cast<float>(c.density_weight), c.density_paper_norm);
    w.log.terms["density"] = energy.item<double>();
    w.total = w.total + energy;
  }
  w.log.seconds["density"] = seconds_since(t0);
}

// The staged backward (its gradient on M^S is the push the sizing reads),
// then Adam at the scheduled learning rate; a non-finite step is skipped.
void Session::backward_stage(IterationWork& w) {
  Optimizer& o = *opt_;
  const StylizeConfig& c = config_;
  IterationLog& log = w.log;
  const auto t0 = Clock::now();
  o.stage = "the backward pass";
  o.adam.zero_grad();
  bool finite = std::isfinite(log.loss);
  if (finite && w.total.requires_grad()) {
    const at::Tensor pushed = staged_backward(w.total, w.cuts, log.seconds);
    if (c.remesh && pushed.defined() && at::isfinite(pushed).all().item<bool>()) {
      o.remesh.observe(o.tensors.ids, pushed, c.remesh_options.sizing.activity_decay);
    }
    for (const auto& p : o.nsf.parameters()) {
      if (p.grad().defined() && !at::isfinite(p.grad()).all().item<bool>()) finite = false;
    }
  }
  const double decay = std::pow(c.lr_decay, static_cast<double>(log.iteration / c.lr_decay_every));
  if (!finite) {
    o.lr_scale *= 0.5;  // a blown-up step: skip it and slow down
    log.skipped = true;
  }
  log.learning_rate = c.learning_rate * decay * o.lr_scale;
  for (auto& group : o.adam.param_groups()) {
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(log.learning_rate);
  }
  const auto t_adam = Clock::now();
  if (finite) o.adam.step();
  log.seconds["adam"] = seconds_since(t_adam);
  log.seconds["backward"] = seconds_since(t0);
  o.stylized = w.cuts.vertices_cut.detach();
  o.colors = w.cuts.colors.detach();
}

// The density prior's refresh, and every remesh_every iterations a pass.
void Session::remesh_stage(IterationWork& w) {
  Optimizer& o = *opt_;
  const StylizeConfig& c = config_;
  const auto t0 = Clock::now();
  o.stage = "the density prior";
  if (w.log.iteration == 1 || w.log.iteration % c.prior_every == 0) {
    o.remesh.refresh_prior(o.base, o.stylized, c.remesh_options.density);
  }
  if (c.remesh && w.log.iteration % c.remesh_every == 0) remesh_pass(w.log);
  w.log.seconds["remesh"] = seconds_since(t0);
}

void Session::score_stage(IterationWork& w) {
  Optimizer& o = *opt_;
  if (!o.scorer || !scores_at(config_, w.log.iteration)) return;
  o.stage = "scoring";
  const auto t0 = Clock::now();
  torch::NoGradGuard no_grad;
  w.log.score = o.scorer(o.stylized, o.tensors.faces, o.colors);
  w.log.seconds["score"] = seconds_since(t0);
}

// The pass's vertex budget, capped so that the next iteration fits in the
// memory the process has (said once per new cap in log.notice).
RemeshOptions Session::pass_options(IterationLog& log) {
  Optimizer& o = *opt_;
  RemeshOptions options = config_.remesh_options;
  options.max_vertices = std::min(options.max_vertices, o.memory_cap);
  if (!config_.memory_check) return options;
  const MemoryRoom room = memory_room();
  const auto fit = static_cast<std::size_t>(vertices_that_fit(run_shape(), room));
  const std::size_t budget = vertex_budget(o.remesh.input_vertices, options, o.remesh.input_edges);
  if (fit >= budget) return options;
  options.max_vertices = fit;
  if (o.reported_cap == 0 || fit * 50 < o.reported_cap * 49 || fit * 49 > o.reported_cap * 50) {
    const bool address_bound = room.address < room.resident;
    log.notice = "remesh budget capped at " + std::to_string(fit) + " vertices (the run's is " +
                 std::to_string(budget) + "): " + describe_mib(address_bound ? room.address : room.resident) +
                 " free (" + (address_bound ? std::string("RLIMIT_AS") : room.resident_limit) + ")";
    o.reported_cap = fit;
  }
  return options;
}

// One remesh pass. One that runs out of memory is undone (the mesh and the
// remesher's state as before it) and the run goes on at its size: every
// allocation of an iteration at that size already succeeded.
void Session::remesh_pass(IterationLog& log) {
  Optimizer& o = *opt_;
  const StylizeConfig& c = config_;
  o.stage = "the remesh pass";
  const RemeshOptions options = pass_options(log);
  const Mesh base_before = o.base;
  const RemeshState state_before = o.remesh;
  const at::Tensor stylized_before = o.stylized, colors_before = o.colors;
  try {
    const PositionsById before = positions_by_id(o.base, o.stylized);
    o.last_remesh = o.remesh.pass(o.base, o.stylized, options);
    o.last_remesh_iteration = log.iteration;
    log.remesh = {true, o.last_remesh.splits.size(), o.last_remesh.collapses.size(), o.last_remesh.flips.size()};
    if (!o.last_remesh.changed()) return;
    o.base = canonical(o.base);
    // Topology changed: re-query the NSF so the snapshot matches the new mesh.
    torch::NoGradGuard no_grad;
    if (c.remesh_options.continue_surface) {
      const auto stylize_at = [&](const at::Tensor& positions, const at::Tensor& normals) {
        return stylize(o.nsf, o.nsf.encode(positions, o.iteration, c.iterations), positions, normals, log.lambda)
            .vertices;
      };
      continue_stylized_surface(o.base, o.last_remesh, before, stylize_at);
    }
    o.refresh_base();  // after the continuation, which moves base vertices
    const Stylized now =
        stylize(o.nsf, o.encoding_at(o.iteration, c.iterations), o.tensors.vertices, o.normals, log.lambda);
    o.stylized = now.vertices;
    o.colors = now.colors;
  } catch (const std::exception& e) {
    if (!is_allocation_failure(e)) throw;
    o.base = base_before;
    o.remesh = state_before;
    o.refresh_base();
    o.stylized = stylized_before;
    o.colors = colors_before;
    o.last_remesh = RemeshReport{};
    log.remesh = {};
    o.memory_cap = o.base.n_vertices();
    log.notice = "remesh pass skipped: " + out_of_memory_line(e, "") + "; the run goes on at this size";
  }
}

void Session::publish(const IterationLog* log, const at::Tensor& views) {
  const Optimizer& o = *opt_;
  auto snap = std::make_shared<Snapshot>();
  const MeshTensors& m = o.tensors;
  snap->iteration = o.iteration;
  snap->vertices = o.stylized.clone();
  snap->faces = m.faces;
  snap->colors = o.colors.clone();
  snap->base_vertices = m.vertices;
  snap->ids = m.ids;
  const RemeshOptions& remesh_options = config_.remesh_options;
  if (snapshot_fields_) {
    const DensityField field = compute_density(o.base, o.stylized, remesh_options.density);
    snap->mean_length = at::tensor(field.mean_length, at::kFloat);
    snap->complexity = at::tensor(field.complexity, at::kFloat);
    snap->ratio = at::tensor(field.ratio, at::kFloat);
    const RemeshState& r = o.remesh;
    const SurfaceReading reading = read_surface(o.base, o.stylized, r.push, remesh_options.sizing.smoothing_sweeps);
    const SizingField sizing = compute_sizing(
        o.base, o.stylized, pass_target_vertices(o.base.n_vertices(), r.input_vertices, remesh_options, r.input_edges),
        remesh_options.sizing, &r.spacing, &reading);
    snap->target_length = at::tensor(sizing.target_length, at::kFloat);
    snap->relative_length = snap->mean_length / snap->target_length.clamp_min(1e-12);
  }
  snap->vertex_budget = vertex_budget(o.remesh.input_vertices, remesh_options, o.remesh.input_edges);
  snap->input_vertices = o.remesh.input_vertices;
  snap->last_remesh = o.last_remesh;
  snap->last_remesh_iteration = o.last_remesh_iteration;
  snap->history = o.history;
  snap->views = views.defined() ? views.clone() : views;
  std::function<void(const IterationLog&)> callback;
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    snap->running = running_;
    snap->paused = paused_;
    snap->finished = finished_ || o.iteration >= config_.iterations;
    callback = callback_;
  }
  if (log && callback) callback(*log);
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_ = std::move(snap);
}

std::shared_ptr<const Snapshot> Session::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

int64_t Session::iteration() const { return snapshot()->iteration; }

void Session::on_iteration(std::function<void(const IterationLog&)> callback) {
  std::lock_guard<std::mutex> lock(control_mutex_);
  callback_ = std::move(callback);
}

StylizeConfig Session::config() const {
  std::lock_guard<std::mutex> lock(control_mutex_);
  return config_;
}

// ---------------------------------------------------------------------------
// Worker control
// ---------------------------------------------------------------------------

void Session::start() {
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    if (running_) return;
  }
  if (worker_.joinable()) worker_.join();  // an earlier worker ended (stop or budget); restart after it
  std::lock_guard<std::mutex> lock(control_mutex_);
  running_ = true;
  stop_requested_ = false;
  error_.clear();
  worker_ = std::thread([this] { worker_loop(); });
}

void Session::worker_loop() {
  for (;;) {
    apply_pending();  // a new iteration budget counts before the check below
    {
      std::unique_lock<std::mutex> lock(control_mutex_);
      parked_ = true;  // seen by wait_until_parked only if the wait below blocks
      control_cv_.notify_all();
      control_cv_.wait(lock, [this] { return stop_requested_ || !paused_ || step_requested_; });
      parked_ = false;
      if (stop_requested_ || opt_->iteration >= config_.iterations) break;
      step_requested_ = false;
    }
    try {
      step();
    } catch (const std::exception& e) {  // e.g. a guidance that fails, memory: end the run, keep the state
      std::lock_guard<std::mutex> lock(control_mutex_);
      error_ = first_line(e);
      break;
    }
  }
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    running_ = false;
    finished_ = opt_->iteration >= config_.iterations;
  }
  control_cv_.notify_all();
  publish(nullptr, snapshot()->views);  // readers see running = false
}

void Session::wait_until_parked() {
  {
    std::unique_lock<std::mutex> lock(control_mutex_);
    control_cv_.wait(lock, [this] { return !running_ || parked_; });
    if (running_) return;
  }
  wait();  // ended: its last publish must be done too
}

Session::RunState Session::run_state() const {
  std::lock_guard<std::mutex> lock(control_mutex_);
  return {running_, paused_, finished_, error_};
}

void Session::pause() {
  std::lock_guard<std::mutex> lock(control_mutex_);
  paused_ = true;
}

void Session::resume() {
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    paused_ = false;
  }
  control_cv_.notify_all();
}

void Session::step_once() {
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    step_requested_ = true;
  }
  control_cv_.notify_all();
}

void Session::stop() {
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    stop_requested_ = true;
  }
  control_cv_.notify_all();
}

void Session::wait() {
  if (worker_.joinable()) worker_.join();
}

bool Session::set_field(const std::string& field, const std::string& json_value) {
  return set_field(parse_config_edit(field, json_value));
}

bool Session::set_field(const ConfigEdit& edit) {
  StylizeConfig probe = config();
  apply_config_edit(probe, edit);  // throws ConfigError now, not later
  std::lock_guard<std::mutex> lock(control_mutex_);
  pending_fields_.push_back(edit);
  return edit.restart;
}

void Session::set_guidance(std::unique_ptr<Guidance> guidance) {
  if (!guidance) throw InputError("set_guidance needs a guidance");
  std::lock_guard<std::mutex> lock(control_mutex_);
  pending_guidance_ = std::move(guidance);
}

void Session::apply_pending() {
  std::lock_guard<std::mutex> lock(control_mutex_);
  for (const ConfigEdit& edit : pending_fields_) {
    // What shapes what the session built (the style field, the seed, the
    // creases) waits for a new run, so config(), config.json and the
    // checkpoint say what is in force.
    if (!field_applies_live(edit.field)) continue;
    apply_config_edit(config_, edit);
    events_.push_back({opt_->iteration, edit.field, edit.json_value});
  }
  pending_fields_.clear();
  if (pending_guidance_) {
    events_.push_back({opt_->iteration, "guidance", pending_guidance_->describe()});
    opt_->guidance = std::move(pending_guidance_);
  }
  if (pending_scorer_) {
    opt_->scorer = std::move(*pending_scorer_);
    pending_scorer_.reset();
  }
}

void Session::set_scorer(MeshScorer scorer) {
  std::lock_guard<std::mutex> lock(control_mutex_);
  pending_scorer_ = std::move(scorer);
}

std::vector<RunEvent> Session::events() const {
  std::lock_guard<std::mutex> lock(control_mutex_);
  return events_;
}

// ---------------------------------------------------------------------------
// Meshes out
// ---------------------------------------------------------------------------

Mesh Session::stylized_mesh() const {
  const auto snap = snapshot();
  Mesh mesh = from_tensors(snap->vertices, snap->faces, snap->ids, snap->colors);
  denormalize(mesh, transform_);
  return mesh;
}

Mesh Session::base_mesh() const {
  const auto snap = snapshot();
  Mesh mesh = from_tensors(snap->base_vertices, snap->faces, snap->ids);
  denormalize(mesh, transform_);
  return mesh;
}

}  // namespace r3m
