#include "r3m/render/gif.h"

#include <ATen/ATen.h>
#include <gif_lib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"

namespace r3m {

namespace {

// Colors are binned at 5 bits per channel: 32768 bins are few enough to
// median-cut and to map through a table, and fine enough for shaded renders.
constexpr int kBits = 5;
constexpr int kLevels = 1 << kBits;
constexpr int kBins = kLevels * kLevels * kLevels;
constexpr int kPaletteSize = 256;

int bin_of(const std::uint8_t* rgb) {
  return ((rgb[0] >> (8 - kBits)) << (2 * kBits)) | ((rgb[1] >> (8 - kBits)) << kBits) | (rgb[2] >> (8 - kBits));
}

int channel_of(int bin, int c) { return (bin >> (kBits * (2 - c))) & (kLevels - 1); }

// The pixels' exact colors summed per bin, so each palette entry is the mean
// of the colors it stands for rather than a bin center.
struct Histogram {
  std::vector<std::int64_t> count = std::vector<std::int64_t>(kBins, 0);
  std::vector<std::array<double, 3>> sum = std::vector<std::array<double, 3>>(kBins, {0, 0, 0});
};

struct Box {
  std::vector<int> bins;  // occupied bins inside the box
  std::int64_t pixels = 0;
  int widest_channel = 0, width = 0;
};

Box make_box(std::vector<int> bins, const Histogram& h) {
  Box box{std::move(bins)};
  std::array<int, 3> lo{kLevels, kLevels, kLevels}, hi{-1, -1, -1};
  for (int b : box.bins) {
    box.pixels += h.count[b];
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], channel_of(b, c));
      hi[c] = std::max(hi[c], channel_of(b, c));
    }
  }
  for (int c = 0; c < 3; ++c) {
    if (hi[c] - lo[c] > box.width) box.width = hi[c] - lo[c], box.widest_channel = c;
  }
  return box;
}

// Splits the box along its widest channel at the pixel-weighted median.
std::pair<Box, Box> split(Box box, const Histogram& h) {
  const int c = box.widest_channel;
  std::sort(box.bins.begin(), box.bins.end(), [c](int a, int b) { return channel_of(a, c) < channel_of(b, c); });
  std::int64_t seen = 0;
  std::size_t cut = 1;
  for (; cut < box.bins.size(); ++cut) {
    seen += h.count[box.bins[cut - 1]];
    if (2 * seen >= box.pixels && channel_of(box.bins[cut], c) != channel_of(box.bins[cut - 1], c)) break;
  }
  while (cut < box.bins.size() && channel_of(box.bins[cut], c) == channel_of(box.bins[cut - 1], c)) ++cut;
  if (cut == box.bins.size()) cut = box.bins.size() - 1;  // width > 0: a channel value change exists before the end
  std::vector<int> low(box.bins.begin(), box.bins.begin() + static_cast<std::ptrdiff_t>(cut));
  std::vector<int> high(box.bins.begin() + static_cast<std::ptrdiff_t>(cut), box.bins.end());
  return {make_box(std::move(low), h), make_box(std::move(high), h)};
}

std::vector<std::array<std::uint8_t, 3>> median_cut(const Histogram& h) {
  std::vector<int> occupied;
  for (int b = 0; b < kBins; ++b) {
    if (h.count[b] > 0) occupied.push_back(b);
  }
  std::vector<Box> boxes{make_box(std::move(occupied), h)};
  while (boxes.size() < kPaletteSize) {
    // The box with the most pixels times extent: where a new color helps most.
    auto worst = std::max_element(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) {
      return a.pixels * a.width < b.pixels * b.width;
    });
    if (worst->width == 0) break;  // every box is one bin
    auto [low, high] = split(std::move(*worst), h);
    *worst = std::move(low);
    boxes.push_back(std::move(high));
  }
  std::vector<std::array<std::uint8_t, 3>> palette;
  for (const Box& box : boxes) {
    std::array<double, 3> sum{0, 0, 0};
    for (int b : box.bins) {
      for (int c = 0; c < 3; ++c) sum[c] += h.sum[b][c];
    }
    std::array<std::uint8_t, 3> color{};
    for (int c = 0; c < 3; ++c) color[c] = static_cast<std::uint8_t>(sum[c] / static_cast<double>(box.pixels) + 0.5);
    palette.push_back(color);
  }
  return palette;
}

// Nearest palette entry of every occupied bin's mean color.
std::vector<std::uint8_t> bin_to_index(const Histogram& h, const std::vector<std::array<std::uint8_t, 3>>& palette) {
  std::vector<std::uint8_t> index(kBins, 0);
  for (int b = 0; b < kBins; ++b) {
    if (h.count[b] == 0) continue;
    double best = std::numeric_limits<double>::max();
    for (std::size_t p = 0; p < palette.size(); ++p) {
      double d = 0;
      for (int c = 0; c < 3; ++c) {
        const double diff = h.sum[b][c] / static_cast<double>(h.count[b]) - palette[p][c];
        d += diff * diff;
      }
      if (d < best) best = d, index[b] = static_cast<std::uint8_t>(p);
    }
  }
  return index;
}

int append_bytes(GifFileType* gif, const GifByteType* data, int length) {
  static_cast<std::string*>(gif->UserData)->append(reinterpret_cast<const char*>(data), static_cast<std::size_t>(length));
  return length;
}

struct GifCloser {
  void operator()(GifFileType* gif) const {
    int error = 0;
    EGifCloseFile(gif, &error);
  }
};

void check(int status, GifFileType* gif, const char* what) {
  if (status != GIF_OK) throw InputError(std::string("GIF encoder failed at ") + what + ": " + GifErrorString(gif->Error));
}

void put_loop_extension(GifFileType* gif) {
  static const GifByteType kApp[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
  static const GifByteType kForever[] = {1, 0, 0};  // sub-block 1, loop count 0 = forever
  check(EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE), gif, "the loop extension");
  check(EGifPutExtensionBlock(gif, sizeof kApp, kApp), gif, "the loop extension");
  check(EGifPutExtensionBlock(gif, sizeof kForever, kForever), gif, "the loop extension");
  check(EGifPutExtensionTrailer(gif), gif, "the loop extension");
}

}  // namespace

std::string encode_gif(const at::Tensor& frames, const GifOptions& options) {
  if (frames.dim() != 4 || frames.size(1) != 3 || frames.size(0) < 1 || frames.size(2) < 1 || frames.size(3) < 1)
    throw InputError("a GIF needs frames [N,3,H,W] with N, H, W >= 1");
  if (frames.size(2) > 65535 || frames.size(3) > 65535) throw InputError("a GIF frame is at most 65535 pixels wide");
  if (options.delay_cs < 1 || options.delay_cs > 65535)
    throw InputError("GIF frame delay must be 1..65535 hundredths of a second, got " + std::to_string(options.delay_cs));
  const at::Tensor rgb =
      (frames.detach().to(at::kFloat).clamp(0, 1) * 255).round().to(at::kByte).permute({0, 2, 3, 1}).contiguous();
  const int n = static_cast<int>(rgb.size(0)), h = static_cast<int>(rgb.size(1)), w = static_cast<int>(rgb.size(2));
  const std::uint8_t* pixels = rgb.data_ptr<std::uint8_t>();
  const std::int64_t count = static_cast<std::int64_t>(n) * h * w;

  Histogram hist;
  for (std::int64_t i = 0; i < count; ++i) {
    const std::uint8_t* p = pixels + 3 * i;
    const int b = bin_of(p);
    ++hist.count[b];
    for (int c = 0; c < 3; ++c) hist.sum[b][c] += p[c];
  }
  const auto palette = median_cut(hist);
  const std::vector<std::uint8_t> index = bin_to_index(hist, palette);

  std::array<GifColorType, kPaletteSize> colors{};  // unused entries black: GIF palettes are 2^k long
  for (std::size_t p = 0; p < palette.size(); ++p) colors[p] = {palette[p][0], palette[p][1], palette[p][2]};
  std::unique_ptr<ColorMapObject, void (*)(ColorMapObject*)> map(GifMakeMapObject(kPaletteSize, colors.data()),
                                                                GifFreeMapObject);
  std::string out;
  int error = 0;
  std::unique_ptr<GifFileType, GifCloser> gif(EGifOpen(&out, append_bytes, &error));
  if (!gif || !map) throw InputError("GIF encoder could not start: " + std::string(GifErrorString(error)));
  EGifSetGifVersion(gif.get(), true);  // GIF89a: delays and the loop extension
  check(EGifPutScreenDesc(gif.get(), w, h, 8, 0, map.get()), gif.get(), "the screen descriptor");
  if (options.loop) put_loop_extension(gif.get());

  GraphicsControlBlock control{DISPOSE_DO_NOT, false, options.delay_cs, NO_TRANSPARENT_COLOR};
  GifByteType control_bytes[4];
  EGifGCBToExtension(&control, control_bytes);
  std::vector<GifPixelType> line(static_cast<std::size_t>(w));
  for (int f = 0; f < n; ++f) {
    check(EGifPutExtension(gif.get(), GRAPHICS_EXT_FUNC_CODE, sizeof control_bytes, control_bytes), gif.get(),
          "a frame delay");
    check(EGifPutImageDesc(gif.get(), 0, 0, w, h, false, nullptr), gif.get(), "a frame");
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* row = pixels + 3 * ((static_cast<std::int64_t>(f) * h + y) * w);
      for (int x = 0; x < w; ++x) line[x] = index[bin_of(row + 3 * x)];
      check(EGifPutLine(gif.get(), line.data(), w), gif.get(), "a frame's pixels");
    }
  }
  GifFileType* raw = gif.release();
  if (EGifCloseFile(raw, &error) != GIF_OK) throw InputError("GIF encoder failed to finish: " + std::string(GifErrorString(error)));
  return out;
}

void write_gif(const std::filesystem::path& path, const at::Tensor& frames, const GifOptions& options) {
  write_file_atomically(path, encode_gif(frames, options));
}

}  // namespace r3m
