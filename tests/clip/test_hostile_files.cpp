// Regression inputs of issues 18 and 13 for the weight readers: hostile or
// damaged safetensors headers, pickles and zip records. Each is generated
// here byte by byte (no blobs) and must give one ModelError line, never a
// crash, a hang, an allocation of what the file declares, or silent success.
#include <gtest/gtest.h>

#include <caffe2/serialize/inline_container.h>

#include <limits>

#include "../fuzz/zip_records.h"
#include "clip_test_util.h"
#include "format_writers.h"
#include "r3m/core/errors.h"

namespace r3m::clip {
namespace {

using namespace std::string_literals;

// Inputs the fuzzers of tests/fuzz failed on (each is also in their corpora).
std::filesystem::path regression(const std::string& target, const std::string& name) {
  return std::filesystem::path(R3M_SOURCE_DIR) / "tests/data/fuzz_regressions" / target / name;
}

// The ModelError message of load_weights(path); fails the test on success.
std::string refusal(const std::filesystem::path& path) {
  try {
    load_weights(path);
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find_first_of("\n\r"), std::string::npos) << "one line: " << msg;
    return msg;
  }
  ADD_FAILURE() << path << " was accepted";
  return "";
}

#define EXPECT_REFUSED(path, part)                                        \
  do {                                                                    \
    const std::string msg_ = refusal(path);                               \
    EXPECT_NE(msg_.find(part), std::string::npos) << "message: " << msg_; \
  } while (0)

// ---------------------------------------------------------------------------
// safetensors
// ---------------------------------------------------------------------------

std::string le64(uint64_t n) {
  std::string out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xFF));
  return out;
}

// A safetensors file with this header and `data_bytes` zero bytes of data.
std::filesystem::path safetensors(const test::TempDir& dir, const std::string& header, size_t data_bytes) {
  const auto path = dir / "probe.safetensors";
  test::write_file(path, le64(header.size()) + header + std::string(data_bytes, '\0'));
  return path;
}

TEST(ClipHostileFiles, SafetensorsOffsetsNear2To64AreRefused) {
  test::TempDir dir;
  EXPECT_REFUSED(
      safetensors(dir,
                  R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[18446744073709551600,18446744073709551608]}})", 8),
      "reaches past the end");
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[-8,0]}})", 8),
                 "two non-negative integers");
}

TEST(ClipHostileFiles, SafetensorsAbsurdShapesAreRefusedBeforeAllocating) {
  test::TempDir dir;
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F32","shape":[4611686018427387904,4],"data_offsets":[0,0]}})", 0),
                 "too large for any file");
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F32","shape":[9223372036854775808],"data_offsets":[0,8]}})", 8),
                 "too large for any file");
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F32","shape":[-1,4],"data_offsets":[0,16]}})", 16),
                 "negative or non-integer size");
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F32","shape":[2.5],"data_offsets":[0,8]}})", 8),
                 "negative or non-integer size");
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F32","shape":"big","data_offsets":[0,8]}})", 8), "shape");
}

TEST(ClipHostileFiles, SafetensorsHolesOverlapsAndShiftedHeadersAreRefused) {
  test::TempDir dir;
  EXPECT_REFUSED(
      safetensors(
          dir,
          R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})",
          8),
      "overlapping tensors");
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[8,16]}})", 16),
                 "starts at byte 8");
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 12),
                 "cover 8 of the 12");

  // Real writers pad the header with spaces; a header length one short
  // still parses and shifts every tensor by a byte.
  StateDict one;
  one["x"] = at::arange(16, at::kFloat);
  test::write_safetensors(one, dir / "good.safetensors");
  std::string bytes = test::read_file(dir / "good.safetensors");
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  const std::string padded = bytes.substr(8, n) + "   ";
  const std::string data = bytes.substr(8 + n);
  test::write_file(dir / "padded.safetensors", le64(padded.size()) + padded + data);
  EXPECT_TRUE(at::equal(read_safetensors(dir / "padded.safetensors").at("x"), one["x"]));
  test::write_file(dir / "short.safetensors", le64(padded.size() - 1) + padded + data);
  EXPECT_REFUSED(dir / "short.safetensors", "wrong header length");
}

TEST(ClipHostileFiles, HfTensorsOfTheWrongShapeAreRefused) {
  // at::cat and Tensor::t() threw c10::Error out of load_weights (exit 1,
  // "internal error") for q/k/v parts that differ in size or have no
  // dimension, and for projections that are not 2-D.
  test::TempDir dir;
  const std::string q = "text_model.encoder.layers.0.self_attn.q_proj.weight";
  const std::string k = "text_model.encoder.layers.0.self_attn.k_proj.weight";
  const std::string v = "text_model.encoder.layers.0.self_attn.v_proj.weight";
  auto entry = [](const std::string& name, const std::string& shape, size_t begin, size_t end) {
    return "\"" + name + "\":{\"dtype\":\"F32\",\"shape\":" + shape + ",\"data_offsets\":[" + std::to_string(begin) +
           "," + std::to_string(end) + "]}";
  };
  EXPECT_REFUSED(safetensors(dir, "{" + entry(q, "[2,2]", 0, 16) + "," + entry(k, "[2,1]", 16, 24) + "," +
                                      entry(v, "[2,2]", 24, 40) + "}", 40),
                 "self_attn.{q,k,v}_proj.weight must share one shape and dtype of at least 1 dimension, got [2,2], [2,1]");
  EXPECT_REFUSED(safetensors(dir, "{" + entry(q, "[]", 0, 4) + "," + entry(k, "[]", 4, 8) + "," + entry(v, "[]", 8, 12) +
                                      "}", 12),
                 "got [], [], []");
  EXPECT_REFUSED(safetensors(dir, "{" + entry("text_projection.weight", "[2,2,2]", 0, 32) + "}", 32),
                 "text_projection.weight must be 2-D [embed, width], got [2,2,2]");
  EXPECT_REFUSED(safetensors(dir, "{" + entry("visual_projection.weight", "[4]", 0, 16) + "}", 16),
                 "visual_projection.weight must be 2-D");
  for (const char* name : {"qkv_sizes_differ.safetensors", "qkv_zero_dim.safetensors", "projection_3d.safetensors"})
    EXPECT_REFUSED(regression("safetensors", name), "must");
}

TEST(ClipHostileFiles, NamesWithControlBytesKeepMessagesOneLine) {
  // A tensor name is the file's bytes: a newline in it split the message.
  test::TempDir dir;
  EXPECT_REFUSED(safetensors(dir, R"({"a\nb":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})", 12),
                 "tensor a\\x0ab starts at byte 4");
  EXPECT_REFUSED(safetensors(dir, R"({"a":{"dtype":"F\r32","shape":[2],"data_offsets":[0,8]}})", 8),
                 "unsupported safetensors dtype F\\x0d32");
}

TEST(ClipHostileFiles, NonFiniteWeightsAreRefused) {
  test::TempDir dir;
  StateDict w = test::tiny_state_dict();
  w["positional_embedding"] = w["positional_embedding"].clone();
  w["positional_embedding"][3][1] = std::numeric_limits<float>::quiet_NaN();
  test::write_hf_safetensors(w, dir / "nan.safetensors");
  EXPECT_REFUSED(dir / "nan.safetensors", "tensor positional_embedding holds NaN or infinite values");
  w = test::tiny_state_dict();
  w["visual.ln_post.bias"] = at::full_like(w["visual.ln_post.bias"], std::numeric_limits<float>::infinity());
  test::write_torchscript(w, dir / "inf.pt");
  EXPECT_REFUSED(dir / "inf.pt", "visual.ln_post.bias holds NaN or infinite");
}

// ---------------------------------------------------------------------------
// Zip records
// ---------------------------------------------------------------------------

TEST(ClipHostileFiles, FlippedBitInATensorRecordFailsItsCrc) {
  test::TempDir dir;
  std::string bytes = test::read_file(test::tiny_weights());
  const at::Tensor t = test::tiny_state_dict().at("positional_embedding").contiguous();
  const std::string raw(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size());
  const size_t at = bytes.find(raw);
  ASSERT_NE(at, std::string::npos);
  bytes[at + raw.size() / 2] ^= 0x01;  // a low mantissa bit: finite, plausible, wrong
  test::write_file(dir / "flipped.pt", bytes);
  EXPECT_REFUSED(dir / "flipped.pt", "fails its CRC check");
  test::write_torchscript(test::tiny_state_dict(), dir / "ts.pt");
  bytes = test::read_file(dir / "ts.pt");
  const size_t ts_at = bytes.find(raw);
  ASSERT_NE(ts_at, std::string::npos);
  bytes[ts_at + 7] ^= 0x01;
  test::write_file(dir / "ts-flipped.pt", bytes);
  EXPECT_REFUSED(dir / "ts-flipped.pt", "fails its CRC check");
}

void expect_same_tensors(const StateDict& got, const StateDict& want) {
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [name, tensor] : want) {
    ASSERT_TRUE(got.count(name)) << name;
    EXPECT_TRUE(at::equal(got.at(name), tensor)) << name;
  }
}

TEST(ClipHostileFiles, TorchScriptCodeIsNeverCompiled) {
  // TorchScript archives with valid CRCs whose code/ is damaged: libtorch's
  // jit frontend threw its ErrorReport (a multi-line std::runtime_error) on
  // two of them and segfaulted in ScriptTypeParser::parseClassConstant on a
  // one-byte change (`__parametersf_ = []`, found by r3m_fuzz_weights). Only
  // data.pkl and data/ are read now: the weights, which are intact, load.
  test::TempDir dir;
  test::write_torchscript(test::tiny_state_dict(), dir / "ts.pt");
  const StateDict intact = load_weights(dir / "ts.pt").tensors;
  expect_same_tensors(intact, test::tiny_state_dict());
  std::vector<fuzz::ZipRecord> records = fuzz::read_zip((dir / "ts.pt").string());
  bool damaged = false;
  for (auto& r : records) {
    if (r.name != "code/__torch__.py") continue;
    r.bytes.insert(0, "\xff\xfe )(\n");
    damaged = true;
  }
  ASSERT_TRUE(damaged);
  ASSERT_TRUE(fuzz::write_zip((dir / "bad-code.pt").string(), records));
  expect_same_tensors(load_weights(dir / "bad-code.pt").tensors, intact);

  // The fuzzers' archives are of the seed's tensors (tests/data/fuzz_seeds/weights/torchscript.records).
  std::vector<fuzz::ZipRecord> seed;
  ASSERT_TRUE(fuzz::parse_records(
      test::read_file(std::filesystem::path(R3M_SOURCE_DIR) / "tests/data/fuzz_seeds/weights/torchscript.records"), seed));
  ASSERT_TRUE(fuzz::write_zip((dir / "seed.pt").string(), seed));
  const StateDict seed_tensors = load_weights(dir / "seed.pt").tensors;
  EXPECT_EQ(seed_tensors.size(), 4u);
  for (const char* name : {"torchscript_bad_token.records", "class_constant_segv.records"}) {
    std::vector<fuzz::ZipRecord> found;
    ASSERT_TRUE(fuzz::parse_records(test::read_file(regression("weights", name)), found)) << name;
    ASSERT_TRUE(fuzz::write_zip((dir / "found.pt").string(), found)) << name;
    SCOPED_TRACE(name);
    expect_same_tensors(load_weights(dir / "found.pt").tensors, seed_tensors);
  }

  // Its debug_pkl declaring a 2.4 GB string made libtorch reserve that much
  // (out of memory under the fuzzer); the zip check refuses it first.
  std::vector<fuzz::ZipRecord> found;
  ASSERT_TRUE(fuzz::parse_records(test::read_file(regression("weights", "debug_pkl_declares_2gib.records")), found));
  ASSERT_TRUE(fuzz::write_zip((dir / "oom.pt").string(), found));
  EXPECT_REFUSED(dir / "oom.pt", "code/__torch__.py.debug_pkl is a damaged pickle: an item declares 2394030104 bytes");
}

// ---------------------------------------------------------------------------
// Pickles
// ---------------------------------------------------------------------------

std::string str(const std::string& s) {
  std::string out = "X";
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((s.size() >> (8 * i)) & 0xFF));
  return out + s;
}

std::string long8(int64_t v) { return "\x8a\x08" + le64(static_cast<uint64_t>(v)); }

// A zip of data.pkl, data/<key> records and `other` records (by full name).
std::filesystem::path archive(const std::filesystem::path& path, const std::string& pickle,
                              const std::map<std::string, std::string>& records,
                              const std::map<std::string, std::string>& other = {}) {
  caffe2::serialize::PyTorchStreamWriter writer(path.string());
  writer.writeRecord("data.pkl", pickle.data(), pickle.size());
  for (const auto& [key, bytes] : records) writer.writeRecord("data/" + key, bytes.data(), bytes.size());
  for (const auto& [name, bytes] : other) writer.writeRecord(name, bytes.data(), bytes.size());
  writer.writeEndOfFile();
  return path;
}

// A torch.save-style zip: data.pkl plus data/<key> records.
std::filesystem::path pickle_archive(const test::TempDir& dir, const std::string& pickle,
                                     const std::map<std::string, std::string>& records = {}) {
  return archive(dir / "probe.pt", pickle, records);
}

// {"w": _rebuild_tensor_v2(storage, offset, size, stride, False, OrderedDict())}
std::string tensor_pickle(const std::string& key, int64_t numel, int64_t offset, const std::vector<int64_t>& size,
                          const std::vector<int64_t>& stride) {
  auto tuple = [](const std::vector<int64_t>& v) {
    std::string out = "(";
    for (int64_t x : v) out += long8(x);
    return out + "t";
  };
  return "\x80\x02}" + str("w") + "ctorch._utils\n_rebuild_tensor_v2\n(" + "(" + str("storage") +
         "ctorch\nFloatStorage\n" + str(key) + str("cpu") + long8(numel) + "tQ" + long8(offset) + tuple(size) +
         tuple(stride) + "\x89" + "ccollections\nOrderedDict\n)R" + "tRs.";
}

std::string floats(std::vector<float> v) { return std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4); }

TEST(ClipHostileFiles, HandBuiltTensorPickleLoads) {
  // The builder below is right: the same bytes with sane numbers load.
  test::TempDir dir;
  const auto path = pickle_archive(dir, tensor_pickle("0", 4, 0, {2, 2}, {1, 2}), {{"0", floats({1, 2, 3, 4})}});
  const at::Tensor w = read_torch_save(path).at("w");
  EXPECT_TRUE(at::equal(w, at::tensor({1.f, 3.f, 2.f, 4.f}).view({2, 2})));
}

TEST(ClipHostileFiles, EmptyStoragesLoadAsEmptyTensors) {
  // Found by r3m_fuzz_pickle under UBSan (tests/data/fuzz_regressions/pickle/empty_storage.pkl):
  // a 0-element storage memcpy'd to the null data pointer of an empty tensor.
  test::TempDir dir;
  const at::Tensor w = read_torch_save(pickle_archive(dir, tensor_pickle("0", 0, 0, {0}, {1}), {{"0", ""}})).at("w");
  EXPECT_EQ(w.numel(), 0);
  std::map<std::string, std::string> records;  // what r3m_fuzz_pickle's loader gives
  for (int i = 0; i < 16; ++i) records[std::to_string(i)] = std::string(4096, '\0');
  try {
    read_torch_save(pickle_archive(dir, test::read_file(regression("pickle", "empty_storage.pkl")), records));
  } catch (const ModelError&) {
    // loads or is refused, never UB
  }
}

TEST(ClipHostileFiles, TensorDescriptionsThatOverflowAreRefused) {
  test::TempDir dir;
  const std::map<std::string, std::string> four = {{"0", floats({1, 2, 3, 4})}};
  const int64_t big = int64_t{1} << 62, max = std::numeric_limits<int64_t>::max();
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", 4, 0, {big, 4}, {4, 1}), four), "too large");
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", 4, 0, {3}, {max}), four), "too large");
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", 4, max, {2}, {1}), four), "too large");
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", 4, 0, {2}, {big}), four), "reaches past its storage");
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", 4, 0, {1 << 20, 1 << 20}, {0, 0}), four),
                 "reaches past its storage");
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", 4, 0, {-2, 2}, {2, 1}), four), "negative tensor size");
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", 4, -1, {2}, {1}), four), "negative tensor storage offset");
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", big, 0, {2}, {1}), four), "too few for the");
  EXPECT_REFUSED(pickle_archive(dir, tensor_pickle("0", -1, 0, {2}, {1}), four), "negative storage size");
}

TEST(ClipHostileFiles, StorageKeysNeverNameAPath) {
  test::TempDir dir;
  for (const std::string key : {"../../etc/passwd", "/etc/passwd", "a/b", ".."})
    EXPECT_REFUSED(pickle_archive(dir, tensor_pickle(key, 4, 0, {4}, {1})), "is not a plain record name");
}

TEST(ClipHostileFiles, GlobalsOutsideTheAllowListAreRefused) {
  test::TempDir dir;
  const std::string call_ls = "(" + str("ls") + "tR.";
  const std::pair<std::string, std::string> cases[] = {
      {"\x80\x02"
       "cos\nsystem\n" +
           call_ls,
       "os.system"},
      {"\x80\x02"
       "cposix\nsystem\n" +
           call_ls,
       "posix.system"},  // what pickle writes for os.system on Linux
      {"\x80\x02"
       "cbuiltins\neval\n" +
           call_ls,
       "builtins.eval"},
      {"\x80\x02"
       "c__builtin__\neval\n" +
           call_ls,
       "__builtin__.eval"},
      {"\x80\x02"
       "cbuiltins\ngetattr\n" +
           call_ls,
       "builtins.getattr"},
      {"\x80\x02"
       "csubprocess\nPopen\n" +
           call_ls,
       "subprocess.Popen"},
      {"\x80\x02"
       "csubprocess\ncheck_output\n" +
           call_ls,
       "subprocess.check_output"},
      {"\x80\x04\x8c\x02os\x94\x8c\x06system\x94\x93" + call_ls, "os.system"},  // STACK_GLOBAL
      {"\x80\x02}" + str("x") + "cos\nsystem\ns.", "os.system"},                // named, never called
      {"\x80\x02"
       "ctorch\nFloatStorage\n" +
           call_ls,
       "calls torch.FloatStorage"},  // allowed name, not callable
      {"\x80\x02"
       "(ios\nsystem\n" +
           str("ls") + ".",
       "unsupported pickle opcode 0x69"},  // INST
      {"\x80\x02"
       "cos\nsystem\n)\x81.",
       "os.system"},  // NEWOBJ
  };
  for (const auto& [pickle, part] : cases) EXPECT_REFUSED(pickle_archive(dir, pickle), part);
}

TEST(ClipHostileFiles, GlobalNamesWithControlBytesKeepMessagesOneLine) {
  // Module and storage names are the file's bytes (GLOBAL reads up to a
  // newline, so a carriage return gets through; STACK_GLOBAL takes any).
  test::TempDir dir;
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02" "cos\r\nsystem\n" "(" + str("ls") + "tR."), "os\\x0d.system");
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02" + str("os\nx") + str("sys\ntem") + "\x93."), "os\\x0ax.sys\\x0atem");
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02" "ctorch\nA\rStorage\n" "(" + str("ls") + "tR."),
                 "calls torch.A\\x0dStorage");
  EXPECT_REFUSED(pickle_archive(dir, test::read_file(regression("pickle", "global_name_with_control_bytes.pkl"))),
                 "refers to");
}

TEST(ClipHostileFiles, SelfReferencingAndDeeplyNestedPicklesAreBounded) {
  test::TempDir dir;
  // d = {}; d["a"] = d
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02}q\x00"s + str("a") + "h\x00s."s), "a dict contains itself");
  // Two dicts that contain each other through the memo.
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02}q\x00"s + str("a") + "}q\x01" + str("b") + "h\x00ss."s),
                 "a dict contains itself");

  const int deep = 1000000;
  // [[[[...]]]] 10^6 deep: torn down without recursion.
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02" + std::string(deep, ']') + std::string(deep - 1, 'a') + "."),
                 "holds no dict of tensors");
  // ((((...)))) 10^6 deep tuples, then {"x": that}.
  std::string tuples = "\x80\x02}" + str("x") + ")";
  for (int i = 0; i < deep; ++i) tuples += "\x85";
  EXPECT_NO_THROW(read_torch_save(pickle_archive(dir, tuples + "s."))) << "no tensors, but no crash either";
  // {"a": {"a": {...}}} 10^5 deep.
  std::string dicts = "\x80\x02}";
  for (int i = 0; i < 100000; ++i) dicts += str("a") + "}";
  EXPECT_REFUSED(pickle_archive(dir, dicts + std::string(100000, 's') + "."), "nest deeper than 64 levels");
  // d_i = {"l": d_{i-1}, "r": d_{i-1}}: 64 dicts, 2^63 paths to walk.
  auto key = [](uint32_t i) { return le64(i).substr(0, 4); };
  std::string diamond = "\x80\x02}r" + key(0);
  for (uint32_t i = 1; i < 64; ++i)
    diamond += "}r" + key(i) + "(" + str("l") + "j" + key(i - 1) + str("r") + "j" + key(i - 1) + "u";
  EXPECT_REFUSED(pickle_archive(dir, diamond + "j" + key(63) + "."), "reaches too many values");
}

TEST(ClipHostileFiles, ObjectAndMemoCountsAreBounded) {
  test::TempDir dir;
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02" + std::string(2200000, 'N') + "."), "objects");
  std::string memo = "\x80\x02N";
  for (uint32_t i = 0; i <= (1u << 20); ++i) memo += "r" + le64(i).substr(0, 4);
  EXPECT_REFUSED(pickle_archive(dir, memo + "."), "memo grows past");
}

// ---------------------------------------------------------------------------
// TorchScript module pickles
// ---------------------------------------------------------------------------

// A TorchScript-shaped zip (constants.pkl routes it to read_torchscript):
// data.pkl, data/<key> records, and a code/ record that is never read.
std::filesystem::path script_archive(const test::TempDir& dir, const std::string& pickle,
                                     const std::map<std::string, std::string>& records = {}) {
  return archive(dir / "script.pt", pickle, records,
                 {{"constants.pkl", "\x80\x02)."}, {"code/__torch__.py", "class M(Module): pass\n"}});
}

// A `__torch__.<name>` object given `attributes` (pickled key, value pairs) by BUILD.
std::string object(const std::string& name, const std::string& attributes) {
  return "c__torch__\n" + name + "\n)\x81}(" + attributes + "ub";
}

// A 1-D float tensor over storage `key` of `numel` elements.
std::string tensor(const std::string& key, int64_t numel) {
  return "ctorch._utils\n_rebuild_tensor_v2\n((" + str("storage") + "ctorch\nFloatStorage\n" + str(key) + str("cpu") +
         long8(numel) + "tQ" + long8(0) + "(" + long8(numel) + "t(" + long8(1) + "t\x89" "ccollections\nOrderedDict\n)Rt" +
         "R";
}

TEST(ClipHostileFiles, HandBuiltModulePickleLoadsItsTensorAttributesOnly) {
  // As TorchScript writes a module: parameters, buffers and submodules are
  // attributes beside plain values (training, ints, strings, None, lists,
  // typed lists and tagged dicts).
  test::TempDir dir;
  const std::string pickle = "\x80\x02" +
                             object("Root", str("training") + "\x88" + str("w") + tensor("0", 2) + str("n") + "K\x07" +
                                                str("s") + str("text") + str("none") + "N" + str("l") + "]" + str("ints") +
                                                "ctorch.jit._pickle\nbuild_intlist\n(]K\x01" "atR" + str("tagged") +
                                                "ctorch.jit._pickle\nrestore_type_tag\n(}" + str("Dict[str, int]") + "tR" +
                                                str("sub") + object("a.Sub", str("w") + tensor("1", 1))) +
                             ".";
  const StateDict w = load_weights(script_archive(dir, pickle, {{"0", floats({1, 2})}, {"1", floats({3})}})).tensors;
  ASSERT_EQ(w.size(), 2u);
  EXPECT_TRUE(at::equal(w.at("w"), at::tensor({1.f, 2.f})));
  EXPECT_TRUE(at::equal(w.at("sub.w"), at::tensor({3.f})));
}

TEST(ClipHostileFiles, ModuleClassesAreInertAndMalformedObjectsAreRefused) {
  test::TempDir dir;
  const std::string call_ls = "(" + str("ls") + "tR";
  const std::pair<std::string, std::string> cases[] = {
      {"c__torch__\nM\n" + call_ls + ".", "calls __torch__.M"},                     // a class is never called
      {"c__torch__.a\nM\nK\x01\x85\x81}b.", "NEWOBJ of __torch__.a.M with arguments"},  // nor constructed
      {"cos\nsystem\n)\x81}b.", "os.system"},
      {"ccollections\nOrderedDict\n)\x81.", "NEWOBJ of something that is not a TorchScript module class"},
      {"c__torchvision__\nM\n)\x81}b.", "refers to __torchvision__.M"},
      {"c__torch__\nM\n)\x81)b.", "not a dict of attributes (a class with __setstate__"},  // __getstate__ classes
      {"c__torch__\nM\n)\x81}b}b.", "BUILD of __torch__.M twice"},
      {"c__torch__\nM\n)\x81.", "module __torch__.M has no attributes (no BUILD)"},
      {"c__torch__\nM\n)\x81q\x00}"s + str("me") + "h\x00sb."s, "module __torch__.M contains itself"},
      {"c__torch__\nM\n)\x81}K\x01Nsb.", "attribute name that is not text"},
      {"\x80\x02" + object("M", str("a") + "N" + str("a") + "N") + ".", "sets attribute a twice"},
      {"\x80\x02}.", "data.pkl holds no TorchScript module object"},
      {"ctorch.jit._pickle\nbuild_intlist\n)R.", "torch.jit._pickle.build_intlist without arguments"},
      {"ctorch.jit._pickle\nbuild_tensor_from_id\n(K\x00tR."s, "refers to torch.jit._pickle.build_tensor_from_id"},
      {"\x80\x02" + object("M", str("a.w") + tensor("0", 1) + str("a") + object("A", str("w") + tensor("0", 1))) + ".",
       "two tensors are named a.w"},
  };
  for (const auto& [pickle, part] : cases) EXPECT_REFUSED(script_archive(dir, pickle, {{"0", floats({1})}}), part);

  std::string deep = "\x80\x02";
  for (int i = 0; i < 100; ++i) deep += "c__torch__\nM\n)\x81}(" + str("m");
  deep += "c__torch__\nM\n)\x81}b";
  for (int i = 0; i < 100; ++i) deep += "ub";
  EXPECT_REFUSED(script_archive(dir, deep + "."), "modules nest deeper than 64 levels");

  // m_i = M(l=m_{i-1}, r=m_{i-1}): 40 objects, 2^40 paths to flatten.
  auto key = [](uint32_t i) { return le64(i).substr(0, 4); };
  std::string diamond = "\x80\x02" + object("M", str("w") + tensor("0", 1)) + "r" + key(0);
  for (uint32_t i = 1; i < 40; ++i)
    diamond += object("M", str("l") + "j" + key(i - 1) + str("r") + "j" + key(i - 1)) + "r" + key(i);
  EXPECT_REFUSED(script_archive(dir, diamond + ".", {{"0", floats({1})}}), "more than 65536 tensors");

  // torch.save state dicts name no TorchScript classes or helpers.
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02}" + str("x") + "c__torch__\nM\n)\x81}bs."),
                 "refers to __torch__.M, which a weights file of tensors does not contain");
  EXPECT_REFUSED(pickle_archive(dir, "\x80\x02}" + str("x") + "ctorch.jit._pickle\nbuild_intlist\n(]tRs."),
                 "refers to torch.jit._pickle.build_intlist");
}

}  // namespace
}  // namespace r3m::clip
