// Model downloads with libcurl: resume from a .part file with HTTP Range,
// verify sha256, rename into place. The URLs are OpenAI's release, whose path
// holds each file's sha256.
#include "r3m/clip/fetch.h"

#include <curl/curl.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

namespace r3m::clip {

namespace {

const char* kOpenAiBase = "https://openaipublic.azureedge.net/clip/models/";

KnownModel openai_model(const std::string& name, const std::string& sha, const std::string& file) {
  return {name, {kOpenAiBase + sha + "/" + file, sha, file}};
}

struct Transfer {
  std::FILE* file = nullptr;
  uint64_t offset = 0;      // bytes already in the .part file when the request started
  std::string file_name;
  const ProgressFn* progress = nullptr;
};

size_t write_body(char* data, size_t size, size_t count, void* user) {
  return std::fwrite(data, size, count, static_cast<Transfer*>(user)->file);
}

int report_progress(void* user, curl_off_t total, curl_off_t now, curl_off_t, curl_off_t) {
  auto* t = static_cast<Transfer*>(user);
  if (t->progress && *t->progress)
    (*t->progress)(t->file_name, t->offset + static_cast<uint64_t>(now),
                   total > 0 ? t->offset + static_cast<uint64_t>(total) : 0);
  return 0;
}

uint64_t file_size_or_zero(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  return ec ? 0 : size;
}

// One HTTP GET appending to `part` from its current size. Returns false when
// the server cannot resume (the caller starts over); throws on other errors.
bool fetch_into(const RemoteFile& remote, const std::filesystem::path& part, const FetchOptions& options) {
  Transfer t;
  t.offset = file_size_or_zero(part);
  t.file_name = remote.file_name;
  t.progress = &options.progress;
  std::unique_ptr<std::FILE, decltype(&std::fclose)> file(std::fopen(part.c_str(), "ab"), &std::fclose);
  if (!file) throw FileAccessError("cannot write " + part.string() + "; check the cache folder's permissions");
  t.file = file.get();
  std::unique_ptr<CURL, decltype(&curl_easy_cleanup)> curl(curl_easy_init(), &curl_easy_cleanup);
  if (!curl) throw DownloadError("cannot initialise libcurl");
  CURL* handle = curl.get();
  char error[CURL_ERROR_SIZE] = {0};
  curl_easy_setopt(handle, CURLOPT_URL, remote.url.c_str());
  curl_easy_setopt(handle, CURLOPT_FOLLOWLOCATION, 1L);
  curl_easy_setopt(handle, CURLOPT_FAILONERROR, 1L);
  curl_easy_setopt(handle, CURLOPT_ERRORBUFFER, error);
  curl_easy_setopt(handle, CURLOPT_CONNECTTIMEOUT, options.connect_timeout_s);
  curl_easy_setopt(handle, CURLOPT_LOW_SPEED_LIMIT, 1024L);
  curl_easy_setopt(handle, CURLOPT_LOW_SPEED_TIME, options.low_speed_timeout_s);
  curl_easy_setopt(handle, CURLOPT_RESUME_FROM_LARGE, static_cast<curl_off_t>(t.offset));
  curl_easy_setopt(handle, CURLOPT_WRITEFUNCTION, &write_body);
  curl_easy_setopt(handle, CURLOPT_WRITEDATA, &t);
  curl_easy_setopt(handle, CURLOPT_NOPROGRESS, 0L);
  curl_easy_setopt(handle, CURLOPT_XFERINFOFUNCTION, &report_progress);
  curl_easy_setopt(handle, CURLOPT_XFERINFODATA, &t);
  curl_easy_setopt(handle, CURLOPT_NOSIGNAL, 1L);
  const CURLcode rc = curl_easy_perform(handle);
  long status = 0;
  curl_easy_getinfo(handle, CURLINFO_RESPONSE_CODE, &status);
  if (std::fflush(t.file) != 0) throw FileAccessError("cannot write " + part.string() + " (disk full?)");
  // 416: the .part file already holds the whole file; verification decides.
  if (rc == CURLE_HTTP_RETURNED_ERROR && status == 416) return true;
  if (rc == CURLE_RANGE_ERROR) return false;
  if (rc != CURLE_OK)
    throw DownloadError("cannot download " + remote.url + ": " + (error[0] ? error : curl_easy_strerror(rc)) +
                        (status == 0 ? " (offline? a partial download resumes next time)" : ""));
  return true;
}

}  // namespace

const std::vector<KnownModel>& known_models() {
  static const std::vector<KnownModel> models = {
      openai_model("ViT-B/32", "40d365715913c9da98579312b702a82c18be219cc2a73407c4526f58eba950af", "ViT-B-32.pt"),
      openai_model("ViT-B/16", "5806e77cd80f8b59890b7e101eabd078d9fb84e6937f9e85e4ecb61988df416f", "ViT-B-16.pt"),
      openai_model("ViT-L/14", "b8cca3fd41ae0c99ba7e8951adf17d267cdb84cd88be6f7c2e0eca1737a03836", "ViT-L-14.pt"),
      openai_model("ViT-L/14@336px", "3035c92b350959924f9f00213499208652fc7ea050643e8b385c2dac08641f02",
                   "ViT-L-14-336px.pt")};
  return models;
}

const RemoteFile& vocab_file() {
  static const RemoteFile vocab = {"https://github.com/openai/CLIP/raw/main/clip/bpe_simple_vocab_16e6.txt.gz",
                                   "924691ac288e54409236115652ad4aa250f48203de50a9e4722a6ecd48d6804a",
                                   "bpe_simple_vocab_16e6.txt.gz"};
  return vocab;
}

std::filesystem::path default_cache_dir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "textr3mesh";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".cache" / "textr3mesh";
  throw ConfigError("neither XDG_CACHE_HOME nor HOME is set; cannot choose a model cache folder");
}

std::filesystem::path vocab_path(const std::string& given) {
  return given.empty() ? default_cache_dir() / vocab_file().file_name : std::filesystem::path(given);
}

std::filesystem::path download_verified(const RemoteFile& remote, const FetchOptions& options) {
  const std::filesystem::path dir = options.cache_dir.empty() ? default_cache_dir() : options.cache_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw FileAccessError("cannot create cache folder " + dir.string() + ": " + ec.message());
  const std::filesystem::path target = dir / remote.file_name;
  if (std::filesystem::is_regular_file(target, ec) && sha256_file(target) == remote.sha256) return target;
  const std::filesystem::path part = dir / (remote.file_name + ".part");
  try {
    if (!fetch_into(remote, part, options)) {
      std::filesystem::remove(part, ec);  // no Range support: download from the start
      fetch_into(remote, part, options);
    }
  } catch (const DownloadError&) {
    if (file_size_or_zero(part) == 0) std::filesystem::remove(part, ec);  // nothing worth resuming
    throw;
  }
  const std::string digest = sha256_file(part);
  if (digest != remote.sha256) {
    std::filesystem::remove(part, ec);
    throw DownloadError("download of " + remote.url + " is corrupt (sha256 " + digest + ", expected " + remote.sha256 +
                        "); removed it, run the command again");
  }
  std::filesystem::rename(part, target, ec);
  if (ec) throw FileAccessError("cannot move " + part.string() + " to " + target.string() + ": " + ec.message());
  return target;
}

FetchedModel fetch_model(const std::string& name, const FetchOptions& options) {
  for (const KnownModel& model : known_models()) {
    if (model.name != name) continue;
    FetchedModel out;
    out.vocab = download_verified(vocab_file(), options);
    out.weights = download_verified(model.weights, options);
    return out;
  }
  std::string names;
  for (const KnownModel& model : known_models()) names += (names.empty() ? "" : ", ") + model.name;
  throw ConfigError("unknown model '" + name + "'; known models: " + names);
}

}  // namespace r3m::clip
