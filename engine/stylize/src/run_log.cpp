#include "r3m/stylize/run_log.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace r3m {

namespace {

std::string event_line(const RunEvent& e) {
  nlohmann::json value = e.value;
  if (e.field != "guidance") value = nlohmann::json::parse(e.value, nullptr, /*allow_exceptions=*/false);
  return nlohmann::json{{"event", e.field}, {"after_iteration", e.after_iteration}, {"value", value}}.dump() + "\n";
}

}  // namespace

std::string log_jsonl(const IterationHistory& history, const std::vector<RunEvent>& events) {
  std::string out;
  auto event = events.begin();
  auto events_until = [&](int64_t iteration) {
    for (; event != events.end() && event->after_iteration <= iteration; ++event) out += event_line(*event);
  };
  events_until(0);
  for (const IterationLog& log : history) {
    nlohmann::json j = {{"iteration", log.iteration}, {"loss", log.loss},         {"lambda", log.lambda},
                        {"lr", log.learning_rate},    {"vertices", log.vertices}, {"faces", log.faces},
                        {"skipped", log.skipped},     {"seconds", log.seconds}};
    for (const auto& [name, value] : log.terms) j[name] = value;
    if (std::isfinite(log.score)) j["mes"] = log.score;
    if (!log.notice.empty()) j["notice"] = log.notice;
    if (log.remesh.pass) {
      j["remesh"] = {{"splits", log.remesh.splits}, {"collapses", log.remesh.collapses}, {"flips", log.remesh.flips}};
    }
    out += j.dump() + "\n";
    events_until(log.iteration);
  }
  for (; event != events.end(); ++event) out += event_line(*event);
  return out;
}

namespace {

// A count read strictly: JSON's own conversion wraps -3 into 2^64 - 3.
std::size_t count_of(const nlohmann::json& j, const std::string& key) {
  const nlohmann::json& value = j.at(key);
  if (!value.is_number_unsigned()) throw std::invalid_argument("'" + key + "' must be a count, got " + value.dump());
  return value.get<std::size_t>();
}

IterationLog iteration_of(const nlohmann::json& j) {
  static const std::set<std::string> fixed = {"iteration", "loss",    "lambda", "lr",     "vertices", "faces",
                                              "skipped",   "seconds", "mes",    "notice", "remesh"};
  IterationLog log;
  log.iteration = j.at("iteration");
  log.loss = j.at("loss");
  log.lambda = j.at("lambda");
  log.learning_rate = j.at("lr");
  log.vertices = count_of(j, "vertices");
  log.faces = count_of(j, "faces");
  log.skipped = j.at("skipped");
  log.seconds = j.at("seconds").get<std::map<std::string, double>>();
  if (j.contains("mes")) log.score = j.at("mes");
  if (j.contains("notice")) log.notice = j.at("notice");
  if (j.contains("remesh")) {
    const auto& r = j.at("remesh");
    log.remesh = {true, count_of(r, "splits"), count_of(r, "collapses"), count_of(r, "flips")};
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!fixed.count(it.key())) log.terms[it.key()] = it.value();
  }
  return log;
}

RunEvent event_of(const nlohmann::json& j) {
  RunEvent e{j.at("after_iteration").get<int64_t>(), j.at("event").get<std::string>(), ""};
  const auto& value = j.at("value");
  e.value = e.field == "guidance" && value.is_string() ? value.get<std::string>() : value.dump();
  return e;
}

}  // namespace

ParsedLog parse_log_jsonl(const std::string& text) {
  ParsedLog out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("event")) {
      out.events.push_back(event_of(j));
    } else {
      out.iterations.push_back(iteration_of(j));
    }
  }
  return out;
}

}  // namespace r3m
