#pragma once
// "Did you mean" for unknown keys: the valid name with the smallest edit distance.

#include <string>
#include <vector>

namespace lvba {

size_t EditDistance(const std::string& a, const std::string& b);
// Empty when `valid` is empty.
std::string NearestName(const std::string& name, const std::vector<std::string>& valid);

}  // namespace lvba
