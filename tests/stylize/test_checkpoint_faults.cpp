// Damaged and inconsistent checkpoints (issues 13 and 18): each is refused by
// Session::resume with one InputError line naming the problem, before
// OpenMesh or libtorch can abort. Every damaged file is made here from a real
// checkpoint, by editing its records through libtorch's module API.
#include <gtest/gtest.h>

#include <torch/script.h>
#include <torch/serialize/archive.h>

#include "../common/temp_dir.h"
#include "../fuzz/zip_records.h"
#include "r3m/core/errors.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/primitives.h"
#include "r3m/stylize/session.h"

namespace r3m {
namespace {

namespace fs = std::filesystem;
using testing::slurp;
using testing::TempDir;

StylizeConfig tiny_config() {
  StylizeConfig c;
  c.iterations = 10;
  c.n_views = 1;
  c.render_size = 32;
  c.nsf.width = 16;
  c.nsf.fourier_features = 8;
  c.remesh = false;
  return c;
}

fs::path spit(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::unique_ptr<Guidance> guidance() { return std::make_unique<TargetMeshGuidance>(make_icosphere(1)); }

// A checkpoint of 3 iterations on a cube, written once per test.
fs::path good_checkpoint(const TempDir& dir) {
  Session session(make_cube(), tiny_config(), guidance());
  for (int i = 0; i < 3; ++i) session.step();
  const fs::path path = dir / "checkpoint.pt";
  session.save_checkpoint(path);
  return path;
}

void edit(const fs::path& path, const std::function<void(torch::jit::Module&)>& change) {
  torch::jit::Module module = torch::jit::load(path.string());
  change(module);
  module.save(path.string());
}

// The InputError message of Session::resume(path) ("" and a failure if none).
std::string refusal(const fs::path& path) {
  try {
    Session::resume(path, guidance());
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "resumed from a damaged checkpoint";
  return "";
}

#define EXPECT_REFUSED(path, part)                                        \
  do {                                                                    \
    const std::string msg_ = refusal(path);                               \
    EXPECT_NE(msg_.find(part), std::string::npos) << "message: " << msg_; \
  } while (0)

TEST(CheckpointFaults, GoodCheckpointStillResumes) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  edit(path, [](torch::jit::Module&) {});  // the editing round trip itself changes nothing
  EXPECT_EQ(Session::resume(path, guidance())->iteration(), 3);
}

TEST(CheckpointFaults, DegenerateAndOutOfRangeFacesAreRefused) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  const std::string original = slurp(path);
  edit(path, [](torch::jit::Module& m) {
    at::Tensor faces = m.attr("mesh.faces").toTensor().clone();
    faces[0][1] = faces[0][0];
    m.setattr("mesh.faces", faces);
  });
  EXPECT_REFUSED(path, "degenerate face 0");
  for (int64_t bad : {int64_t{-1}, int64_t{8}, (int64_t{1} << 32) + 1}) {
    spit(path, original);
    edit(path, [bad](torch::jit::Module& m) {
      at::Tensor faces = m.attr("mesh.faces").toTensor().clone();
      faces[5][2] = bad;
      m.setattr("mesh.faces", faces);
    });
    EXPECT_REFUSED(path, "face 5 referencing a vertex outside [0, 8)");
  }
  spit(path, original);
  edit(path, [](torch::jit::Module& m) {
    at::Tensor v = m.attr("mesh.vertices").toTensor().clone();
    v[2][0] = std::numeric_limits<float>::quiet_NaN();
    m.setattr("mesh.vertices", v);
  });
  EXPECT_REFUSED(path, "NaN or infinite values in 'mesh.vertices'");
}

TEST(CheckpointFaults, MistypedAndMissingKeysAreRefused) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  const std::string original = slurp(path);
  edit(path, [](torch::jit::Module& m) { m.setattr("state", at::zeros({3}, at::kFloat)); });
  EXPECT_REFUSED(path, "has 'state' of Float [3]");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) { m.setattr("mesh.ids", at::zeros({8, 2}, at::kLong)); });
  EXPECT_REFUSED(path, "'mesh.ids'");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) { m.setattr("nsf.color_head.0.weight", at::zeros({3, 3})); });
  const std::string msg = refusal(path);
  EXPECT_NE(msg.find("checkpoint"), std::string::npos) << msg;

  spit(path, original);
  edit(path, [](torch::jit::Module& m) { m.setattr("format", at::tensor({2}, at::kLong)); });
  EXPECT_REFUSED(path, "is format 2 and this build reads format 1 (another version of textr3mesh wrote it)");

  torch::serialize::OutputArchive partial;
  partial.write("format", at::tensor({1}, at::kLong));
  partial.write("config", c10::IValue(config_to_json(tiny_config())));
  partial.save_to((dir / "partial.pt").string());
  EXPECT_REFUSED(dir / "partial.pt", "lacks the record 'history'");
  EXPECT_REFUSED(spit(dir / "junk.pt", "not a checkpoint"), "is damaged");
}

// The cube's creases (12 edges, checkpointed as id pairs) must name vertices
// of the mesh; a checkpoint from before creases existed has none and resumes.
TEST(CheckpointFaults, CreasesOutsideTheMeshAreRefused) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  const std::string original = slurp(path);
  for (int64_t bad : {int64_t{-1}, int64_t{8}}) {
    spit(path, original);
    edit(path, [bad](torch::jit::Module& m) {
      at::Tensor creases = m.attr("creases").toTensor().clone();
      ASSERT_EQ(creases.size(0), 12);
      creases[3][1] = bad;
      m.setattr("creases", creases);
    });
    EXPECT_REFUSED(path, "has vertex ids outside [0, mesh.next_id) in 'creases'");
  }
  spit(path, original);
  edit(path, [](torch::jit::Module& m) { m.setattr("creases", at::zeros({4}, at::kLong)); });
  EXPECT_REFUSED(path, "'creases'");
}

// The input's spacing (one length per vertex id) must name vertices of the
// mesh and hold finite, non-negative lengths.
TEST(CheckpointFaults, SpacingOutsideTheMeshOrNegativeIsRefused) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  const std::string original = slurp(path);
  edit(path, [](torch::jit::Module& m) {
    at::Tensor ids = m.attr("spacing.ids").toTensor().clone();
    ASSERT_EQ(ids.numel(), 8);
    ids[2] = 8;
    m.setattr("spacing.ids", ids);
  });
  EXPECT_REFUSED(path, "has vertex ids outside [0, mesh.next_id) in 'spacing.ids'");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) {
    at::Tensor lengths = m.attr("spacing.lengths").toTensor().clone();
    lengths[5] = -1.f;
    m.setattr("spacing.lengths", lengths);
  });
  EXPECT_REFUSED(path, "has negative lengths in 'spacing.lengths'");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) { m.setattr("spacing.lengths", at::ones({3})); });
  EXPECT_REFUSED(path, "'spacing.lengths'");
}

TEST(CheckpointFaults, DuplicatedHistoryIterationIsRefused) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  edit(path, [](torch::jit::Module& m) {
    const std::string history = m.attr("history").toStringRef();
    const size_t second = history.find('\n') + 1, third = history.find('\n', second) + 1;
    const std::string line2 = history.substr(second, third - second);
    m.setattr("history", history.substr(0, third) + line2);  // iterations 1, 2, 2
  });
  EXPECT_REFUSED(path, "history entry 3 for iteration 2");
}

TEST(CheckpointFaults, MeshOfAnotherRunIsRefused) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  Session other(make_icosphere(1), tiny_config(), guidance());
  other.step();
  other.save_checkpoint(dir / "other.pt");
  const torch::jit::Module donor = torch::jit::load((dir / "other.pt").string());
  edit(path, [&donor](torch::jit::Module& m) {
    for (const char* key : {"mesh.vertices", "mesh.faces", "mesh.ids", "mesh.next_id"})
      m.setattr(key, donor.attr(key).toTensor());
  });
  EXPECT_REFUSED(path, "a mesh of another run?");
}

TEST(CheckpointFaults, CorruptedBytesFailTheCrcCheck) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  std::string bytes = slurp(path);
  const torch::jit::Module m = torch::jit::load(path.string());
  const at::Tensor w = m.attr("nsf.color_head.0.weight").toTensor().contiguous();
  const std::string raw(static_cast<const char*>(w.data_ptr()), w.numel() * w.element_size());
  const size_t at = bytes.find(raw);
  ASSERT_NE(at, std::string::npos);
  for (int i = 0; i < 8; ++i) bytes[at + 16 + i] = static_cast<char>(0x3f);  // 8 bytes overwritten
  spit(path, bytes);
  EXPECT_REFUSED(path, "fails its CRC check");
  EXPECT_THROW(Session::checkpoint_config(path), InputError);
}

TEST(CheckpointFaults, ArchivesLibtorchCannotReadAreRefusedInOneLine) {
  // Records rezipped with valid CRCs (as r3m_fuzz_checkpoint does): code/
  // that does not compile made libtorch's jit frontend throw its ErrorReport,
  // a std::runtime_error with a multi-line source excerpt, past the catch of
  // c10::Error; checkpoints are read without the jit now, so code/ is never
  // compiled and the run resumes. A pickle declaring 2^32 memo entries made
  // libtorch allocate them; the zip check refuses it.
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  const std::vector<fuzz::ZipRecord> original = fuzz::read_zip(path.string());
  auto rezip = [&](const std::string& record, const std::function<void(std::string&)>& change) {
    std::vector<fuzz::ZipRecord> records = original;
    bool found = false;
    for (auto& r : records) {
      if (r.name != record) continue;
      change(r.bytes);
      found = true;
    }
    EXPECT_TRUE(found) << record;
    const fs::path out = dir / "rezipped.pt";
    EXPECT_TRUE(fuzz::write_zip(out.string(), records));
    return out;
  };
  EXPECT_EQ(Session::resume(rezip("code/__torch__.py", [](std::string& b) { b.insert(b.size() / 2, "\xff )("); }),
                            guidance())
                ->iteration(),
            3);
  EXPECT_REFUSED(rezip("data.pkl", [](std::string& b) { b.insert(2, std::string("Nr\xff\xff\xff\xff" "0", 7)); }),
                 "data.pkl is a damaged pickle: memo index 4294967295");
  EXPECT_REFUSED(rezip("constants.pkl", [](std::string& b) { b = std::string("\x80\x02X\x00\x00\x00\x80.", 8); }),
                 "an item declares 2147483648 bytes");
  EXPECT_NO_THROW(Session::resume(rezip("data.pkl", [](std::string&) {}), guidance())) << "rezipping alone is fine";
}

// The Adam state of the first parameter that has one (a module named after
// the saving process's TensorImpl address).
torch::jit::Module first_adam_state(const torch::jit::Module& m) {
  for (const torch::jit::Module& state : m.attr("adam").toModule().attr("state").toModule().children()) return state;
  throw std::runtime_error("the checkpoint has no Adam state");
}

TEST(CheckpointFaults, AdamStateIsCheckedAgainstItsParameters) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  const std::string original = slurp(path);
  edit(path, [](torch::jit::Module& m) { first_adam_state(m).setattr("exp_avg", at::zeros({3, 3})); });
  EXPECT_REFUSED(path, ".exp_avg' of Float [3,3], not a valid record");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) {
    torch::jit::Module state = first_adam_state(m);
    at::Tensor v = state.attr("exp_avg_sq").toTensor().clone();
    v.view(-1)[0] = std::numeric_limits<float>::infinity();
    state.setattr("exp_avg_sq", v);
  });
  EXPECT_REFUSED(path, "NaN or infinite values in 'adam.state.");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) {
    torch::jit::Module state = first_adam_state(m);
    state.setattr("exp_avg_sq", state.attr("exp_avg_sq").toTensor() - 1);
  });
  EXPECT_REFUSED(path, "negative second moments in 'adam.state.");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) { first_adam_state(m).setattr("step", int64_t{-3}); });
  EXPECT_REFUSED(path, "negative step count");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) {
    m.attr("adam").toModule().attr("param_groups").toModule().attr("param_groups/0").toModule().setattr(
        "params/size", at::scalar_tensor(5, at::kLong));
  });
  EXPECT_REFUSED(path, "'adam.param_groups.param_groups/0.params/size' = 5 where this optimizer has ");
  spit(path, original);
  edit(path, [](torch::jit::Module& m) { m.attr("adam").toModule().setattr("pytorch_version", std::string("1.4")); });
  EXPECT_REFUSED(path, "optimizer state in a layout other than libtorch's");
  // The record renamed in data.pkl (libtorch's module API checks types and keys).
  std::vector<fuzz::ZipRecord> records = fuzz::read_zip(dir.write("original.pt", original).string());
  for (auto& r : records) {
    const std::string key = std::string("X\x04\x00\x00\x00", 5) + "adam";
    if (r.name != "data.pkl" || r.bytes.find(key) == std::string::npos) continue;
    r.bytes.replace(r.bytes.find(key), key.size(), std::string("X\x04\x00\x00\x00", 5) + "adaX");
    ASSERT_TRUE(fuzz::write_zip(path.string(), records));
    EXPECT_REFUSED(path, "lacks the record 'adam'");
    return;
  }
  ADD_FAILURE() << "no record 'adam' in data.pkl";
}

TEST(CheckpointFaults, ResumeRemovesStaleTemporariesOfOurNaming) {
  TempDir dir;
  const fs::path path = good_checkpoint(dir);
  dir.write(".checkpoint.pt.tmp-4242421234", "complete but stale");
  dir.write("notes.tmp-1", "not ours");
  Session::resume(path, guidance());
  EXPECT_FALSE(fs::exists(dir / ".checkpoint.pt.tmp-4242421234"));
  EXPECT_TRUE(fs::exists(dir / "notes.tmp-1"));
}

}  // namespace
}  // namespace r3m
