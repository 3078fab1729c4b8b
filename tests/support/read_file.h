#pragma once
// A test's view of the files a run wrote.

#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>
#include <string>

namespace lvba::testing {

inline std::string ReadText(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

inline nlohmann::json ReadJson(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

}  // namespace lvba::testing
