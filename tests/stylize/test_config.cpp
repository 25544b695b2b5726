// StylizeConfig: defaults, JSON round trip, field errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "r3m/core/errors.h"
#include "r3m/stylize/config.h"

namespace r3m {
namespace {

void expect_config_error(const std::string& json, const std::string& needle) {
  try {
    config_from_json(json);
    FAIL() << "accepted " << json;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Config, PaperAndText2MeshDefaults) {
  const StylizeConfig c;
  EXPECT_EQ(c.iterations, 1500);
  EXPECT_DOUBLE_EQ(c.learning_rate, 5e-4);
  EXPECT_DOUBLE_EQ(c.normal_r, 0.4);
  EXPECT_EQ(c.n_views, 5);
  EXPECT_FLOAT_EQ(static_cast<float>(c.density_weight), 0.1f);  // not the paper's 150: docs/method.md 16
  EXPECT_EQ(c.remesh_every, 10);
  EXPECT_DOUBLE_EQ(c.nsf.sigma, 5.0);
  EXPECT_EQ(c.precision, Precision::Auto);
  EXPECT_FALSE(c.draft);
  EXPECT_NO_THROW(validate(c));
}

TEST(Config, SymmetryIsAnAxisNameAndNeedsARestart) {
  EXPECT_EQ(config_from_json(R"({"symmetry": "z"})").nsf.symmetry, Symmetry::kZ);
  EXPECT_NE(config_to_json(StylizeConfig{}).find(R"("symmetry": "none")"), std::string::npos);
  expect_config_error(R"({"symmetry": "w"})", R"(symmetry must be "none" or "x" or "y" or "z", got "w")");
  StylizeConfig c;
  EXPECT_TRUE(set_config_field(c, "symmetry", "\"x\"")) << "the style field is built with it";
  EXPECT_EQ(c.nsf.symmetry, Symmetry::kX);
}

TEST(Config, PrecisionIsAStringAndOldBf16ConfigsStillRead) {
  EXPECT_EQ(config_from_json(R"({"precision": "bf16"})").precision, Precision::BFloat16);
  EXPECT_EQ(config_from_json(R"({"precision": "fp32"})").precision, Precision::Float32);
  EXPECT_NE(config_to_json(StylizeConfig{}).find(R"("precision": "auto")"), std::string::npos);
  EXPECT_EQ(config_from_json(R"({"bf16": true})").precision, Precision::BFloat16);
  EXPECT_EQ(config_from_json(R"({"bf16": false})").precision, Precision::Float32);
  expect_config_error(R"({"precision": "fp16"})", "precision must be auto, fp32 or bf16, got 'fp16'");
  expect_config_error(R"({"precision": 16})", "precision must be \"auto\", \"fp32\" or \"bf16\", got 16");
  expect_config_error(R"({"bf16": true, "precision": "fp32"})", "keep only precision");
  StylizeConfig c;
  EXPECT_TRUE(set_config_field(c, "precision", "fp32")) << "the CLIP model and the NSF are built with it";
  EXPECT_EQ(c.precision, Precision::Float32);
  set_config_field(c, "bf16", "true");
  EXPECT_EQ(c.precision, Precision::BFloat16);
  EXPECT_THROW(set_config_field(c, "bf16", "maybe"), ConfigError);
}

TEST(Config, EffectivePrecisionFollowsTheCpu) {
  const Precision expected = cpu_bf16_support().empty() ? Precision::Float32 : Precision::BFloat16;
  EXPECT_EQ(effective_precision(Precision::Auto), expected);
  EXPECT_EQ(effective_precision(Precision::Float32), Precision::Float32);
  EXPECT_EQ(effective_precision(Precision::BFloat16), Precision::BFloat16);
  for (Precision p : {Precision::Auto, Precision::Float32, Precision::BFloat16})
    EXPECT_EQ(parse_precision(precision_name(p)), p);
}

TEST(Config, JsonRoundTripKeepsEveryField) {
  StylizeConfig c;
  c.prompts = {{"a candle made of colorful crochet", 1.0}, {"wax", 0.5}};
  c.learning_rate = 1e-3;
  c.nsf.sigma = 3;
  c.remesh_options.alpha = 0.3f;
  c.remesh_options.collapse_rule = CollapseRule::kLiteral;
  c.remesh_options.beta = 0.2f;
  c.background = {0.0, 0.5, 1.0};
  const std::string json = config_to_json(c);
  const StylizeConfig back = config_from_json(json);
  EXPECT_EQ(config_to_json(back), json);
  EXPECT_EQ(back.prompts.size(), 2u);
  EXPECT_EQ(back.remesh_options.collapse_rule, CollapseRule::kLiteral);
  EXPECT_EQ(config_field_names().size(), 83u) << "a new field needs a line in visit_fields";
}

TEST(Config, PartialJsonKeepsDefaults) {
  const StylizeConfig c = config_from_json(R"({"iterations": 40, "nsf": {"width": 64}, "prompts": ["a vase"]})");
  EXPECT_EQ(c.iterations, 40);
  EXPECT_EQ(c.nsf.width, 64);
  EXPECT_EQ(c.nsf.fourier_features, 256);
  ASSERT_EQ(c.prompts.size(), 1u);
  EXPECT_EQ(c.prompts[0].text, "a vase");
}

TEST(Config, BadValuesNameTheField) {
  expect_config_error(R"({"learning_rate": -1})", "learning_rate must be in (0, 1]");
  expect_config_error(R"({"learning_rate": 1e30})", "learning_rate must be in (0, 1]");
  expect_config_error(R"({"iterations": 99999999999})", "iterations must be in [0, 1000000]");
  expect_config_error(R"({"n_views": 0})", "n_views");
  expect_config_error(R"({"nsf": {"sigma": 0}})", "nsf.sigma");
  expect_config_error(R"({"iterations": "many"})", "iterations must be an integer");
  expect_config_error(R"({"learnig_rate": 0.1})", "unknown config field 'learnig_rate'");
  expect_config_error(R"({"remesh_options": {"alpha": 2}})", "remesh_options");
  expect_config_error("{not json", "not valid JSON");
}

TEST(Config, TextureIsZeroOrAPowerOfTwoUpTo8192) {
  for (const char* bad : {"1000", "8", "16384", "-1024", "1024.5", "true"})
    expect_config_error(std::string(R"({"texture": )") + bad + "}", "texture must be");
  for (int good : {0, 16, 1024, 8192}) {
    EXPECT_EQ(config_from_json(R"({"texture": )" + std::to_string(good) + "}").texture, good);
  }
  StylizeConfig config;
  EXPECT_FALSE(set_config_field(config, "texture", "2048")) << "an output choice: no restart";
  EXPECT_EQ(config.texture, 2048);
}

TEST(Config, SetFieldSaysWhenARestartIsNeeded) {
  StylizeConfig c;
  EXPECT_FALSE(set_config_field(c, "learning_rate", "0.002"));
  EXPECT_DOUBLE_EQ(c.learning_rate, 0.002);
  EXPECT_TRUE(set_config_field(c, "nsf.sigma", "2"));
  EXPECT_TRUE(set_config_field(c, "remesh_options.crease_degrees", "45")) << "creases are the input's";
  EXPECT_FALSE(set_config_field(c, "remesh_options.budget_factor", "2"));
  EXPECT_FALSE(set_config_field(c, "background", "0,0,0"));
  EXPECT_DOUBLE_EQ(c.background[2], 0.0);
  EXPECT_THROW(set_config_field(c, "radius", "-3"), ConfigError);
  EXPECT_DOUBLE_EQ(c.radius, 1.5) << "a rejected change leaves the config as it was";
}

// A live edit is parsed once where it enters; the viewer's config and the
// session's then take the typed value, with the bounds checked on each.
TEST(ConfigEdit, ParsedOnceAppliesToAnyConfig) {
  const ConfigEdit rate = parse_config_edit("learning_rate", "0.002");
  EXPECT_FALSE(rate.restart);
  EXPECT_EQ(rate.json_value, "0.002");
  StylizeConfig a, b;
  b.iterations = 7;
  apply_config_edit(a, rate);
  apply_config_edit(b, rate);
  EXPECT_DOUBLE_EQ(a.learning_rate, 0.002);
  EXPECT_DOUBLE_EQ(b.learning_rate, 0.002);
  EXPECT_EQ(b.iterations, 7) << "the edit is one field, not a whole config";

  EXPECT_THROW(parse_config_edit("learning_rate", "\"fast\""), ConfigError) << "the type is checked at the edge";
  EXPECT_THROW(parse_config_edit("iterations", "2.5"), ConfigError);
  EXPECT_THROW(parse_config_edit("no_such_field", "1"), ConfigError);
  const ConfigEdit too_fast = parse_config_edit("learning_rate", "5");  // a number: the bounds are the config's
  StylizeConfig c;
  EXPECT_THROW(apply_config_edit(c, too_fast), ConfigError);
  EXPECT_DOUBLE_EQ(c.learning_rate, StylizeConfig{}.learning_rate) << "a refused edit leaves the config as it was";

  const ConfigEdit radius = parse_config_edit("local_min_radius", "1.2");  // bounded by radius, per config
  StylizeConfig near, far;
  far.radius = 1.0;
  EXPECT_NO_THROW(apply_config_edit(near, radius));
  EXPECT_THROW(apply_config_edit(far, radius), ConfigError);

  const ConfigEdit symmetry = parse_config_edit("symmetry", "x");  // a bare name
  EXPECT_TRUE(symmetry.restart);
  apply_config_edit(c, symmetry);
  EXPECT_EQ(c.nsf.symmetry, Symmetry::kX);
  EXPECT_EQ(parse_config_edit("bf16", "true").field, "precision") << "the replaced field still reads";
}

// r3m_fuzz_config: a field name or value is the user's text (a JSON key, a
// viewer edit, a CLI argument); it broke the one-line message, or escaped as
// nlohmann's own exceptions instead of ConfigError.
TEST(Config, HostileFieldNamesAndValuesGiveOneConfigErrorLine) {
  auto config_error = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find_first_of("\n\r"), std::string::npos) << msg;
      return msg;
    }
    ADD_FAILURE() << "accepted";
    return std::string();
  };
  EXPECT_NE(config_error([] { config_from_json("{\"a\\nb\": 1}"); }).find("unknown config field 'a\\x0ab'"),
            std::string::npos);
  EXPECT_NE(config_error([] { config_from_json(R"({"precision": "f\rp"})"); }).find("got 'f\\x0dp'"),
            std::string::npos);
  StylizeConfig c;
  EXPECT_NE(config_error([&] { set_config_field(c, "learning\nrate", "1"); }).find("unknown config field 'learning\\x0arate'"),
            std::string::npos);
  EXPECT_NE(config_error([&] { set_config_field(c, "a~b", "1"); }).find("unknown config field 'a~b'"), std::string::npos)
      << "was nlohmann's json_pointer parse_error";
  EXPECT_NE(config_error([&] { set_config_field(c, "nsf", R"({"width": 8})"); }).find("unknown config field 'nsf'"),
            std::string::npos)
      << "only single fields, as the viewer and the CLI set them";
  EXPECT_NE(config_error([&] { set_config_field(c, "image_prompt", "cat\xff.png"); }).find("must be UTF-8 text"),
            std::string::npos)
      << "was nlohmann's type_error 316 from dump()";
  config_error([&] { set_config_field(c, "bf16", "ma\nybe"); });
  config_error([&] { set_config_field(c, "radius", "1e400\n"); });
  EXPECT_EQ(config_to_json(c), config_to_json(StylizeConfig{})) << "every refusal left the config as it was";
  std::ifstream in(R3M_SOURCE_DIR "/tests/data/fuzz_regressions/config/field_name_with_newlines", std::ios::binary);
  const std::string found{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const size_t nul = found.find('\0');
  ASSERT_NE(nul, std::string::npos);
  config_error([&] { set_config_field(c, found.substr(0, nul), found.substr(nul + 1)); });
}

// Issue 18: values JSON's own conversions used to coerce silently.
TEST(Config, CoercedValuesAreRefused) {
  expect_config_error(R"({"seed": -1})", "seed must be an integer in [0, 18446744073709551615], got -1");
  expect_config_error(R"({"seed": 18446744073709551616})", "config field seed must be an integer");
  expect_config_error(R"({"iterations": 2.5})", "iterations must be an integer");
  expect_config_error(R"({"n_views": 1.5})", "n_views must be an integer");
  expect_config_error(R"({"render_size": 64.9})", "render_size must be an integer");
  expect_config_error(R"({"iterations": 9223372036854775808})", "iterations must be an integer");
  expect_config_error(R"({"threads": 4294967297})", "threads must be an integer");
  expect_config_error(R"({"remesh_options": {"collapse_rule": "bogus"}})",
                      R"(collapse_rule must be "flat" or "literal", got "bogus")");
  expect_config_error(R"({"radius": 1e300})", "radius must be in (0, 9]");
  expect_config_error(R"({"radius": 1e400})", "too large for a double");
  expect_config_error(R"({"radius": true})", "radius must be a number");
  expect_config_error(R"({"antialias": 1})", "antialias must be true or false");
  expect_config_error(R"({"center_elev_deg": 91})", "center_elev_deg must be in [-90, 90]");
  expect_config_error(R"({"center_azim_deg": -1e9})", "center_azim_deg must be in [-360, 360]");
  expect_config_error(R"({"remesh_options": {"alpha": 1e300}})", "single precision");
  expect_config_error(R"({"nsf": {"width": 100000000}})", "nsf.width must be in [1, 4096]");
  expect_config_error(R"({"background": [0, 0]})", "background must be an array of 3 numbers");
  expect_config_error(R"({"prompts": [{"text": "a", "weight": "heavy"}]})", "prompts[].weight must be a number");
  // Integral floats and the full uint64 range stay accepted.
  EXPECT_EQ(config_from_json(R"({"iterations": 1e3})").iterations, 1000);
  EXPECT_EQ(config_from_json(R"({"seed": 18446744073709551615})").seed, 18446744073709551615ull);
}

TEST(Config, SetFieldRefusesCoercionsAndKeepsTheConfig) {
  StylizeConfig c;
  for (const auto& [field, value] :
       std::vector<std::pair<std::string, std::string>>{{"seed", "-1"},
                                                        {"seed", "18446744073709551616"},
                                                        {"iterations", "2.5"},
                                                        {"n_views", "1.5"},
                                                        {"render_size", "64.9"},
                                                        {"remesh_options.collapse_rule", "bogus"},
                                                        {"radius", "1e300"},
                                                        {"radius", "1e400"}}) {
    EXPECT_THROW(set_config_field(c, field, value), ConfigError) << field << " " << value;
  }
  EXPECT_EQ(config_to_json(c), config_to_json(StylizeConfig{}));
  EXPECT_EQ(
      config_from_json(R"({"remesh_options": {"collapse_rule": "literal", "beta": 0.2}})").remesh_options.collapse_rule,
      CollapseRule::kLiteral);
}

TEST(Config, FileThatIsADirectoryIsRefused) {
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_THROW(config_from_file(dir), NotAFileError);
  EXPECT_THROW(config_from_file(dir / "no-such-config-r3m.json"), FileNotFoundError);
}

}  // namespace
}  // namespace r3m
