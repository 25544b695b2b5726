// textr3mesh-cli fetch-model NAME: downloads OpenAI's released weights and the
// BPE vocabulary into the cache, with a progress bar on stderr.
#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "cli_common.h"
#include "r3m/clip/fetch.h"

namespace r3m::cli {

namespace {

struct FetchArgs {
  std::string name;
  std::string cache_dir;
};

// Redraws one progress line per file; stderr keeps stdout for the paths.
class ProgressBar {
 public:
  void update(const std::string& file, uint64_t done, uint64_t total) {
    if (done == 0 && total == 0) return;  // nothing known yet (and nothing at all when offline)
    const int percent = total > 0 ? static_cast<int>(100 * done / total) : 0;
    if (file == file_ && percent == percent_) return;
    if (!file_.empty() && file != file_) std::fputc('\n', stderr);
    file_ = file;
    percent_ = percent;
    const int filled = percent / 4;
    std::fprintf(stderr, "\r%-24s [%s%s] %3d%% %.1f/%.1f MB", file.c_str(), std::string(filled, '#').c_str(),
                 std::string(25 - filled, ' ').c_str(), percent, done / 1e6, total / 1e6);
    std::fflush(stderr);
  }
  void finish() {
    if (!file_.empty()) std::fputc('\n', stderr);
  }

 private:
  std::string file_;
  int percent_ = -1;
};

}  // namespace

Command add_fetch_model_command(CLI::App& app) {
  auto args = std::make_shared<FetchArgs>();
  CLI::App* sub = app.add_subcommand("fetch-model", "Download official CLIP weights and vocabulary (sha256-verified)");
  sub->add_option("name", args->name, "ViT-B/32, ViT-B/16, ViT-L/14 or ViT-L/14@336px")->required();
  sub->add_option("--cache-dir", args->cache_dir, "Target folder (default: $XDG_CACHE_HOME/textr3mesh)");
  return {sub, [args] {
            auto bar = std::make_shared<ProgressBar>();
            clip::FetchOptions options;
            options.cache_dir = args->cache_dir;
            options.progress = [bar](const std::string& f, uint64_t done, uint64_t total) { bar->update(f, done, total); };
            try {
              const clip::FetchedModel fetched = clip::fetch_model(args->name, options);
              bar->finish();
              print(fmt::format("weights {}\nvocab {}\n", fetched.weights.string(), fetched.vocab.string()));
            } catch (...) {
              bar->finish();
              throw;
            }
            return 0;
          }};
}

}  // namespace r3m::cli
