#include "util/output_folder.h"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "util/atomic_file.h"

namespace lvba {

namespace fs = std::filesystem;

namespace {

constexpr const char* kMarkerFormat = "lvba-output";

// Absolute, symlinks of the existing part resolved, so that "D/.", "D/../D" and a link to D are D.
fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec) p = fs::absolute(path).lexically_normal();
  if (!p.empty() && p.filename().empty()) p = p.parent_path();  // "a/b/" -> "a/b"
  return p;
}

// True when `inner` is `outer` or lies below it.
bool IsWithin(const fs::path& inner, const fs::path& outer) {
  auto o = outer.begin();
  auto i = inner.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

// "thesis.txt", "a, b and 3 more": what the user would lose.
std::string FirstEntries(const fs::path& dir) {
  std::vector<std::string> names;
  size_t total = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (names.size() < 3) names.push_back(entry.path().filename().string());
    ++total;
  }
  std::string text;
  for (size_t k = 0; k < names.size(); ++k) text += (k ? ", " : "") + names[k];
  if (total > names.size()) text += " and " + std::to_string(total - names.size()) + " more";
  return text;
}

}  // namespace

std::string OutputMarkerCommand(const std::string& dir) {
  std::ifstream file(dir + "/" + kOutputMarkerFile);
  if (!file) return "";
  const nlohmann::json marker = nlohmann::json::parse(file, nullptr, false);
  if (!marker.is_object() || marker.value("format", "") != kMarkerFormat) return "";
  return marker.value("command", "");
}

void WriteOutputMarker(const std::string& dir, const std::string& command) {
  AtomicFile file(dir + "/" + kOutputMarkerFile, false);
  file.stream() << nlohmann::json{{"format", kMarkerFormat}, {"version", 1}, {"command", command}}.dump() << "\n";
  file.Commit();
}

void CheckOutputFolder(const std::string& out, const OutputFolderRules& rules) {
  if (out.empty()) throw OutputFolderError("--out: expected a folder, got an empty path");
  const fs::path target = Resolved(out);
  for (const std::string& input : rules.inputs) {
    if (input.empty()) continue;
    const fs::path read = Resolved(input);
    if (IsWithin(read, target)) {
      throw OutputFolderError(out + ": refusing to write the output here: it " +
                              (read == target ? std::string("is") : "contains") + " " + input +
                              ", which this command reads (choose another --out)");
    }
  }
  std::error_code ec;
  const fs::file_status status = fs::status(target, ec);
  if (!fs::exists(status)) return;
  if (!fs::is_directory(status)) {
    throw OutputFolderError(out + ": refusing to replace it: it is a file, not a folder (choose another --out)");
  }
  if (fs::is_empty(target, ec) || rules.overwrite) return;
  const std::string owner = OutputMarkerCommand(target.string());
  if (owner == rules.command) return;
  if (!owner.empty()) {
    throw OutputFolderError(out + ": refusing to replace it: it holds the output of `lvba " + owner + "`, not of `lvba " +
                            rules.command + "` (choose another --out, or add --overwrite)");
  }
  throw OutputFolderError(out + ": refusing to replace it: it is not an lvba output (it holds " + FirstEntries(target) +
                          "; choose another --out, or add --overwrite)");
}

}  // namespace lvba
