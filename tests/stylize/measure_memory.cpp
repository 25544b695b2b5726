// One memory measurement of a stylization iteration, in a process of its own
// (peak resident memory only grows, so each size needs a fresh process):
//   r3m_measure_memory GUIDANCE PRECISION LEVEL VIEWS RENDER_SIZE
//   r3m_measure_memory --report     (docs/memory.md, from the model's data)
// GUIDANCE: target (no CLIP), tiny (tests' tiny CLIP) or vitb32 (ViT-B/32-
// shaped random weights); PRECISION: fp32 or bf16; LEVEL: the icosphere's
// subdivision level (its vertex count is 10 x 4^level + 2); VIEWS per set.
// Prints one row of engine/stylize/src/memory_measurements.inc:
// precision, vertices, images, render_size, elements, parameters, resident_mib, address_mib
// where the last two are the peak over three iterations less the use before
// the first (the process's state after loading the mesh and the guidance).
#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "../clip/random_vit.h"
#include "r3m/clip/clip.h"
#include "r3m/core/errors.h"
#include "r3m/core/memory.h"
#include "r3m/core/runtime.h"
#include "r3m/guidance/clip_guidance.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/primitives.h"
#include "r3m/stylize/memory_model.h"
#include "r3m/stylize/session.h"

namespace {

const std::string kData = R3M_SHARED_DATA;

std::unique_ptr<r3m::Guidance> guidance_named(const std::string& name, r3m::Precision precision) {
  if (name == "target") return std::make_unique<r3m::TargetMeshGuidance>(r3m::make_cube());
  r3m::clip::ClipOptions options;
  options.precision = precision;
  const std::string vocab = kData + "/clip/bpe_simple_vocab_16e6.txt.gz";
  if (name == "tiny") {
    return r3m::ClipGuidance::from_text(r3m::clip::Clip::load(kData + "/clip/tiny-clip.pt", vocab, options), "a candle");
  }
  if (name == "vitb32") {
    return r3m::ClipGuidance::from_text(
        r3m::clip::Clip(r3m::clip::Tokenizer::load(vocab),
                        r3m::clip::ClipModel::from_state_dict(r3m::testing::vit_b32_weights(), options)),
        "a candle");
  }
  throw r3m::ConfigError("guidance must be target, tiny or vitb32, got '" + name + "'");
}

const char* guidance_of(std::int64_t retained_elements) {
  return retained_elements == 0 ? "target" : retained_elements < 100000 ? "tiny CLIP" : "ViT-B/32";
}

double error_percent(double model, double measured) { return 100.0 * (model - measured) / measured; }

// docs/memory.md: the model's terms and each measurement beside its prediction.
int report() {
  std::printf(
      "# Memory\n\n"
      "What one iteration needs above the process's use before the first one\n"
      "(the mesh, the guidance and CLIP's weights are loaded by then), in MiB:\n"
      "resident memory (the peak VmHWM) and address space (VmPeak, what RLIMIT_AS\n"
      "counts). The model (engine/stylize/include/r3m/stylize/memory_model.h) is\n"
      "linear in five terms and fitted by least squares of the relative error,\n"
      "per precision, on the rows below of 10,000 vertices and more (a run\n"
      "meets its limits there); below, it gives the smallest iteration measured.\n"
      "A run checks it before its first iteration and caps every remesh pass\n"
      "with it (`memory_check`, on by default): an iteration's need x %.2f +\n"
      "%.0f MiB must fit in the smallest of MemAvailable, the cgroup's limit (v2\n"
      "memory.max, v1 memory.limit_in_bytes) less its use, and RLIMIT_AS less\n"
      "VmSize.\n\n"
      "A pass may grow the mesh only as far as the whole iteration at the new\n"
      "size fits, as if nothing were held: the blocks a smaller iteration freed\n"
      "are too small for the larger one's tensors (the horse's pass from 21,867\n"
      "to 84,244 vertices grew the address space by about the larger iteration's\n"
      "need, and counting only the difference ran out of memory one iteration\n"
      "later). The cap is said once in the log, the CLI's output and the viewer's\n"
      "log: `remesh budget capped at N vertices (the run's is M): X free (limit)`.\n\n"
      "An allocation that fails anyway (std::bad_alloc, libtorch's \"can't\n"
      "allocate memory\") is an OutOfMemoryError: one line with the stage, the\n"
      "iteration, the vertex count, the size asked for and what to lower. The\n"
      "CLI exits 2 and keeps its last checkpoint (one is written before every\n"
      "remesh pass); the viewer shows the line in its banner and keeps the run,\n"
      "which Resume continues; a batch marks the job failed and runs the next.\n"
      "A pass that runs out of memory is undone and the run goes on at its size.\n\n"
      "Where a library cannot fail cleanly: OpenBLAS spins forever when the mmap\n"
      "of a thread's first buffer fails (blas_memory_alloc, seen under\n"
      "RLIMIT_AS), and oneDNN has written through a null pointer after a failed\n"
      "allocation (a segfault in libdnnl.so). Both allocate in an iteration's\n"
      "matmuls, so the check before the first iteration and the cap of each pass\n"
      "keep a run from reaching them, and the model itself is solved without BLAS.\n\n"
      "Generated by `./scripts/measure_memory.sh` (every row a fresh process of\n"
      "`r3m_measure_memory`: three iterations on an icosphere, remeshing off).\n\n",
      r3m::kMemoryMargin, r3m::kMemoryReserveMib);
  for (const r3m::Precision p : {r3m::Precision::Float32, r3m::Precision::BFloat16}) {
    const r3m::MemoryTerms t = r3m::memory_terms(p);
    std::printf("%s terms (resident / address MiB): constant %.0f / %.0f, per 10k vertices %.1f / %.1f, "
                "per 500k image-pixels %.1f / %.1f, "
                "per 1e8 guidance elements %.1f / %.1f, per 1e8 guidance weights %.1f / %.1f\n\n",
                r3m::precision_name(p), t.resident[0], t.address[0], t.resident[1], t.address[1], t.resident[2],
                t.address[2], t.resident[3], t.address[3], t.resident[4], t.address[4]);
  }
  std::printf("| guidance | precision | vertices | images | px | resident | model | error | address | model | error |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  double worst = 0, worst_fitted = 0;
  for (const r3m::MemoryMeasurement& m : r3m::memory_measurements()) {
    const r3m::MemoryNeed model = r3m::projected_iteration_memory(m.shape);
    const double error = error_percent(model.resident, m.measured.resident);
    worst = std::max(worst, std::abs(error));
    if (m.shape.vertices >= 10000) worst_fitted = std::max(worst_fitted, std::abs(error));
    std::printf("| %s | %s | %lld | %lld | %lld | %.0f | %.0f | %+.1f %% | %.0f | %.0f | %+.1f %% |\n",
                guidance_of(m.shape.retained_elements), r3m::precision_name(m.shape.precision),
                static_cast<long long>(m.shape.vertices), static_cast<long long>(m.shape.images),
                static_cast<long long>(m.shape.render_size), m.measured.resident, model.resident, error,
                m.measured.address, model.address, error_percent(model.address, m.measured.address));
  }
  std::printf("\nLargest resident error: %.1f %% over the rows of 10,000 vertices and more, %.1f %% over all.\n",
              worst_fitted, worst);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--report") return report();
  if (argc != 6) {
    std::fprintf(stderr, "usage: r3m_measure_memory target|tiny|vitb32 fp32|bf16 LEVEL VIEWS RENDER_SIZE\n");
    return 2;
  }
  try {
    r3m::tune_allocator();  // as the CLI and the viewer do
    r3m::set_compute_threads(0);
    r3m::StylizeConfig config;
    config.precision = std::string(argv[2]) == "bf16" ? r3m::Precision::BFloat16 : r3m::Precision::Float32;
    config.n_views = std::atoi(argv[4]);
    config.render_size = std::atoi(argv[5]);
    config.remesh = false;
    config.memory_check = false;  // measure the run the model would refuse, too
    auto guidance = guidance_named(argv[1], config.precision);
    r3m::Session session(r3m::make_icosphere(std::atoi(argv[3])), config, std::move(guidance));
    session.set_snapshot_fields(false);  // as the CLI does
    const r3m::RunShape shape = session.run_shape();
    malloc_trim(0);  // what loading freed stays in the heap otherwise, and the iteration would reuse it unseen
    const r3m::MemoryUse before = r3m::memory_use();
    for (int i = 0; i < 3; ++i) session.step();
    const r3m::MemoryUse after = r3m::memory_use();
    std::printf("{Precision::%s, %lld, %lld, %lld, %lld, %lld, %.1f, %.1f},\n",
                shape.precision == r3m::Precision::BFloat16 ? "BFloat16" : "Float32", static_cast<long long>(shape.vertices),
                static_cast<long long>(shape.images), static_cast<long long>(shape.render_size),
                static_cast<long long>(shape.retained_elements), static_cast<long long>(shape.guidance_parameters),
                after.peak_resident - before.resident,
                after.peak_address - before.address);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "r3m_measure_memory: %s\n", r3m::first_line(e).c_str());
    return 2;
  }
  return 0;
}
