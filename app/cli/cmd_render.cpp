// textr3mesh-cli render MESH --out DIR: images through the differentiable
// rasterizer (view_000.png ...) and the camera of each view (views.json);
// with --turntable N, N frames around the up axis as one animated GIF.
#include <ATen/ATen.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "r3m/core/angles.h"
#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/render/gif.h"
#include "r3m/render/image_io.h"
#include "r3m/render/renderer.h"
#include "r3m/render/turntable.h"
#include "r3m/render/views.h"

namespace r3m::cli {

namespace {

struct RenderArgs {
  std::string mesh;
  bool lenient = false;
  std::string out;
  int size = 224;
  int views = 0;  // 0: one view, or as many as --azim/--elev list
  std::vector<double> azim, elev;
  double radius = 1.5;
  double fov = 60.0;
  std::vector<double> background{1.0, 1.0, 1.0};
  std::uint64_t seed = 0;
  std::string mode = "shaded";
  bool no_normalize = false;
  bool no_antialias = false;
  bool no_cull = false;
  bool perspective_correct = false;
  int turntable = 0;  // > 0: that many frames around the up axis, as one GIF at --out
  bool grey = false;
  double fps = 12;
};

RenderMode parse_mode(const std::string& m) {
  if (m == "shaded") return RenderMode::Shaded;
  if (m == "normals") return RenderMode::Normals;
  if (m == "depth") return RenderMode::Depth;
  if (m == "faceid") return RenderMode::FaceId;
  throw ConfigError("--mode must be shaded, normals, depth or faceid, got " + m);
}

// A list of length 1 or n, broadcast to n.
at::Tensor broadcast_list(const std::vector<double>& v, int64_t n, const char* name) {
  if (v.empty()) return at::zeros({n}, at::kFloat);
  if (v.size() == 1) return at::full({n}, v[0] * kRadiansPerDegree, at::kFloat);
  if (static_cast<int64_t>(v.size()) != n)
    throw ConfigError(fmt::format("--{} has {} values but there are {} views", name, v.size(), n));
  return at::tensor(v, at::kDouble).mul(kRadiansPerDegree).to(at::kFloat);
}

ViewSet choose_views(const RenderArgs& a) {
  if (a.views < 0) throw ConfigError("--views must be >= 1, got " + std::to_string(a.views));
  if (!(a.radius > 0.0)) throw ConfigError("--radius must be > 0, got " + std::to_string(a.radius));
  if (a.azim.empty() && a.elev.empty()) {
    FrontViewOptions fo;
    fo.n_views = a.views == 0 ? 1 : a.views;
    fo.radius = a.radius;
    return sample_front_views(fo, a.seed);
  }
  const int64_t n = static_cast<int64_t>(std::max(a.azim.size(), a.elev.size()));
  if (a.views != 0 && a.views != n)
    throw ConfigError(fmt::format("--views {} disagrees with the {} angles given by --azim/--elev", a.views, n));
  return {broadcast_list(a.azim, n, "azim"), broadcast_list(a.elev, n, "elev"), at::full({n}, a.radius, at::kFloat),
          false};
}

RenderOptions render_options(const RenderArgs& a) {
  if (a.background.size() != 3)
    throw ConfigError(fmt::format("--background needs 3 values r,g,b, got {}", a.background.size()));
  for (double c : a.background)
    if (!(c >= 0.0 && c <= 1.0)) throw ConfigError(fmt::format("--background values must be in [0,1], got {}", c));
  RenderOptions o;
  o.size = a.size;
  o.mode = parse_mode(a.mode);
  o.antialias = !a.no_antialias;
  o.cull_backfaces = !a.no_cull;
  o.perspective_correct = a.perspective_correct;
  o.background = {a.background[0], a.background[1], a.background[2]};
  return o;
}

nlohmann::json matrix_json(const at::Tensor& m) {
  nlohmann::json rows = nlohmann::json::array();
  const at::Tensor d = m.to(at::kDouble).contiguous();
  for (int64_t r = 0; r < d.size(0); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int64_t c = 0; c < d.size(1); ++c) row.push_back(d[r][c].item<double>());
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json views_json(const RenderArgs& a, const ViewSet& vs, const Cameras& cams) {
  nlohmann::json views = nlohmann::json::array();
  for (int64_t i = 0; i < cams.size(); ++i)
    views.push_back({{"file", fmt::format("view_{:03d}.png", i)},
                     {"azim_deg", vs.azim[i].item<double>() / kRadiansPerDegree},
                     {"elev_deg", vs.elev[i].item<double>() / kRadiansPerDegree},
                     {"radius", vs.radius[i].item<double>()},
                     {"eye", {cams.eye[i][0].item<double>(), cams.eye[i][1].item<double>(), cams.eye[i][2].item<double>()}},
                     {"view", matrix_json(cams.view[i])},
                     {"proj", matrix_json(cams.proj[i])}});
  return {{"mesh", a.mesh}, {"size", a.size}, {"mode", a.mode}, {"fov_deg", a.fov}, {"normalized", !a.no_normalize},
          {"antialias", !a.no_antialias}, {"seed", a.seed}, {"views", views}};
}

void check_out_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    throw NotAFileError("--out " + dir.string() + " exists and is not a directory; choose another path");
}

bool ends_with_gif(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension == ".gif";
}

TurntableOptions turntable_options(const RenderArgs& a) {
  if (a.views != 0 || !a.azim.empty())
    throw ConfigError("--turntable sets the views itself; drop --views and --azim");
  if (a.elev.size() > 1) throw ConfigError("--turntable takes one --elev, got " + std::to_string(a.elev.size()));
  // The frames are held in memory (float RGB) until the GIF is encoded.
  if (static_cast<double>(a.turntable) * a.size * a.size > 5e7)
    throw ConfigError(fmt::format("--turntable {} at --size {} is more than 5e7 pixels; fewer frames or a smaller size",
                                  a.turntable, a.size));
  if (!(a.fps > 0 && a.fps <= 100)) throw ConfigError(fmt::format("--fps must be in (0, 100], got {}", a.fps));
  if (!ends_with_gif(a.out))
    throw ConfigError("--out '" + a.out + "' must name a .gif file with --turntable (e.g. --out spin.gif)");
  TurntableOptions o;
  o.frames = a.turntable;
  if (!a.elev.empty()) o.elev_deg = a.elev[0];
  o.radius = a.radius;
  o.fov_deg = a.fov;
  o.render = render_options(a);
  return o;
}

int run_turntable(const RenderArgs& a) {
  const TurntableOptions options = turntable_options(a);
  GifOptions gif;
  gif.delay_cs = std::max(1, static_cast<int>(std::lround(100.0 / a.fps)));
  const std::filesystem::path out = a.out;
  std::error_code ec;
  if (std::filesystem::is_directory(out, ec)) throw NotAFileError("--out '" + a.out + "' is a folder; name a .gif file");
  BuiltMesh built = load_mesh(a.mesh, LoadOptions{a.lenient});
  if (!a.no_normalize) normalize(built.mesh);
  const MeshTensors t = to_tensors(built.mesh);
  const at::Tensor frames = turntable_frames(t.vertices, t.faces, a.grey ? at::Tensor() : t.colors, options);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path(), ec);
  write_gif(out, frames, gif);
  return 0;
}

int run_render(const RenderArgs& a) {
  if (a.turntable != 0) return run_turntable(a);
  const RenderOptions options = render_options(a);
  const ViewSet vs = choose_views(a);
  PerspectiveOptions po;
  po.fov_y_deg = a.fov;
  const Cameras cams = orbit_cameras(vs.radius, vs.elev, vs.azim, po);
  check_out_dir(a.out);
  BuiltMesh built = load_mesh(a.mesh, LoadOptions{a.lenient});
  if (!a.no_normalize) normalize(built.mesh);
  const MeshTensors t = to_tensors(built.mesh);
  at::NoGradGuard no_grad;
  const RenderResult result = render(t.vertices, t.faces, a.grey ? at::Tensor() : t.colors, cams, options);
  std::filesystem::create_directories(a.out);
  for (int64_t i = 0; i < cams.size(); ++i)
    write_png(std::filesystem::path(a.out) / fmt::format("view_{:03d}.png", i), result.image[i]);
  write_file_atomically(std::filesystem::path(a.out) / "views.json", views_json(a, vs, cams).dump(2) + "\n");
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* sub = app.add_subcommand("render", "Render a mesh through the differentiable rasterizer");
  sub->add_option("mesh", args->mesh, "Mesh file (.obj, .ply, .off, .stl)")->required();
  add_lenient_flag(sub, args->lenient);
  sub->add_option("--out", args->out, "Output folder for view_NNN.png and views.json (a .gif with --turntable)")
      ->required();
  sub->add_option("--turntable", args->turntable, "N frames around the up axis as one animated GIF at --out")
      ->check(CLI::Range(1, 720));
  sub->add_option("--fps", args->fps, "Turntable frames per second (default 12)");
  sub->add_flag("--grey", args->grey, "Ignore vertex colors: grey 0.5, the geometry alone");
  sub->add_option("--size", args->size, "Image width and height in pixels")->check(CLI::Range(1, 4096));
  sub->add_option("--views", args->views, "Number of views (sampled around the front view unless --azim/--elev)");
  sub->add_option("--azim", args->azim, "Azimuth(s) in degrees, comma-separated")->delimiter(',');
  sub->add_option("--elev", args->elev, "Elevation(s) in degrees, comma-separated")->delimiter(',');
  sub->add_option("--radius", args->radius, "Camera distance from the origin (default 1.5)");
  sub->add_option("--fov", args->fov, "Vertical field of view in degrees (default 60)");
  sub->add_option("--background", args->background, "Background color r,g,b in [0,1] (default 1,1,1)")
      ->delimiter(',');
  sub->add_option("--seed", args->seed, "Seed of the view sampler");
  sub->add_option("--mode", args->mode, "shaded, normals, depth or faceid")
      ->check(CLI::IsMember({"shaded", "normals", "depth", "faceid"}));
  sub->add_flag("--no-normalize", args->no_normalize, "Render the mesh as is (no unit-box normalization)");
  sub->add_flag("--no-antialias", args->no_antialias, "Hard silhouettes (Text2Mesh-exact)");
  sub->add_flag("--no-cull", args->no_cull, "Rasterize back faces too");
  sub->add_flag("--perspective-correct", args->perspective_correct, "Perspective-correct barycentrics");
  return {sub, [args] { return run_render(*args); }};
}

}  // namespace r3m::cli
