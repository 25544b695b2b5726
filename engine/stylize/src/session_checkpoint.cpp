// Session::save_checkpoint and Session::resume: checkpoint.pt's records
// (checkpoint_reader.h's key table) written and read back, every record
// checked before it reaches the session.
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "checkpoint_reader.h"
#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/core/printable.h"
#include "r3m/stylize/run_log.h"
#include "session_optimizer.h"

namespace r3m {

namespace {

namespace fs = std::filesystem;

at::Tensor ids_tensor(const std::vector<VertexId>& ids) {
  std::vector<int64_t> v(ids.begin(), ids.end());
  return at::tensor(v, at::kLong);
}

using detail::CheckpointReader;
using detail::shape_text;
namespace checkpoint_key = detail::checkpoint_key;
using detail::kCheckpointFormat;

void require_finite(CheckpointReader& reader, const at::Tensor& t, const std::string& key) {
  if (!at::isfinite(t).all().item<bool>()) reader.fail("has NaN or infinite values in '" + key + "'");
}

// Vertex ids of a per-vertex record lie in [0, mesh.next_id), as mesh.ids must (restore_mesh).
void require_mesh_ids(CheckpointReader& reader, const at::Tensor& ids, const Mesh& mesh, const std::string& key) {
  if (ids.numel() > 0 &&
      (ids.min().item<int64_t>() < 0 || ids.max().item<int64_t>() >= static_cast<int64_t>(mesh.next_id())))
    reader.fail("has vertex ids outside [0, mesh.next_id) in '" + key + "'");
}

// The mesh of a checkpoint passes the checks a loaded mesh does before
// OpenMesh sees it (which asserts on a repeated corner).
Mesh restore_mesh(CheckpointReader& reader) {
  const at::Tensor vertices = reader.tensor(checkpoint_key::kMeshVertices, at::kFloat, {-1, 3});
  const int64_t n = vertices.size(0);
  const at::Tensor faces = reader.tensor(checkpoint_key::kMeshFaces, at::kLong, {-1, 3});
  const at::Tensor ids = reader.tensor(checkpoint_key::kMeshIds, at::kLong, {n});
  const int64_t next_id = reader.tensor(checkpoint_key::kMeshNextId, at::kLong, {1}).item<int64_t>();
  if (n == 0 || faces.size(0) == 0) reader.fail("holds an empty mesh");
  require_finite(reader, vertices, "mesh.vertices");
  const int64_t* f = faces.data_ptr<int64_t>();
  for (int64_t i = 0; i < faces.size(0); ++i) {
    const int64_t a = f[3 * i], b = f[3 * i + 1], c = f[3 * i + 2];
    if (std::min({a, b, c}) < 0 || std::max({a, b, c}) >= n)
      reader.fail("has face " + std::to_string(i) + " referencing a vertex outside [0, " + std::to_string(n) + ")");
    if (a == b || b == c || a == c) reader.fail("has a degenerate face " + std::to_string(i) + " (repeated corner)");
  }
  if (ids.numel() > 0 && (ids.min().item<int64_t>() < 0 || ids.max().item<int64_t>() >= next_id))
    reader.fail("has vertex ids outside [0, mesh.next_id)");
  try {
    Mesh base = from_tensors(vertices, faces, ids);
    base.reserve_ids(static_cast<VertexId>(next_id));
    return base;
  } catch (const Error& e) {
    reader.fail(std::string("holds a mesh that is not valid (") + e.what() + ")");
  }
}

// The history is one entry per iteration 1..n, and its last entry describes
// the stored mesh: a duplicated iteration or a mesh spliced from another run
// is refused.
void check_history(CheckpointReader& reader, const IterationHistory& history, int64_t iteration, const Mesh& base) {
  if (static_cast<int64_t>(history.size()) != iteration)
    reader.fail("has " + std::to_string(history.size()) + " history entries for " + std::to_string(iteration) +
                " iterations");
  for (size_t i = 0; i < history.size(); ++i) {
    if (history[i].iteration != static_cast<int64_t>(i) + 1)
      reader.fail("has history entry " + std::to_string(i + 1) + " for iteration " +
                  std::to_string(history[i].iteration) + " (duplicated or missing iterations)");
  }
  if (!history.empty() && (history.back().vertices != base.n_vertices() || history.back().faces != base.n_faces()))
    reader.fail("holds a mesh of " + std::to_string(base.n_vertices()) + " vertices where its history ends at " +
                std::to_string(history.back().vertices) + " (a mesh of another run?)");
}

NormalizeTransform restore_transform(CheckpointReader& reader) {
  const at::Tensor t = reader.tensor(checkpoint_key::kTransform, at::kFloat, {4});
  require_finite(reader, t, "transform");
  NormalizeTransform transform;
  transform.center = Vec3(t[0].item<float>(), t[1].item<float>(), t[2].item<float>());
  transform.scale = t[3].item<float>();
  if (!(transform.scale > 0)) reader.fail("has a transform scale that is not > 0");
  return transform;
}

void restore_style_field(CheckpointReader& reader, NeuralStyleField& nsf, torch::optim::Adam& adam) {
  try {
    torch::NoGradGuard no_grad;
    for (auto& [name, tensor] : nsf.named_state()) {
      const at::Tensor saved =
          reader.tensor(checkpoint_key::kNsfPrefix + name, tensor.scalar_type(), tensor.sizes().vec());
      require_finite(reader, saved, "nsf." + name);
      tensor.copy_(saved);
    }
    detail::restore_adam(reader, adam);
  } catch (const c10::Error& e) {
    reader.fail("has a style field or optimizer state that cannot be restored (" +
                first_line(e.what_without_backtrace()) + ")");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    reader.fail("has a style field or optimizer state that cannot be restored (" + first_line(e.what()) + ")");
  }
}

// A count stored as a double in "state": an integer in [lowest, 1e12].
double whole_number(CheckpointReader& reader, const at::Tensor& state, int64_t at, double lowest,
                    const std::string& what) {
  const double x = state[at].item<double>();
  if (x < lowest || x > 1e12 || x != std::floor(x)) reader.fail("has " + what);
  return x;
}

// "state": iteration, lr scale, has-prior flag, then the input's vertex
// count (since the vertex budget) and edge count (since the subdivision
// cap). Returns the iteration; the prior is read first, as it was written.
int64_t restore_state(CheckpointReader& reader, double& lr_scale, RemeshState& r) {
  const at::Tensor prior_ids = reader.tensor(checkpoint_key::kPriorIds, at::kLong, {-1});
  const at::Tensor prior_lengths = reader.tensor(checkpoint_key::kPriorLengths, at::kFloat, {prior_ids.numel()});
  const at::Tensor state = reader.tensor(checkpoint_key::kState, at::kDouble, {-1});
  if (state.numel() < 3 || state.numel() > 5) reader.fail("has a 'state' record of " + shape_text(state));
  require_finite(reader, state, "state");
  r.prior.ids.assign(prior_ids.data_ptr<int64_t>(), prior_ids.data_ptr<int64_t>() + prior_ids.numel());
  r.prior.lengths.assign(prior_lengths.data_ptr<float>(), prior_lengths.data_ptr<float>() + prior_lengths.numel());
  const auto iteration =
      static_cast<int64_t>(whole_number(reader, state, 0, 0, "an iteration count that is not a non-negative integer"));
  lr_scale = state[1].item<double>();
  r.has_prior = state[2].item<double>() != 0.0;
  // Checkpoints before the vertex budget existed: the budget counts from now.
  if (state.numel() > 3) {
    r.input_vertices = static_cast<std::size_t>(
        whole_number(reader, state, 3, 1, "an input vertex count that is not a positive integer"));
    r.input_edges = 0;  // a 4-value state predates the subdivision cap
  }
  if (state.numel() > 4) {
    r.input_edges = static_cast<std::size_t>(
        whole_number(reader, state, 4, 0, "an input edge count that is not a non-negative integer"));
  }
  return iteration;
}

// Checkpoints before creases: the restored mesh's (its splits' coplanar
// halves may add some the uninterrupted run would not have).
void restore_creases(CheckpointReader& reader, RemeshState& r, const Mesh& base) {
  if (!reader.root().find(checkpoint_key::kCreases)) return;
  const at::Tensor creases = reader.tensor(checkpoint_key::kCreases, at::kLong, {-1, 2}).contiguous();
  const int64_t* id = creases.data_ptr<int64_t>();
  r.creases.clear();
  require_mesh_ids(reader, creases, base, "creases");
  for (int64_t i = 0; i < creases.size(0); ++i) {
    r.creases.insert(crease_key(static_cast<VertexId>(id[2 * i]), static_cast<VertexId>(id[2 * i + 1])));
  }
}

// Checkpoints before input-relative sizing: the restored mesh's spacing.
void restore_spacing(CheckpointReader& reader, RemeshState& r, const Mesh& base) {
  if (!reader.root().find(checkpoint_key::kSpacingIds)) return;
  const at::Tensor ids = reader.tensor(checkpoint_key::kSpacingIds, at::kLong, {-1});
  const at::Tensor lengths = reader.tensor(checkpoint_key::kSpacingLengths, at::kFloat, {ids.numel()});
  require_mesh_ids(reader, ids, base, "spacing.ids");
  require_finite(reader, lengths, "spacing.lengths");
  if (lengths.numel() > 0 && lengths.min().item<float>() < 0) reader.fail("has negative lengths in 'spacing.lengths'");
  r.spacing.ids.assign(ids.data_ptr<int64_t>(), ids.data_ptr<int64_t>() + ids.numel());
  r.spacing.lengths.assign(lengths.data_ptr<float>(), lengths.data_ptr<float>() + lengths.numel());
}

// Checkpoints before run-added collapses: every restored vertex counts as
// the input's. Checkpoints before the sizing's activity: the push starts afresh.
void restore_added_and_push(CheckpointReader& reader, RemeshState& r, const Mesh& base) {
  if (reader.root().find(checkpoint_key::kFirstAddedId)) {
    const int64_t first = reader.tensor(checkpoint_key::kFirstAddedId, at::kLong, {1}).item<int64_t>();
    if (first < 0 || static_cast<std::size_t>(first) > base.next_id()) {
      reader.fail("has a 'remesh.first_added_id' outside [0, next_id]");
    }
    r.first_added_id = static_cast<VertexId>(first);
  }
  if (!reader.root().find(checkpoint_key::kPushIds)) return;
  const at::Tensor ids = reader.tensor(checkpoint_key::kPushIds, at::kLong, {-1});
  const at::Tensor first = reader.tensor(checkpoint_key::kPushFirst, at::kFloat, {ids.numel(), 3});
  const at::Tensor second = reader.tensor(checkpoint_key::kPushSecond, at::kFloat, {ids.numel()});
  require_finite(reader, first, "push.first");
  require_finite(reader, second, "push.second");
  if (second.numel() > 0 && second.min().item<float>() < 0) reader.fail("has negative moments in 'push.second'");
  r.push = {ids.contiguous(), first.contiguous(), second.contiguous()};
}

ParsedLog restore_log(CheckpointReader& reader, const std::string& history) {
  try {
    return parse_log_jsonl(history);
  } catch (const std::exception& e) {
    reader.fail("has a history that cannot be parsed (" + first_line(e.what()) + ")");
  }
}

}  // namespace

void Session::save_checkpoint(const std::filesystem::path& path) const {
  const Optimizer& o = *opt_;
  torch::serialize::OutputArchive archive;
  archive.write(checkpoint_key::kFormat, at::tensor({kCheckpointFormat}, at::kLong));
  archive.write(checkpoint_key::kConfig, c10::IValue(config_to_json(config_)));
  archive.write(checkpoint_key::kHistory,
                c10::IValue(log_jsonl(o.history, events())));  // a resumed run keeps its events
  archive.write(checkpoint_key::kTransform,
                at::tensor({transform_.center[0], transform_.center[1], transform_.center[2], transform_.scale}));
  const MeshTensors m = to_tensors(o.base);
  archive.write(checkpoint_key::kMeshVertices, m.vertices);
  archive.write(checkpoint_key::kMeshFaces, m.faces);
  archive.write(checkpoint_key::kMeshIds, m.ids);
  archive.write(checkpoint_key::kMeshNextId, at::tensor({static_cast<int64_t>(o.base.next_id())}, at::kLong));
  for (const auto& [name, tensor] : o.nsf.named_state())
    archive.write(checkpoint_key::kNsfPrefix + name, tensor, !tensor.requires_grad());
  torch::serialize::OutputArchive adam;
  o.adam.save(adam);
  archive.write(checkpoint_key::kAdam, adam);
  const RemeshState& r = o.remesh;
  archive.write(checkpoint_key::kPriorIds, ids_tensor(r.prior.ids));
  archive.write(checkpoint_key::kPriorLengths, at::tensor(r.prior.lengths, at::kFloat));
  std::vector<int64_t> crease_ids;
  for (const auto& [a, b] : r.creases)
    crease_ids.insert(crease_ids.end(), {static_cast<int64_t>(a), static_cast<int64_t>(b)});
  archive.write(checkpoint_key::kCreases, at::tensor(crease_ids, at::kLong).view({-1, 2}));
  archive.write(checkpoint_key::kSpacingIds, ids_tensor(r.spacing.ids));
  archive.write(checkpoint_key::kSpacingLengths, at::tensor(r.spacing.lengths, at::kFloat));
  if (r.push.ids.defined()) {
    archive.write(checkpoint_key::kPushIds, r.push.ids);
    archive.write(checkpoint_key::kPushFirst, r.push.first);
    archive.write(checkpoint_key::kPushSecond, r.push.second);
  }
  archive.write(checkpoint_key::kFirstAddedId, at::tensor({static_cast<int64_t>(r.first_added_id)}, at::kLong));
  archive.write(checkpoint_key::kState,
                at::tensor({static_cast<double>(o.iteration), o.lr_scale, r.has_prior ? 1.0 : 0.0,
                            static_cast<double>(r.input_vertices), static_cast<double>(r.input_edges)},
                           at::kDouble));
  // Serialized in memory first: libtorch's zip writer throws from its
  // destructor when the stream fails mid-way (std::terminate on a full disk).
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_file_atomically(path, bytes.str());
}

StylizeConfig Session::checkpoint_config(const std::filesystem::path& path) {
  CheckpointReader reader(path);
  return reader.config();
}

std::unique_ptr<Session> Session::resume(const std::filesystem::path& path, std::unique_ptr<Guidance> guidance) {
  if (!guidance) throw InputError("a resumed stylization needs guidance");
  CheckpointReader reader(path);
  std::unique_ptr<Session> session(new Session());
  session->config_ = reader.config();
  const std::string history = reader.text(checkpoint_key::kHistory);
  session->transform_ = restore_transform(reader);
  session->opt_ = std::make_unique<Optimizer>(restore_mesh(reader), session->config_, std::move(guidance));
  Optimizer& o = *session->opt_;
  restore_style_field(reader, o.nsf, o.adam);
  o.iteration = restore_state(reader, o.lr_scale, o.remesh);
  restore_creases(reader, o.remesh, o.base);
  restore_spacing(reader, o.remesh, o.base);
  restore_added_and_push(reader, o.remesh, o.base);
  ParsedLog log = restore_log(reader, history);
  o.history = std::move(log.iterations);
  session->events_ = std::move(log.events);
  check_history(reader, o.history, o.iteration, o.base);
  remove_stale_temporaries(path.parent_path().empty() ? fs::path(".") : path.parent_path());
  {
    // The snapshot of the checkpointed iteration, as the interrupted run published it.
    torch::NoGradGuard no_grad;
    const StylizeConfig& c = session->config_;
    const detail::Stylized now =
        detail::stylize(o.nsf, o.encoding_at(std::max<int64_t>(0, o.iteration - 1), c.iterations), o.tensors.vertices,
                        o.normals, normal_weight(std::max<int64_t>(1, o.iteration), c.normal_r));
    o.stylized = now.vertices;
    o.colors = now.colors;
  }
  session->publish(nullptr, at::Tensor());
  return session;
}

}  // namespace r3m
