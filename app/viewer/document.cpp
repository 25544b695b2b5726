#include "document.h"

#include <ATen/ATen.h>

#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/remesh/density.h"

namespace r3m::viewer {

namespace {

std::string join_warnings(const ValidationReport& report) {
  std::string line;
  for (const std::string& w : report.warnings) line += (line.empty() ? "" : "; ") + w;
  return line;
}

}  // namespace

std::unique_ptr<Document> open_document(const std::string& path, const LoadOptions& options) {
  BuiltMesh built = load_mesh(path, options);
  auto doc = std::make_unique<Document>();
  doc->path = path;
  doc->stats = compute_stats(built.mesh);
  doc->load_report = join_warnings(built.report);
  doc->normalized = built.mesh;
  doc->transform = normalize(doc->normalized);
  doc->input = std::move(built.mesh);
  doc->preview = preview_snapshot(doc->normalized, RemeshOptions{});
  return doc;
}

std::shared_ptr<const Snapshot> preview_snapshot(const Mesh& normalized, const RemeshOptions& options) {
  const MeshTensors m = to_tensors(normalized);
  auto snap = std::make_shared<Snapshot>();
  snap->vertices = m.vertices;
  snap->base_vertices = m.vertices;
  snap->faces = m.faces;
  snap->ids = m.ids;
  snap->colors = m.colors.defined() ? m.colors : at::full({m.vertices.size(0), 3}, 0.5f, at::kFloat);
  const DensityField field = compute_density(normalized, m.vertices, options.density);
  snap->mean_length = at::tensor(field.mean_length, at::kFloat);
  snap->complexity = at::tensor(field.complexity, at::kFloat);
  snap->ratio = at::tensor(field.ratio, at::kFloat);
  return snap;
}

RemeshReport preview_remesh(const Document& document, const RemeshOptions& options) {
  Mesh copy = document.normalized;
  const at::Tensor positions = to_tensors(copy).vertices;
  return remesh(copy, positions, options);
}

}  // namespace r3m::viewer
