#pragma once
/// Conversions between Mesh and libtorch tensors. Row i of every tensor is the
/// i-th live (not deleted) vertex in handle order; `ids` makes that order
/// explicit so data can be matched by id after topology changes.
#include <ATen/core/Tensor.h>

#include "r3m/mesh/mesh.h"

namespace r3m {

struct MeshTensors {
  at::Tensor vertices;  ///< [n,3] float32 positions
  at::Tensor faces;     ///< [m,3] int64 row indices into `vertices`, counter-clockwise
  at::Tensor ids;       ///< [n] int64 stable vertex ids, same row order as `vertices`
  at::Tensor colors;    ///< [n,3] float32 in [0,1]; undefined when the mesh has no colors
};

/// Snapshot of a mesh as tensors (deleted elements are skipped).
MeshTensors to_tensors(const Mesh& mesh);

/// Builds a mesh from tensors. `ids` ([n] int64, unique) keeps given ids;
/// undefined means ids 0..n-1. `colors` may be undefined. Throws InputError on
/// wrong shapes or dtypes, naming the tensor.
Mesh from_tensors(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& ids = {},
                  const at::Tensor& colors = {});

/// Overwrites positions ([n,3] float, rows in to_tensors order).
void set_positions(Mesh& mesh, const at::Tensor& vertices);

/// Overwrites colors ([n,3] float in [0,1], rows in to_tensors order).
void set_colors(Mesh& mesh, const at::Tensor& colors);

/// Area-weighted unit vertex normals ([n,3]) of `vertices` ([n,3] float)
/// and `faces` ([m,3] int64); differentiable in `vertices`.
at::Tensor vertex_normals(const at::Tensor& vertices, const at::Tensor& faces);

}  // namespace r3m
