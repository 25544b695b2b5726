#pragma once
// Internal: the state a Session's stepping thread mutates, shared by
// session.cpp (the iteration) and session_checkpoint.cpp (save, resume).
#include <torch/torch.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>

#include "r3m/mesh/mesh_tensors.h"
#include "r3m/nsf/displacement.h"
#include "r3m/nsf/style_field.h"
#include "r3m/remesh/remesh_state.h"
#include "r3m/stylize/memory_model.h"
#include "r3m/stylize/session.h"

namespace r3m {

namespace detail {

// M^S of Eq. 2: the NSF queried at the base vertices, displaced per the schedule.
struct Stylized {
  at::Tensor vertices;  // [n,3] base + delta
  at::Tensor colors;    // [n,3]
};

// `encoding`: nsf.encode() of `vertices`.
inline Stylized stylize(const NeuralStyleField& nsf, const at::Tensor& encoding, const at::Tensor& vertices,
                        const at::Tensor& normals, double lambda) {
  const StyleSample style = nsf.decode(encoding);
  return {vertices + blend_displacement(style.displacements, normals, lambda), style.colors};
}

}  // namespace detail

/// Everything a step mutates; only the stepping thread touches it.
struct Session::Optimizer {
  Mesh base;
  NeuralStyleField nsf;
  torch::optim::Adam adam;
  std::unique_ptr<Guidance> guidance;
  MeshScorer scorer;   // empty: the run is not scored
  RemeshState remesh;  // prior, creases, spacing, push: carried from pass to pass
  int64_t iteration = 0;
  double lr_scale = 1.0;  // halved after every non-finite step
  RemeshReport last_remesh;
  int64_t last_remesh_iteration = 0;  // 0 = no pass yet
  IterationHistory history;
  at::Tensor stylized, colors;  // of the latest iteration, detached
  // Of the base mesh, which changes only in a remesh pass: rebuilt after
  // one, not every iteration (the normals alone cost as much as a small stage).
  MeshTensors tensors;
  at::Tensor normals;          // area-weighted vertex normals of `tensors`
  EdgeTopology topology;       // of its faces
  at::Tensor encoding;         // the NSF's input at its vertices, once settled (else undefined)
  int64_t encoding_total = 0;  // the run length `encoding` was computed for
  // Memory: the shape of the last iteration this process ran (checked
  // again when a live edit or a new guidance asks for more), the vertex
  // count passes are held to after one ran out of memory, and the cap the
  // log last reported.
  std::optional<RunShape> memory_held;
  std::size_t memory_cap = std::numeric_limits<std::size_t>::max();
  std::size_t reported_cap = 0;
  const char* stage = "";  // what the iteration is doing, for an out-of-memory message

  void refresh_base();
  // The NSF's input at the base vertices. Kept from the iteration on which
  // every frequency is on (early in a run) until the base or the run length
  // changes: it is a sizeable part of a bf16 iteration at large vertex counts.
  at::Tensor encoding_at(int64_t at_iteration, int64_t total);
  Optimizer(Mesh mesh, const StylizeConfig& config, std::unique_ptr<Guidance> g);
};

}  // namespace r3m
