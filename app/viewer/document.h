#pragma once
/// The mesh the user opened: as loaded, in the unit box the optimizer uses
/// (display, ghost), and as a Snapshot so the viewport and the heatmap work
/// before any run.
#include <memory>
#include <string>

#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh.h"
#include "r3m/mesh/stats.h"
#include "r3m/remesh/remesh.h"
#include "r3m/stylize/session.h"

namespace r3m::viewer {

struct Document {
  std::string path;
  Mesh input;       ///< input coordinates, repaired by the loader
  Mesh normalized;  ///< unit box (the frame of every Snapshot)
  NormalizeTransform transform;
  MeshStats stats;
  std::string load_report;                  ///< what the loader repaired or (lenient) accepted, one line ("" = nothing)
  std::shared_ptr<const Snapshot> preview;  ///< the input as an iteration-0 snapshot
};

/// Loads and prepares a mesh; throws r3m::Error subclasses with one line.
std::unique_ptr<Document> open_document(const std::string& path, const LoadOptions& options = {});

/// The input as a snapshot: its own positions, grey, with its density field.
std::shared_ptr<const Snapshot> preview_snapshot(const Mesh& normalized, const RemeshOptions& options);

/// One remesh pass on a copy of the normalized input: where the method would
/// split, collapse and flip before any stylization (markers of iteration 0).
RemeshReport preview_remesh(const Document& document, const RemeshOptions& options);

}  // namespace r3m::viewer
