// libFuzzer harness for config parsing (engine/stylize/src/config.cpp): the
// input is a config JSON for config_from_json, or, when it holds a NUL byte,
// "field\0value" for set_config_field (what the viewer's panel and the CLI's
// --<field> options call). Contract: every input either gives a config or
// throws ConfigError with a one-line message; an accepted config survives
// config_to_json -> config_from_json unchanged; a refused set_config_field
// leaves the config untouched. Seeds: tests/data/fuzz_seeds/config.
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "r3m/core/errors.h"
#include "r3m/stylize/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t nul = input.find('\0');
  if (nul == std::string::npos) {
    r3m::fuzz::succeeds_or_refuses<r3m::ConfigError>([&] {
      const std::string json = r3m::config_to_json(r3m::config_from_json(input));
      if (r3m::config_to_json(r3m::config_from_json(json)) != json)
        r3m::fuzz::bug("config does not survive a JSON round trip", json);
    });
    return 0;
  }
  r3m::StylizeConfig config;
  const std::string before = r3m::config_to_json(config);
  const bool set = r3m::fuzz::succeeds_or_refuses<r3m::ConfigError>(
      [&] { r3m::set_config_field(config, input.substr(0, nul), input.substr(nul + 1)); });
  if (!set && r3m::config_to_json(config) != before) r3m::fuzz::bug("a refused field changed the config");
  if (set) {
    r3m::fuzz::succeeds_or_refuses<r3m::fuzz::Never>([&] {
      const std::string json = r3m::config_to_json(config);
      if (r3m::config_to_json(r3m::config_from_json(json)) != json)
        r3m::fuzz::bug("a set config does not survive a JSON round trip", json);
    });
  }
  return 0;
}
