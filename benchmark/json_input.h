// JSON from outside (protocol files, records lines) parsed strictly: nlohmann's parser keeps the
// last of two equal keys in one object without a word, so `{"episodes": 25, "episodes": 1}` would
// read as 1 and hide the first. Here a repeated key is an error naming it.
#pragma once

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mjbench::benchmark {

// Throws nlohmann::json::exception for malformed JSON (as json::parse) and std::invalid_argument
// "duplicate key 'K'" for a key given twice in one object.
inline nlohmann::json ParseJsonRejectingDuplicateKeys(const std::string& text) {
  using nlohmann::json;
  std::vector<std::set<std::string>> open_objects;
  std::string duplicate;
  bool found = false;
  json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        open_objects.emplace_back();
        break;
      case json::parse_event_t::object_end:
        if (!open_objects.empty()) open_objects.pop_back();
        break;
      case json::parse_event_t::key:
        if (!found && !open_objects.empty() && !open_objects.back().insert(parsed.get<std::string>()).second) {
          found = true;
          duplicate = parsed.get<std::string>();
        }
        break;
      default:
        break;
    }
    return true;
  };
  json j = json::parse(text, check);
  if (found) {
    if (duplicate.size() > 40) duplicate = duplicate.substr(0, 37) + "...";
    throw std::invalid_argument("duplicate key '" + duplicate + "'");
  }
  return j;
}

}  // namespace mjbench::benchmark
