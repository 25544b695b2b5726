// Bad weight files fail with errors that say what is wrong.
#include <gtest/gtest.h>

#include <caffe2/serialize/inline_container.h>

#include "clip_test_util.h"
#include "format_writers.h"
#include "r3m/clip/model.h"
#include "r3m/core/errors.h"

namespace r3m::clip {
namespace {

// Runs `load` and returns the ModelError message ("" if nothing was thrown).
template <typename F>
std::string model_error(F&& load) {
  try {
    load();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ClipBadFiles, MissingFileIsFileNotFound) {
  EXPECT_THROW(load_weights(test::data_dir() / "no-such-model.pt"), FileNotFoundError);
  EXPECT_THROW(load_weights(test::data_dir()), NotAFileError);
}

TEST(ClipBadFiles, TruncatedArchiveIsReported) {
  test::TempDir dir;
  const std::string bytes = test::read_file(test::tiny_weights());
  test::write_file(dir / "half.pt", bytes.substr(0, bytes.size() / 2));
  const std::string msg = model_error([&] { load_weights(dir / "half.pt"); });
  EXPECT_TRUE(contains(msg, "truncated")) << msg;
}

TEST(ClipBadFiles, TruncatedSafetensorsIsReported) {
  test::TempDir dir;
  test::write_safetensors(test::tiny_state_dict(), dir / "full.safetensors");
  const std::string bytes = test::read_file(dir / "full.safetensors");
  test::write_file(dir / "cut.safetensors", bytes.substr(0, bytes.size() - 1000));
  const std::string msg = model_error([&] { load_weights(dir / "cut.safetensors"); });
  EXPECT_TRUE(contains(msg, "truncated")) << msg;
}

TEST(ClipBadFiles, TextFileIsNotAModel) {
  test::TempDir dir;
  test::write_file(dir / "notes.pt", "these are not weights\n");
  const std::string msg = model_error([&] { load_weights(dir / "notes.pt"); });
  EXPECT_TRUE(contains(msg, "not a model file")) << msg;
}

TEST(ClipBadFiles, MisShapedTensorIsNamed) {
  StateDict w = test::tiny_state_dict();
  w["visual.transformer.resblocks.1.mlp.c_fc.bias"] = at::zeros({17});
  const std::string msg = model_error([&] { ClipModel::from_state_dict(w); });
  EXPECT_TRUE(contains(msg, "visual.transformer.resblocks.1.mlp.c_fc.bias")) << msg;
  EXPECT_TRUE(contains(msg, "[17]")) << msg;
  EXPECT_TRUE(contains(msg, "[512]")) << msg;
}

TEST(ClipBadFiles, MissingTensorIsNamed) {
  StateDict w = test::tiny_state_dict();
  w.erase("transformer.resblocks.0.ln_2.bias");
  const std::string msg = model_error([&] { ClipModel::from_state_dict(w); });
  EXPECT_TRUE(contains(msg, "transformer.resblocks.0.ln_2.bias")) << msg;
}

TEST(ClipBadFiles, MisShapedTensorInSafetensorsIsNamed) {
  StateDict w = test::tiny_state_dict();
  w["ln_final.weight"] = at::ones({128, 2});
  test::TempDir dir;
  test::write_safetensors(w, dir / "bad.safetensors");
  const std::string msg = model_error([&] { ClipModel::from_state_dict(load_weights(dir / "bad.safetensors").tensors); });
  EXPECT_TRUE(contains(msg, "ln_final.weight")) << msg;
}

TEST(ClipBadFiles, ResNetCheckpointGetsClearError) {
  StateDict w;
  w["visual.conv1.weight"] = at::zeros({32, 3, 3, 3});
  w["visual.layer1.0.conv1.weight"] = at::zeros({64, 64, 1, 1});
  w["visual.attnpool.c_proj.weight"] = at::zeros({1024, 2048});
  w["text_projection"] = at::zeros({512, 1024});
  const std::string msg = model_error([&] { ClipModel::from_state_dict(w); });
  EXPECT_TRUE(contains(msg, "ResNet")) << msg;
  EXPECT_TRUE(contains(msg, "ViT-B/32")) << msg;
}

TEST(ClipBadFiles, ZipWithoutModelIsReported) {
  // A zip archive in libtorch's layout holding neither data.pkl nor code.
  test::TempDir dir;
  const auto path = dir / "other.pt";
  {
    caffe2::serialize::PyTorchStreamWriter writer(path.string());
    const std::string text = "hello";
    writer.writeRecord("readme.txt", text.data(), text.size());
    writer.writeEndOfFile();
  }
  const std::string msg = model_error([&] { load_weights(path); });
  EXPECT_TRUE(contains(msg, "neither a torch.save file nor a TorchScript model")) << msg;
}

TEST(ClipBadFiles, PickleOfOtherObjectsIsReported) {
  // A torch.save archive whose pickle calls a global that no tensor file has.
  test::TempDir dir;
  const auto path = dir / "object.pt";
  {
    caffe2::serialize::PyTorchStreamWriter writer(path.string());
    const char raw[] = "\x80\x02" "cos\nsystem\n(X\x02\x00\x00\x00lstR.";
    const std::string pickle(raw, sizeof raw - 1);
    writer.writeRecord("data.pkl", pickle.data(), pickle.size());
    writer.writeEndOfFile();
  }
  const std::string msg = model_error([&] { load_weights(path); });
  EXPECT_TRUE(contains(msg, "os.system")) << msg;
}

}  // namespace
}  // namespace r3m::clip
