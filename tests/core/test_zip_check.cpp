// Zip integrity checks (issue 18: CRCs never checked; issue 13: names with
// ".." or a leading '/' and absurd sizes refused). Archives are made by
// libtorch's own writer, or byte by byte where the writer cannot make them.
#include <gtest/gtest.h>

#include <caffe2/serialize/inline_container.h>
#include <zlib.h>

#include <random>

#include "../common/temp_dir.h"
#include "r3m/core/errors.h"
#include "r3m/core/zip_check.h"

namespace r3m {
namespace {

using testing::slurp;
using testing::TempDir;

std::filesystem::path torch_archive(const TempDir& dir, const std::string& name) {
  const auto path = dir / name;
  caffe2::serialize::PyTorchStreamWriter writer(path.string());
  const std::string small = "hello", big(100000, 'x');
  writer.writeRecord("data.pkl", small.data(), small.size());
  writer.writeRecord("data/0", big.data(), big.size());
  writer.writeEndOfFile();
  return path;
}

// Runs verify_zip_archive and returns the ParseError message ("" if none).
std::string zip_error(const std::filesystem::path& path) {
  try {
    verify_zip_archive(path);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

void put_le(std::string& out, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

uint32_t crc_of(const std::string& data) {
  return static_cast<uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
}

std::string raw_deflate(const std::string& data) {
  z_stream z{};
  deflateInit2(&z, 6, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&z, data.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

// A one-record zip; `declared` overrides the sizes in the directory. With
// `method` 8, `data` is the deflated bytes and `plain` what they inflate to.
std::string handmade_zip(const std::string& name, const std::string& data, uint64_t declared, int method = 0,
                         const std::string& plain = "") {
  const uint32_t crc = crc_of(method == 8 ? plain : data);
  const uint64_t uncompressed = method == 8 ? plain.size() : declared;
  std::string zip;
  put_le(zip, 0x04034b50, 4);
  put_le(zip, 20, 2), put_le(zip, 0, 2), put_le(zip, method, 2), put_le(zip, 0, 4);
  put_le(zip, crc, 4), put_le(zip, data.size(), 4), put_le(zip, data.size(), 4);
  put_le(zip, name.size(), 2), put_le(zip, 0, 2);
  zip += name + data;
  const uint64_t directory = zip.size();
  const bool zip64 = declared > 0xFFFFFFFF;
  put_le(zip, 0x02014b50, 4);
  put_le(zip, 20, 2), put_le(zip, 20, 2), put_le(zip, 0, 2), put_le(zip, method, 2), put_le(zip, 0, 4);
  put_le(zip, crc, 4), put_le(zip, zip64 ? 0xFFFFFFFF : declared, 4), put_le(zip, zip64 ? 0xFFFFFFFF : uncompressed, 4);
  put_le(zip, name.size(), 2), put_le(zip, zip64 ? 20 : 0, 2), put_le(zip, 0, 2);
  put_le(zip, 0, 2), put_le(zip, 0, 2), put_le(zip, 0, 4), put_le(zip, 0, 4);
  zip += name;
  if (zip64) put_le(zip, 1, 2), put_le(zip, 16, 2), put_le(zip, uncompressed, 8), put_le(zip, declared, 8);
  const uint64_t directory_size = zip.size() - directory;
  put_le(zip, 0x06054b50, 4);
  put_le(zip, 0, 2), put_le(zip, 0, 2), put_le(zip, 1, 2), put_le(zip, 1, 2);
  put_le(zip, directory_size, 4), put_le(zip, directory, 4), put_le(zip, 0, 2);
  return zip;
}

TEST(ZipCheck, TorchArchivePasses) {
  TempDir dir;
  const ZipCheck check = verify_zip_archive(torch_archive(dir, "a.pt"));
  EXPECT_GE(check.records, 3u) << "data.pkl, data/0 and libtorch's version record";
  EXPECT_GE(check.bytes, 100005u);
}

TEST(ZipCheck, FlippedByteInARecordFailsItsCrc) {
  TempDir dir;
  const auto path = torch_archive(dir, "a.pt");
  std::string bytes = slurp(path);
  const size_t at = bytes.find(std::string(1000, 'x'));
  ASSERT_NE(at, std::string::npos);
  bytes[at + 500] ^= 0x10;
  const auto bad = dir.write("flipped.pt", bytes);
  const std::string msg = zip_error(bad);
  EXPECT_NE(msg.find("record a/data/0 fails its CRC check"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
}

TEST(ZipCheck, TruncatedArchiveIsRefused) {
  TempDir dir;
  const std::string bytes = slurp(torch_archive(dir, "a.pt"));
  for (size_t keep : {size_t{0}, size_t{10}, bytes.size() / 2, bytes.size() - 1})
    EXPECT_NE(zip_error(dir.write("cut.pt", bytes.substr(0, keep))), "") << keep;
}

TEST(ZipCheck, DotDotAndAbsoluteNamesAreRefused) {
  TempDir dir;
  {
    caffe2::serialize::PyTorchStreamWriter writer((dir / "dotdot.pt").string());
    writer.writeRecord("../../etc/passwd", "x", 1);
    writer.writeEndOfFile();
  }
  EXPECT_NE(zip_error(dir / "dotdot.pt").find("not a plain relative path"), std::string::npos);
  for (const std::string name : {"/etc/passwd", "archive/..", "..\\evil", "a/../../b"}) {
    const auto path = dir.write("hand.zip", handmade_zip(name, "data", 4));
    EXPECT_NE(zip_error(path).find("not a plain relative path"), std::string::npos) << name;
  }
  EXPECT_EQ(zip_error(dir.write("ok.zip", handmade_zip("archive/data/0", "data", 4))), "");
  EXPECT_EQ(zip_error(dir.write("dots.zip", handmade_zip("archive/a..b", "data", 4))), "")
      << "'..' inside a name is fine";
}

TEST(ZipCheck, ControlBytesInRecordNamesKeepTheMessageOneLine) {
  // Broke r3m_fuzz_zip's one-line contract (tests/data/fuzz_regressions/zip/):
  // a record name is the file's bytes, and a newline in it split the message.
  TempDir dir;
  const std::string name = "archive/data\n.pkl\r\x1b";
  std::string zip = handmade_zip(name, "data", 4);
  zip[30 + name.size()] ^= 0x01;  // the record's first byte, after its local header and name
  const std::string msg = zip_error(dir.write("nl.zip", zip));
  EXPECT_NE(msg.find("record archive/data\\x0a.pkl\\x0d\\x1b fails its CRC check"), std::string::npos) << msg;
  EXPECT_EQ(msg.find_first_of("\n\r\x1b"), std::string::npos) << msg;
  const std::string checked_in = R3M_SOURCE_DIR "/tests/data/fuzz_regressions/zip/newline_in_record_name.zip";
  const std::string found = zip_error(checked_in);
  EXPECT_NE(found, "");
  EXPECT_EQ(found.find_first_of("\n\r"), std::string::npos) << found;
}

std::filesystem::path pickle_archive(const TempDir& dir, const std::string& record, const std::string& pickle) {
  const auto path = dir / "p.pt";
  caffe2::serialize::PyTorchStreamWriter writer(path.string());
  writer.writeRecord(record, pickle.data(), pickle.size());
  writer.writeEndOfFile();
  return path;
}

TEST(ZipCheck, PicklesThatMakeLibtorchAllocateWhatTheyDeclareAreRefused) {
  // Found by r3m_fuzz_weights (tests/data/fuzz_regressions/weights/debug_pkl_declares_2gib.records):
  // libtorch's Unpickler, rendering an error in a TorchScript archive, read
  // code/__torch__.py.debug_pkl and reserved the 2.4 GB its BINUNICODE
  // declared; a LONG_BINPUT index grows its memo to that many entries.
  TempDir dir;
  const std::string huge_string = std::string("\x80\x02X\xff\xff\xff\x7f", 7) + "abc.";
  std::string msg = zip_error(pickle_archive(dir, "code/__torch__.py.debug_pkl", huge_string));
  EXPECT_NE(msg.find("record p/code/__torch__.py.debug_pkl is a damaged pickle: an item declares 2147483647 bytes "
                     "where 4 are left at byte 7"),
            std::string::npos)
      << msg;
  const std::string huge_memo = std::string("\x80\x02Nr\xff\xff\xff\xff.", 9);
  msg = zip_error(pickle_archive(dir, "data.pkl", huge_memo));
  EXPECT_NE(msg.find("memo index 4294967295 skips ahead of the 0 stored"), std::string::npos) << msg;
  for (const std::string& tail : {std::string("\x8d") + std::string(8, '\xff'), std::string("\x8a\x09", 2),
                                  std::string("B\x10\x00\x00\x00", 5), std::string("\x8c\x05" "ab", 4)})
    EXPECT_NE(zip_error(pickle_archive(dir, "constants.pkl", "\x80\x02" + tail)).find("damaged pickle"), std::string::npos)
        << "opcode " << static_cast<int>(static_cast<unsigned char>(tail[0]));
  // What picklers write passes: sequential memo, lengths that fit, text
  // opcodes; the same bytes outside a .pkl record are not scanned.
  const std::string fine = std::string("\x80\x02}q\x00(X\x01\x00\x00\x00" "aq\x01" "ccollections\nOrderedDict\nq\x02)Rq\x03"
                                       "h\x01\x94\x8c\x02" "hiu.", 54);
  EXPECT_EQ(zip_error(pickle_archive(dir, "data.pkl", fine)), "");
  EXPECT_EQ(zip_error(pickle_archive(dir, "data/0", huge_string)), "") << "tensor bytes are not pickles";
}

TEST(ZipCheck, AbsurdDeclaredSizesAreRefusedBeforeReading) {
  TempDir dir;
  for (uint64_t declared : {uint64_t{5}, uint64_t{1} << 31, uint64_t{1} << 40, ~uint64_t{0} - 8}) {
    const std::string msg = zip_error(dir.write("big.zip", handmade_zip("archive/data/0", "data", declared)));
    EXPECT_NE(msg.find("more than the file holds"), std::string::npos) << declared << ": " << msg;
  }
}

TEST(ZipCheck, DeflatedRecordsAreInflatedForTheirCrcAndBounded) {
  // TorchScript archives deflate their code/ records.
  TempDir dir;
  const std::string plain = "def forward(self):\n" + std::string(5000, ' ') + "return 1\n";
  const std::string packed = raw_deflate(plain);
  ASSERT_LT(packed.size(), plain.size());
  EXPECT_EQ(zip_error(dir.write("ok.zip", handmade_zip("a/code/x.py", packed, packed.size(), 8, plain))), "");
  std::string flipped = packed;
  flipped[flipped.size() / 2] ^= 0x04;
  EXPECT_NE(zip_error(dir.write("bad.zip", handmade_zip("a/code/x.py", flipped, flipped.size(), 8, plain))), "");
  // Declared smaller than what it inflates to: a zip bomb is cut off there.
  const std::string msg =
      zip_error(dir.write("bomb.zip", handmade_zip("a/code/x.py", packed, packed.size(), 8, plain.substr(0, 100))));
  EXPECT_NE(msg.find("does not inflate to its declared 100 bytes"), std::string::npos) << msg;
  EXPECT_NE(zip_error(dir.write("m.zip", handmade_zip("a/x", "data", 4, 12))).find("zip method 12"), std::string::npos);
}

TEST(ZipCheck, MutatedArchivesNeverCrash) {
  // A bounded mutation fuzz (seeded): every mutant passes or is refused with
  // a ParseError, under ASan/UBSan in the sanitizer job.
  TempDir dir;
  const std::string original = slurp(torch_archive(dir, "a.pt"));
  std::mt19937 rng(18);
  int refused = 0;
  for (int i = 0; i < 300; ++i) {
    std::string bytes = original;
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int e = 0; e < edits; ++e) {
      // Bias towards the headers at both ends, where the offsets live.
      const size_t span = std::min<size_t>(bytes.size(), 400);
      const size_t at = rng() % 2 ? rng() % span : bytes.size() - 1 - rng() % span;
      bytes[at] = static_cast<char>(rng());
    }
    const auto path = dir.write("mutant.pt", bytes);
    try {
      verify_zip_archive(path);
    } catch (const ParseError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 50) << "most mutants hit a checked field";
}

}  // namespace
}  // namespace r3m
