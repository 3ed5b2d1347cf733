#include "perturbations/factors.h"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

namespace mjbench::perturbations {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

std::string JoinNames(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

const std::vector<std::string>& FactorNames() {
  static const std::vector<std::string> names = {"All",         "MO_Color",        "RO_Color",   "MO_Texture",
                                                 "RO_Texture",  "MO_Size",         "RO_Size",    "Light_Color",
                                                 "Table_Color", "Table_Texture",   "Distractor", "Background_Texture",
                                                 "Camera_Pose", "Object_Friction", "Object_Mass"};
  return names;
}

std::vector<std::string> ParseFactors(const std::vector<std::string>& items) {
  const auto& valid = FactorNames();
  std::vector<bool> chosen(valid.size(), false);
  for (const std::string& item : items) {
    std::stringstream list(item);
    std::string name;
    while (std::getline(list, name, ',')) {
      if (name.empty()) continue;
      size_t i = 0;
      while (i < valid.size() && Lower(valid[i]) != Lower(name)) ++i;
      if (i == valid.size()) {
        throw std::invalid_argument("unknown perturbation '" + name + "'; COLOSSEUM factors: " + JoinNames(valid));
      }
      chosen[i] = true;
    }
  }
  if (chosen[0]) return {"All"};
  std::vector<std::string> out;
  for (size_t i = 0; i < valid.size(); ++i) {
    if (chosen[i]) out.push_back(valid[i]);
  }
  return out;
}

std::string SettingName(const std::vector<std::string>& factors) {
  if (factors.size() == 1 && factors[0] == "All") return "all_perturbations";
  std::string name;
  for (const std::string& p : factors) {
    if (!name.empty()) name += '+';
    name += Lower(p);
  }
  return name;
}

}  // namespace mjbench::perturbations
