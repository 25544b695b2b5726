// A scored run: the MES of the mesh every render_every iterations (issue 15 item 4).
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include <cmath>

#include "r3m/clip/clip.h"
#include "r3m/core/errors.h"
#include "r3m/eval/mes.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/primitives.h"
#include "r3m/stylize/guidance_factory.h"
#include "r3m/stylize/outputs.h"
#include "r3m/stylize/session.h"
#include "../common/shared_data.h"

namespace r3m {
namespace {

using testing::kData;

const std::string kTinyClip = kData + "/clip/tiny-clip.pt";
const std::string kTinyVocab = kData + "/clip/bpe_simple_vocab_16e6.txt.gz";

StylizeConfig scored_config() {
  StylizeConfig c;
  c.iterations = 5;
  c.render_every = 2;
  c.n_views = 2;
  c.render_size = 32;
  c.nsf.width = 32;
  c.nsf.fourier_features = 16;
  c.remesh = false;
  c.prompts = {{"a candle", 1.0}, {"a red horse", 3.0}};
  c.score_model = kTinyClip;
  c.vocab = kTinyVocab;
  return c;
}

TEST(RunScore, ScoresEveryRenderEveryAndTheLastIterationWithThePromptsWeightedMes) {
  const StylizeConfig c = scored_config();
  // Target guidance optimizes; the scorer only measures (its model may differ from the guidance's).
  Session session(make_icosphere(2), c, std::make_unique<TargetMeshGuidance>(make_cube()));
  session.set_scorer(make_scorer(c));
  IterationLog last;
  for (int i = 0; i < c.iterations; ++i) last = session.step();
  const IterationHistory history = session.snapshot()->history;
  for (const IterationLog& log : history) {
    const bool scored = log.iteration % 2 == 0 || log.iteration == c.iterations;
    EXPECT_EQ(std::isfinite(log.score), scored) << "iteration " << log.iteration;
    EXPECT_EQ(log.seconds.count("score"), scored ? 1u : 0u);
  }
  const auto snap = session.snapshot();
  const clip::Clip model = clip::Clip::load(kTinyClip, kTinyVocab);
  const double candle = mesh_evaluation_score(snap->vertices, snap->faces, snap->colors, model, "a candle").mean;
  const double horse = mesh_evaluation_score(snap->vertices, snap->faces, snap->colors, model, "a red horse").mean;
  EXPECT_NEAR(last.score, (1.0 * candle + 3.0 * horse) / 4.0, 1e-9);
  EXPECT_NE(candle, horse) << "the weighting is visible";

  // log.jsonl keeps the scores as "mes" and reads them back (a resumed run keeps them).
  const ParsedLog parsed = parse_log_jsonl(log_jsonl(history, {}));
  ASSERT_EQ(parsed.iterations.size(), history.size());
  for (std::size_t i = 0; i < history.size(); ++i) {
    EXPECT_EQ(std::isfinite(parsed.iterations[i].score), std::isfinite(history[i].score));
    if (std::isfinite(history[i].score)) {
      EXPECT_DOUBLE_EQ(parsed.iterations[i].score, history[i].score);
    }
    EXPECT_EQ(parsed.iterations[i].terms.count("mes"), 0u) << "a score, not a loss term";
  }
}

TEST(RunScore, AnEmptyScorerStopsScoring) {
  StylizeConfig c = scored_config();
  Session session(make_icosphere(1), c, std::make_unique<TargetMeshGuidance>(make_cube()));
  session.set_scorer(make_scorer(c));
  session.step();
  EXPECT_TRUE(std::isfinite(session.step().score)) << "iteration 2 is scored";
  session.set_scorer({});
  session.step();
  EXPECT_FALSE(std::isfinite(session.step().score)) << "iteration 4 would be scored";
}

TEST(RunScore, MakeScorerNeedsAModelFileAndATextPrompt) {
  StylizeConfig c = scored_config();
  c.score_model = "";
  EXPECT_FALSE(make_scorer(c)) << "no score_model: no scorer";
  c.score_model = "/no/such/model.pt";
  EXPECT_THROW(make_scorer(c), FileNotFoundError);
  c.score_model = kTinyClip;
  c.prompts.clear();
  c.target_mesh = "target.obj";
  EXPECT_THROW(make_scorer(c), ConfigError);
}

TEST(RunScore, ScoreModelIsAnOutputsFieldThatNeedsARestart) {
  EXPECT_TRUE(field_needs_restart("score_model"));
  StylizeConfig c;
  EXPECT_TRUE(set_config_field(c, "score_model", "\"clip.pt\"")) << "needs a restart";
  EXPECT_EQ(c.score_model, "clip.pt");
  EXPECT_NE(config_to_json(c).find("\"score_model\": \"clip.pt\""), std::string::npos);
}

}  // namespace
}  // namespace r3m
