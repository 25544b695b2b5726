// textr3mesh-cli evaluate MESH --prompt T --model W [--json]: X-Mesh's mesh
// evaluation score (MES) of a mesh against a prompt, scored by any CLIP model.
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "r3m/clip/fetch.h"
#include "r3m/core/errors.h"
#include "r3m/eval/mes.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/render/image_io.h"

namespace r3m::cli {

namespace {

struct EvaluateArgs {
  std::string mesh;
  bool lenient = false;
  std::string prompt;
  std::string model;
  std::string vocab;
  std::string precision = "fp32";
  std::string renders;  // folder for the 24 views ("" = none)
  bool json = false;
};

// Per view, in mes_views order (elevation-major).
nlohmann::json score_json(const EvaluateArgs& a, const MesScore& score, const MesOptions& options) {
  nlohmann::json per_view = nlohmann::json::array();
  const auto azimuths = static_cast<std::size_t>(options.azimuths);
  for (std::size_t i = 0; i < score.per_view.size(); ++i)
    per_view.push_back({{"elev_deg", options.elev_deg[i / azimuths]},
                        {"azim_deg", 360.0 * static_cast<double>(i % azimuths) / static_cast<double>(azimuths)},
                        {"score", score.per_view[i]}});
  return {{"mesh", std::filesystem::absolute(a.mesh).string()}, {"prompt", a.prompt},
          {"model", std::filesystem::absolute(a.model).string()}, {"mes", score.mean}, {"views", per_view}};
}

void write_renders(const std::filesystem::path& dir, const at::Tensor& renders) {
  std::filesystem::create_directories(dir);
  for (int64_t i = 0; i < renders.size(0); ++i) write_png(dir / fmt::format("{}.png", i + 1), renders[i]);
}

int run_evaluate(const EvaluateArgs& a) {
  if (a.prompt.empty()) throw ConfigError("--prompt is empty; give the text the mesh should match");
  const BuiltMesh built = load_mesh(a.mesh, LoadOptions{a.lenient});
  const MeshTensors t = to_tensors(built.mesh);
  const clip::Clip model = clip::Clip::load(a.model, clip::vocab_path(a.vocab), clip::ClipOptions{parse_precision(a.precision)});
  const MesOptions options;
  const at::Tensor renders =
      mes_renders(t.vertices, t.faces, built.mesh.has_colors() ? t.colors : at::Tensor(),
                  mes_render_size(model, options), options);
  const MesScore score = score_renders(renders, model, a.prompt);
  if (!a.renders.empty()) write_renders(a.renders, renders);
  if (a.json) {
    print(score_json(a, score, options).dump(2) + "\n");
  } else {
    print(fmt::format("MES {:.4f} ({} views, 100 x cosine)\n", score.mean, score.per_view.size()));
  }
  return 0;
}

}  // namespace

Command add_evaluate_command(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* sub = app.add_subcommand("evaluate", "X-Mesh's MES: mean CLIP score of 24 fixed views against a prompt");
  sub->add_option("mesh", args->mesh, "Mesh file (.obj, .ply, .off, .stl); vertex colors are used when it has them")
      ->required();
  add_lenient_flag(sub, args->lenient);
  sub->add_option("--prompt", args->prompt, "The text the mesh is scored against")->required();
  sub->add_option("--model", args->model, "CLIP weights scoring it (need not be the model that stylized it)")
      ->required();
  sub->add_option("--vocab", args->vocab, "bpe_simple_vocab_16e6.txt.gz (default: the fetch-model cache)");
  sub->add_option("--precision", args->precision, "Matmul precision (auto: bf16 where the CPU runs it natively)")
      ->check(CLI::IsMember({"auto", "fp32", "bf16"}));
  sub->add_option("--renders", args->renders, "Also write the 24 views here as 1.png ... 24.png (X-Mesh's names)");
  sub->add_flag("--json", args->json, "Print the score, each view's score and its angles as JSON");
  return {sub, [args] { return run_evaluate(*args); }};
}

}  // namespace r3m::cli
