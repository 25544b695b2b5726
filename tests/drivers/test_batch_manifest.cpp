// read_batch_manifest and batch_job_state, without running a job.
#include <gtest/gtest.h>

#include <filesystem>

#include "../common/shared_data.h"
#include "../common/temp_dir.h"
#include "r3m/core/errors.h"
#include "r3m/drivers/batch.h"

namespace r3m {
namespace {

namespace fs = std::filesystem;
using testing::kData;
using testing::TempDir;

const std::string kMesh = kData + "/meshes/candle.obj";

TEST(BatchManifest, ReadsEachLineOverTheDefaults) {
  TempDir dir;
  const fs::path manifest =
      dir.write("jobs.jsonl", "{\"mesh\": \"" + kMesh + "\", \"target\": \"" + kMesh +
                                  "\", \"config\": {\"iterations\": 7, \"nsf\": {\"width\": 32}}}\n"
                                  "\n"
                                  "{\"name\": \"second\", \"mesh\": \"" + kMesh + "\", \"prompt\": [\"a\", \"b\"]}\n");
  StylizeConfig defaults;
  defaults.iterations = 11;
  const std::vector<BatchJob> jobs = read_batch_manifest(manifest, defaults);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].error, "");
  EXPECT_EQ(jobs[0].name, "job-0");
  EXPECT_EQ(jobs[0].line, 1u);
  EXPECT_EQ(jobs[0].config.iterations, 7);
  EXPECT_EQ(jobs[0].config.nsf.width, 32);
  EXPECT_EQ(fs::path(jobs[0].config.target_mesh), fs::path(kMesh));
  EXPECT_EQ(jobs[1].error, "");
  EXPECT_EQ(jobs[1].name, "second");
  EXPECT_EQ(jobs[1].index, 1u);
  EXPECT_EQ(jobs[1].line, 3u);  // the blank line counts as a line, not as a job
  EXPECT_EQ(jobs[1].config.iterations, 11);
  ASSERT_EQ(jobs[1].config.prompts.size(), 2u);
  EXPECT_EQ(jobs[1].config.prompts[1].text, "b");
}

TEST(BatchManifest, ABadLineBecomesAJobWithItsError) {
  TempDir dir;
  const std::string good = "{\"mesh\": \"" + kMesh + "\", \"target\": \"" + kMesh + "\"";
  const fs::path manifest = dir.write("jobs.jsonl", good + ", \"name\": \"a\"}\n" +                  // fine
                                                        good + ", \"colour\": 1}\n" +                // unknown key
                                                        good + ", \"config\": {\"iterations\": -3}}\n" +  // invalid value
                                                        "not json\n" +                               //
                                                        good + ", \"name\": \"a\"}\n");              // repeated name
  const std::vector<BatchJob> jobs = read_batch_manifest(manifest, StylizeConfig{});
  ASSERT_EQ(jobs.size(), 5u);
  EXPECT_EQ(jobs[0].error, "");
  EXPECT_NE(jobs[1].error.find("line 2: unknown key \"colour\""), std::string::npos) << jobs[1].error;
  EXPECT_NE(jobs[2].error.find("line 3: "), std::string::npos) << jobs[2].error;
  EXPECT_NE(jobs[2].error.find("iterations"), std::string::npos) << jobs[2].error;
  EXPECT_NE(jobs[3].error.find("line 4: not a JSON object"), std::string::npos) << jobs[3].error;
  EXPECT_NE(jobs[4].error.find("name 'a' is also line 1's"), std::string::npos) << jobs[4].error;
}

TEST(BatchManifest, AMissingOrEmptyManifestThrows) {
  TempDir dir;
  EXPECT_THROW(read_batch_manifest(dir / "none.jsonl", StylizeConfig{}), FileNotFoundError);
  EXPECT_THROW(read_batch_manifest(dir.write("blank.jsonl", "\n  \n"), StylizeConfig{}), InputError);
}

TEST(BatchJobState, ANewJobIsPendingAndABadLineFailed) {
  TempDir dir;
  const fs::path manifest = dir.write(
      "jobs.jsonl", "{\"mesh\": \"" + kMesh + "\", \"target\": \"" + kMesh + "\"}\n{\"mesh\": \"nowhere.obj\"}\n");
  const std::vector<BatchJob> jobs = read_batch_manifest(manifest, StylizeConfig{});
  ASSERT_EQ(jobs.size(), 2u);
  const BatchResult fresh = batch_job_state(jobs[0], dir / "out");
  EXPECT_EQ(fresh.status, BatchStatus::kPending);
  EXPECT_FALSE(fresh.has_run_dir);
  EXPECT_EQ(batch_run_dir(dir / "out", jobs[0]), dir / "out" / "runs" / "job-0");
  const BatchResult bad = batch_job_state(jobs[1], dir / "out");
  EXPECT_EQ(bad.status, BatchStatus::kFailed);
  EXPECT_NE(bad.error.find("not found"), std::string::npos) << bad.error;
  EXPECT_STREQ(batch_status_name(BatchStatus::kInterrupted), "interrupted");
}

}  // namespace
}  // namespace r3m
