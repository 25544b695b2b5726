#pragma once
/// log.jsonl: a run's history as text (one JSON object per iteration, the
/// run's events between them), written by the outputs and kept in
/// checkpoints, and read back by resume and the tests.
#include <string>
#include <vector>

#include "r3m/stylize/history.h"

namespace r3m {

/// One JSON object per line, one line per iteration; each event as a line
/// {"event": field, "after_iteration": n, "value": ...} after iteration n.
std::string log_jsonl(const IterationHistory& history, const std::vector<RunEvent>& events = {});

/// What log_jsonl wrote, parsed: its iteration lines and its event lines.
struct ParsedLog {
  std::vector<IterationLog> iterations;
  std::vector<RunEvent> events;
};
ParsedLog parse_log_jsonl(const std::string& text);

}  // namespace r3m
