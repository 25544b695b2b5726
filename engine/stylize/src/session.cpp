#include "r3m/stylize/session.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/nsf/displacement.h"
#include "r3m/nsf/style_field.h"
#include "r3m/remesh/density.h"
#include "r3m/remesh/density_energy.h"
#include "r3m/render/views.h"
#include "r3m/stylize/outputs.h"

namespace r3m {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Area-weighted vertex normals of the base mesh (the NSF's normal directions).
at::Tensor vertex_normals(const at::Tensor& vertices, const at::Tensor& faces) {
  const at::Tensor a = vertices.index_select(0, faces.select(1, 0));
  const at::Tensor b = vertices.index_select(0, faces.select(1, 1));
  const at::Tensor c = vertices.index_select(0, faces.select(1, 2));
  const at::Tensor face_n = at::cross(b - a, c - a, 1);
  at::Tensor n = at::zeros_like(vertices);
  for (int k = 0; k < 3; ++k) n.index_add_(0, faces.select(1, k), face_n);
  return n / n.norm(2, 1, true).clamp_min(1e-12);
}

// A distinct, reproducible seed per (run seed, iteration, set).
std::uint64_t mix_seed(std::uint64_t seed, int64_t iteration, int set) {
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(iteration) * 0xBF58476D1CE4E5B9ull +
                    static_cast<std::uint64_t>(set) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return x * 0xD6E8FEB86659FD39ull;
}

constexpr double kDegrees = M_PI / 180.0;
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
  front.center_azim = c.center_azim_deg * kDegrees;
  front.center_elev = c.center_elev_deg * kDegrees;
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

// M^S of Eq. 2: the NSF queried at the base vertices, displaced per the schedule.
struct Stylized {
  at::Tensor vertices;  // [n,3] base + delta
  at::Tensor colors;    // [n,3]
};

Stylized stylize(const NeuralStyleField& nsf, const MeshTensors& mesh, int64_t iteration, int64_t total,
                 double lambda) {
  const StyleSample style = nsf.forward(mesh.vertices, iteration, total);
  const at::Tensor normals = vertex_normals(mesh.vertices, mesh.faces);
  return {mesh.vertices + blend_displacement(style.displacements, normals, lambda), style.colors};
}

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
// parameters' .grad exactly as total.backward() would.
void staged_backward(const at::Tensor& total, const StageCuts& g, std::map<std::string, double>& seconds) {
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
}

}  // namespace

/// Everything a step mutates; only the stepping thread touches it.
struct Session::Optimizer {
  Mesh base;
  NeuralStyleField nsf;
  torch::optim::Adam adam;
  std::unique_ptr<Guidance> guidance;
  TargetLengths prior;
  bool has_prior = false;
  int64_t iteration = 0;
  double lr_scale = 1.0;  // halved after every non-finite step
  RemeshReport last_remesh;
  int64_t last_remesh_iteration = 0;  // 0 = no pass yet
  IterationHistory history;
  at::Tensor stylized, colors;  // of the latest iteration, detached
  EdgeTopology topology;        // of the base mesh's faces; rebuilt after each remesh

  void refresh_topology() {
    const MeshTensors t = to_tensors(base);
    topology = build_edge_topology(t.faces, t.vertices.size(0));
  }

  Optimizer(Mesh mesh, const StylizeConfig& config, std::unique_ptr<Guidance> g)
      : base(std::move(mesh)),
        nsf(nsf_options(config)),
        adam(nsf.parameters(), torch::optim::AdamOptions(config.learning_rate)),
        guidance(std::move(g)) {
    refresh_topology();
  }

  static NsfOptions nsf_options(const StylizeConfig& config) {
    NsfOptions o = config.nsf;
    o.seed = config.seed;
    o.precision = effective_precision(config.precision);
    return o;
  }
};

Session::Session(Mesh base, StylizeConfig config, std::unique_ptr<Guidance> guidance) : config_(std::move(config)) {
  validate(config_);
  config_.precision = effective_precision(config_.precision);  // config.json records what ran
  if (!guidance) throw InputError("a stylization needs guidance: a prompt, an image or a target mesh");
  transform_ = normalize(base);
  opt_ = std::make_unique<Optimizer>(canonical(base), config_, std::move(guidance));
  const MeshTensors t = to_tensors(opt_->base);
  opt_->stylized = t.vertices;
  opt_->colors = at::full_like(t.vertices, 0.5);
  publish(nullptr, at::Tensor());
}

Session::~Session() {
  stop();
  wait();
}

IterationLog Session::step() {
  apply_pending();
  Optimizer& o = *opt_;
  const StylizeConfig& c = config_;
  IterationLog log;
  log.iteration = o.iteration + 1;
  const MeshTensors mesh = to_tensors(o.base);

  auto t0 = Clock::now();
  log.lambda = normal_weight(log.iteration, c.normal_r);
  const Stylized styled = stylize(o.nsf, mesh, o.iteration, c.iterations, log.lambda);
  StageCuts cuts;
  cuts.vertices = styled.vertices;
  cuts.colors = styled.colors;
  const at::Tensor stylized = cuts.vertices_cut = cut(styled.vertices);
  const at::Tensor colors = cuts.colors_cut = cut(styled.colors);
  log.seconds["nsf"] = seconds_since(t0);

  const FrontViewOptions front = front_view_options(c);
  const RenderOptions options = render_options(c);
  const at::Tensor grey = at::full_like(styled.colors, 0.5);

  at::Tensor total = at::zeros({});
  at::Tensor full_views;
  const std::pair<ViewSetKind, RenderSetKind> sets[] = {{ViewSetKind::Full, RenderSetKind::Full},
                                                        {ViewSetKind::Local, RenderSetKind::Local},
                                                        {ViewSetKind::Displ, RenderSetKind::Displ}};
  const double weights[] = {c.weight_full, c.weight_local, c.weight_displ};
  const char* names[] = {"full", "local", "displ"};
  double render_seconds = 0, guidance_seconds = 0;
  for (int s = 0; s < 3; ++s) {
    if (weights[s] == 0) continue;
    auto tr = Clock::now();
    const ViewSet views = sample_view_set(sets[s].first, front, mix_seed(c.seed, log.iteration, s), c.local_min_radius);
    RenderSet set;
    set.kind = sets[s].second;
    set.cameras = orbit_cameras(views.radius, views.elev, views.azim);
    set.render = options;
    set.vertices = stylized;
    set.faces = mesh.faces;
    set.topology = o.topology;
    set.seed = mix_seed(c.seed, log.iteration, s + 3);
    cuts.renders.push_back(
        render(stylized, mesh.faces, views.grey ? grey : colors, set.cameras, options, o.topology).image);
    set.images = cut(cuts.renders.back());
    cuts.render_cuts.push_back(set.images);
    render_seconds += seconds_since(tr);
    auto tg = Clock::now();
    const at::Tensor term = o.guidance->loss(set);
    guidance_seconds += seconds_since(tg);
    log.terms[names[s]] = term.item<double>();
    total = total + weights[s] * term;
    if (s == 0) full_views = set.images.detach();
  }
  log.seconds["render"] = render_seconds;
  log.seconds["guidance"] = guidance_seconds;

  t0 = Clock::now();
  if (c.density_weight > 0 && o.has_prior) {
    const at::Tensor energy = adaptive_density_energy(stylized, edge_rows(o.base), match_targets(mesh.ids, o.prior),
                                                      static_cast<float>(c.density_weight));
    log.terms["density"] = energy.item<double>();
    total = total + energy;
  }
  log.seconds["density"] = seconds_since(t0);
  log.loss = total.item<double>();

  t0 = Clock::now();
  o.adam.zero_grad();
  bool finite = std::isfinite(log.loss);
  if (finite && total.requires_grad()) {
    staged_backward(total, cuts, log.seconds);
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

  o.stylized = stylized.detach();
  o.colors = styled.colors.detach();
  t0 = Clock::now();
  if (log.iteration == 1 || log.iteration % c.prior_every == 0) {
    o.prior = target_lengths(compute_density(o.base, o.stylized, c.remesh_options.density),
                             c.remesh_options.density.kappa_min);
    o.has_prior = true;
  }
  if (c.remesh && log.iteration % c.remesh_every == 0) {
    o.last_remesh = remesh(o.base, o.stylized, c.remesh_options);
    o.last_remesh_iteration = log.iteration;
    carry_over(o.prior, o.last_remesh);
    if (o.last_remesh.changed()) {
      o.base = canonical(o.base);
      o.refresh_topology();
      // Topology changed: re-query the NSF so the snapshot matches the new mesh.
      torch::NoGradGuard no_grad;
      const Stylized now = stylize(o.nsf, to_tensors(o.base), o.iteration, c.iterations, log.lambda);
      o.stylized = now.vertices;
      o.colors = now.colors;
    }
  }
  log.seconds["remesh"] = seconds_since(t0);

  ++o.iteration;
  log.vertices = o.base.n_vertices();
  log.faces = o.base.n_faces();
  o.history.push_back(log);
  publish(&log, full_views);
  return log;
}

void Session::publish(const IterationLog* log, const at::Tensor& views) {
  const Optimizer& o = *opt_;
  auto snap = std::make_shared<Snapshot>();
  const MeshTensors m = to_tensors(o.base);
  snap->iteration = o.iteration;
  snap->vertices = o.stylized.clone();
  snap->faces = m.faces;
  snap->colors = o.colors.clone();
  snap->base_vertices = m.vertices;
  snap->ids = m.ids;
  const DensityField field = compute_density(o.base, o.stylized, config_.remesh_options.density);
  snap->mean_length = at::tensor(field.mean_length, at::kFloat);
  snap->complexity = at::tensor(field.complexity, at::kFloat);
  snap->ratio = at::tensor(field.ratio, at::kFloat);
  snap->last_remesh = o.last_remesh;
  snap->last_remesh_iteration = o.last_remesh_iteration;
  snap->history = o.history;
  snap->views = views.defined() ? views.clone() : views;
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    snap->running = running_;
    snap->paused = paused_;
    snap->finished = finished_ || o.iteration >= config_.iterations;
  }
  if (log && callback_) callback_(*log);
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_ = std::move(snap);
}

std::shared_ptr<const Snapshot> Session::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

int64_t Session::iteration() const { return snapshot()->iteration; }

void Session::on_iteration(std::function<void(const IterationLog&)> callback) { callback_ = std::move(callback); }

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
      control_cv_.wait(lock, [this] { return stop_requested_ || !paused_ || step_requested_; });
      if (stop_requested_ || opt_->iteration >= config_.iterations) break;
      step_requested_ = false;
    }
    try {
      step();
    } catch (const std::exception& e) {  // e.g. a guidance that fails: end the run, keep the state
      std::lock_guard<std::mutex> lock(control_mutex_);
      error_ = e.what();
      break;
    }
  }
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    running_ = false;
    finished_ = opt_->iteration >= config_.iterations;
  }
  publish(nullptr, snapshot()->views);  // readers see running = false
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
  StylizeConfig probe = config_;
  const bool restart = set_config_field(probe, field, json_value);  // throws ConfigError now, not later
  std::lock_guard<std::mutex> lock(control_mutex_);
  pending_fields_.emplace_back(field, json_value);
  return restart;
}

void Session::set_guidance(std::unique_ptr<Guidance> guidance) {
  if (!guidance) throw InputError("set_guidance needs a guidance");
  std::lock_guard<std::mutex> lock(control_mutex_);
  pending_guidance_ = std::move(guidance);
}

void Session::apply_pending() {
  std::lock_guard<std::mutex> lock(control_mutex_);
  for (const auto& [field, value] : pending_fields_) set_config_field(config_, field, value);
  pending_fields_.clear();
  if (pending_guidance_) opt_->guidance = std::move(pending_guidance_);
}

// ---------------------------------------------------------------------------
// Checkpoints
// ---------------------------------------------------------------------------

namespace {

at::Tensor ids_tensor(const std::vector<VertexId>& ids) {
  std::vector<int64_t> v(ids.begin(), ids.end());
  return at::tensor(v, at::kLong);
}

template <typename T>
T read_scalar(torch::serialize::InputArchive& archive, const std::string& key) {
  at::Tensor t;
  archive.read(key, t);
  return t.item<T>();
}

}  // namespace

void Session::save_checkpoint(const std::filesystem::path& path) const {
  const Optimizer& o = *opt_;
  torch::serialize::OutputArchive archive;
  archive.write("format", at::tensor({1}, at::kLong));
  archive.write("config", c10::IValue(config_to_json(config_)));
  archive.write("history", c10::IValue(log_jsonl(o.history)));
  archive.write("transform", at::tensor({transform_.center[0], transform_.center[1], transform_.center[2],
                                         transform_.scale}));
  const MeshTensors m = to_tensors(o.base);
  archive.write("mesh.vertices", m.vertices);
  archive.write("mesh.faces", m.faces);
  archive.write("mesh.ids", m.ids);
  archive.write("mesh.next_id", at::tensor({static_cast<int64_t>(o.base.next_id())}, at::kLong));
  for (const auto& [name, tensor] : o.nsf.named_state()) archive.write("nsf." + name, tensor, !tensor.requires_grad());
  torch::serialize::OutputArchive adam;
  o.adam.save(adam);
  archive.write("adam", adam);
  archive.write("prior.ids", ids_tensor(o.prior.ids));
  archive.write("prior.lengths", at::tensor(o.prior.lengths, at::kFloat));
  archive.write("state", at::tensor({static_cast<double>(o.iteration), o.lr_scale, o.has_prior ? 1.0 : 0.0},
                                    at::kDouble));
  write_file_atomically(path, [&archive](std::ostream& out) { archive.save_to(out); });
}

namespace {

torch::serialize::InputArchive open_checkpoint(const std::filesystem::path& path) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path.string());
  } catch (const c10::Error&) {
    throw InputError("'" + path.string() + "' is not a TextR3Mesh checkpoint (or it is damaged)");
  }
  return archive;
}

}  // namespace

StylizeConfig Session::checkpoint_config(const std::filesystem::path& path) {
  torch::serialize::InputArchive archive = open_checkpoint(path);
  c10::IValue config;
  archive.read("config", config);
  return config_from_json(config.toStringRef());
}

std::unique_ptr<Session> Session::resume(const std::filesystem::path& path, std::unique_ptr<Guidance> guidance) {
  if (!guidance) throw InputError("a resumed stylization needs guidance");
  torch::serialize::InputArchive archive = open_checkpoint(path);
  std::unique_ptr<Session> session(new Session());
  c10::IValue config, history;
  archive.read("config", config);
  archive.read("history", history);
  session->config_ = config_from_json(config.toStringRef());
  at::Tensor transform, vertices, faces, ids;
  archive.read("transform", transform);
  session->transform_.center = Vec3(transform[0].item<float>(), transform[1].item<float>(), transform[2].item<float>());
  session->transform_.scale = transform[3].item<float>();
  archive.read("mesh.vertices", vertices);
  archive.read("mesh.faces", faces);
  archive.read("mesh.ids", ids);
  Mesh base = from_tensors(vertices, faces, ids);
  base.reserve_ids(static_cast<VertexId>(read_scalar<int64_t>(archive, "mesh.next_id")));
  session->opt_ = std::make_unique<Optimizer>(std::move(base), session->config_, std::move(guidance));
  Optimizer& o = *session->opt_;
  {
    torch::NoGradGuard no_grad;
    for (auto& [name, tensor] : o.nsf.named_state()) {
      at::Tensor saved;
      archive.read("nsf." + name, saved, !tensor.requires_grad());
      tensor.copy_(saved);
    }
  }
  torch::serialize::InputArchive adam;
  archive.read("adam", adam);
  o.adam.load(adam);
  at::Tensor prior_ids, prior_lengths, state;
  archive.read("prior.ids", prior_ids);
  archive.read("prior.lengths", prior_lengths);
  o.prior.ids.assign(prior_ids.data_ptr<int64_t>(), prior_ids.data_ptr<int64_t>() + prior_ids.numel());
  o.prior.lengths.assign(prior_lengths.data_ptr<float>(), prior_lengths.data_ptr<float>() + prior_lengths.numel());
  archive.read("state", state);
  o.iteration = static_cast<int64_t>(state[0].item<double>());
  o.lr_scale = state[1].item<double>();
  o.has_prior = state[2].item<double>() != 0.0;
  o.history = parse_log_jsonl(history.toStringRef());
  {
    // The snapshot of the checkpointed iteration, as the interrupted run published it.
    torch::NoGradGuard no_grad;
    const StylizeConfig& c = session->config_;
    const Stylized now = stylize(o.nsf, to_tensors(o.base), std::max<int64_t>(0, o.iteration - 1), c.iterations,
                                 normal_weight(std::max<int64_t>(1, o.iteration), c.normal_r));
    o.stylized = now.vertices;
    o.colors = now.colors;
  }
  session->publish(nullptr, at::Tensor());
  return session;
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
