#pragma once
// Decodes a GIF with giflib's reader (independent of the project's encoder)
// into RGB frames, for tests of write_gif and render --turntable.
#include <gif_lib.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace r3m::testing {

struct DecodedGif {
  int width = 0, height = 0;
  std::vector<std::vector<std::uint8_t>> frames;  // RGB, row-major, width x height x 3
  std::vector<int> delays_cs;
  bool loops_forever = false;  // NETSCAPE2.0 with loop count 0
};

inline DecodedGif decode_gif(const std::string& bytes) {
  struct Reader {
    const std::string* data;
    std::size_t at = 0;
  } reader{&bytes};
  auto read = [](GifFileType* gif, GifByteType* out, int n) -> int {
    auto* r = static_cast<Reader*>(gif->UserData);
    const std::size_t count = std::min<std::size_t>(static_cast<std::size_t>(n), r->data->size() - r->at);
    std::memcpy(out, r->data->data() + r->at, count);
    r->at += count;
    return static_cast<int>(count);
  };
  int error = 0;
  GifFileType* gif = DGifOpen(&reader, read, &error);
  if (!gif) throw std::runtime_error(std::string("DGifOpen: ") + GifErrorString(error));
  if (DGifSlurp(gif) != GIF_OK) {
    const std::string why = GifErrorString(gif->Error);
    DGifCloseFile(gif, &error);
    throw std::runtime_error("DGifSlurp: " + why);
  }
  DecodedGif out;
  out.width = gif->SWidth;
  out.height = gif->SHeight;
  for (int i = 0; i < gif->ImageCount; ++i) {
    const SavedImage& image = gif->SavedImages[i];
    const ColorMapObject* map = image.ImageDesc.ColorMap ? image.ImageDesc.ColorMap : gif->SColorMap;
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(out.width) * out.height * 3);
    for (int p = 0; p < out.width * out.height; ++p) {
      const GifColorType c = map->Colors[image.RasterBits[p]];
      rgb[3 * p] = c.Red, rgb[3 * p + 1] = c.Green, rgb[3 * p + 2] = c.Blue;
    }
    out.frames.push_back(std::move(rgb));
    GraphicsControlBlock control{};
    out.delays_cs.push_back(DGifSavedExtensionToGCB(gif, i, &control) == GIF_OK ? control.DelayTime : -1);
    for (int e = 0; e + 1 < image.ExtensionBlockCount; ++e) {
      const ExtensionBlock& app = image.ExtensionBlocks[e];
      const ExtensionBlock& data = image.ExtensionBlocks[e + 1];
      if (app.Function == APPLICATION_EXT_FUNC_CODE && app.ByteCount == 11 &&
          std::memcmp(app.Bytes, "NETSCAPE2.0", 11) == 0 && data.ByteCount == 3 && data.Bytes[0] == 1 &&
          data.Bytes[1] == 0 && data.Bytes[2] == 0)
        out.loops_forever = true;
    }
  }
  DGifCloseFile(gif, &error);
  return out;
}

}  // namespace r3m::testing
