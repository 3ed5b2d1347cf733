#include "policy/policy.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <stdexcept>

namespace mjbench::policy {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string BadValue(const std::string& key, const std::string& value, const char* expected) {
  return "policy option " + key + "='" + value + "': expected " + expected;
}

}  // namespace

std::string PolicyOptions::GetString(const std::string& key, const std::string& fallback) const {
  auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

double PolicyOptions::GetDouble(const std::string& key, double fallback) const {
  auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  const char* s = it->second.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (it->second.empty() || *end != '\0' || errno != 0)
    throw std::invalid_argument(BadValue(key, it->second, "a number"));
  return v;
}

long PolicyOptions::GetInt(const std::string& key, long fallback) const {
  auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  const char* s = it->second.c_str();
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (it->second.empty() || *end != '\0' || errno != 0)
    throw std::invalid_argument(BadValue(key, it->second, "an integer"));
  return v;
}

bool PolicyOptions::GetBool(const std::string& key, bool fallback) const {
  auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  const std::string v = Lower(it->second);
  if (v == "1" || v == "true" || v == "yes" || v == "on") return true;
  if (v == "0" || v == "false" || v == "no" || v == "off") return false;
  throw std::invalid_argument(BadValue(key, it->second, "1/0, true/false, yes/no or on/off"));
}

void PolicyOptions::CheckKnown(const std::string& policy, const std::vector<std::string>& known) const {
  for (const auto& [key, value] : values_) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw std::invalid_argument("policy '" + policy + "' has no option '" + key +
                                "'; its options: " + (list.empty() ? "none" : list));
  }
}

std::pair<std::string, std::string> ParsePolicyOption(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument("policy option '" + text + "': expected KEY=VALUE");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

PolicyOptions ParsePolicyOptions(const std::vector<std::string>& items) {
  std::map<std::string, std::string> values;
  for (const std::string& item : items) {
    auto [key, value] = ParsePolicyOption(item);
    if (!values.emplace(key, value).second) throw std::invalid_argument("policy option '" + key + "' given twice");
  }
  return PolicyOptions(std::move(values));
}

}  // namespace mjbench::policy
