// What the viewer does with the config on every frame and on every live
// edit, against the same run's baseline: the JSON-document path the
// viewer and the session took before (serialize the whole config, parse it
// back, look each field up; merge an edit into the document and read the
// whole config again, three times per edit).
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "r3m/stylize/config.h"

namespace {

using nlohmann::json;

std::string value_at(const json& config, const std::string& field) {
  std::string pointer = "/" + field;
  for (char& c : pointer) c = c == '.' ? '/' : c;
  return config.at(json::json_pointer(pointer)).dump();
}

// range(0): 0 = config_field_values, 1 = through the whole JSON document (baseline).
void BM_ConfigFieldValues(benchmark::State& state) {
  const r3m::StylizeConfig config;
  const std::vector<std::string> names = r3m::config_field_names();
  for (auto _ : state) {
    std::map<std::string, std::string> values;
    if (state.range(0) == 0) {
      values = r3m::config_field_values(config);
    } else {
      const json document = json::parse(r3m::config_to_json(config));
      for (const std::string& field : names) values.emplace(field, value_at(document, field));
    }
    benchmark::DoNotOptimize(values);
  }
}
BENCHMARK(BM_ConfigFieldValues)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One live edit as it reaches three configs (the viewer's, the session's
// probe, the session's own). range(0): 0 = parsed once (ConfigEdit), 1 =
// merged into each config's JSON document and read back (baseline).
void BM_LiveEdit(benchmark::State& state) {
  r3m::StylizeConfig configs[3];
  int step = 0;
  for (auto _ : state) {
    const std::string value = json(1e-4 * (1 + (++step % 7))).dump();
    if (state.range(0) == 0) {
      const r3m::ConfigEdit edit = r3m::parse_config_edit("learning_rate", value);
      for (r3m::StylizeConfig& c : configs) r3m::apply_config_edit(c, edit);
    } else {
      for (r3m::StylizeConfig& c : configs) {
        json merged = json::parse(r3m::config_to_json(c));
        merged.merge_patch(json{{"learning_rate", json::parse(value)}});
        c = r3m::config_from_json(merged.dump());
      }
    }
    benchmark::DoNotOptimize(configs);
  }
}
BENCHMARK(BM_LiveEdit)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
