// COLOSSEUM's perturbation factors by name: the names, their parsing and validation, and the
// setting names that the records and tables use.
//
// COLOSSEUM (Pumacay et al., RSS 2024) perturbs RLBench tasks along 14 factors, numbered in its
// code's order; "All" (its all_mixed setting) turns on every factor a task's config has at once.
// Its indices 0 (no perturbation) and 13 and 15 (RLBench's own variations) are settings, not factors.
#pragma once

#include <string>
#include <vector>

namespace mjbench::perturbations {

// In COLOSSEUM's index order, "All" first.
const std::vector<std::string>& FactorNames();
// Canonicalises names (case-insensitive, comma lists allowed), removes duplicates and orders them
// as FactorNames(); "All" absorbs the others. Throws std::invalid_argument naming an unknown
// factor and listing the valid ones.
std::vector<std::string> ParseFactors(const std::vector<std::string>& names);
// The setting name of a factor list: "" for none, "all_perturbations" for All, else the
// lower-case factor names joined by '+' (as COLOSSEUM's settings are named in Table IV).
std::string SettingName(const std::vector<std::string>& factors);
// "a, b, c": factor lists in messages.
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace mjbench::perturbations
