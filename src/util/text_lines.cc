#include "util/text_lines.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "util/error.h"
#include "util/readable_file.h"

namespace lvba {

TextLineReader::TextLineReader(std::string path) : path_(std::move(path)) {
  RequireReadableFile(path_, "the file");
  stream_.open(path_);
  if (!stream_) throw IoError(path_ + ": cannot open for reading (" + std::strerror(errno) + ")");
}

bool TextLineReader::NextLine(std::string* line) {
  if (!std::getline(stream_, *line)) return false;
  ++line_number_;
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return true;
}

bool TextLineReader::NextDataLine(std::string* line) {
  while (NextLine(line)) {
    const std::string trimmed = Trim(*line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    *line = trimmed;
    return true;
  }
  return false;
}

void TextLineReader::Fail(const std::string& message) const {
  throw FormatError(WhereInFile(path_, line_number_, message));
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) fields.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return fields;
}

std::string Trim(const std::string& s) {
  const char* ws = " \t\r\n";
  const size_t begin = s.find_first_not_of(ws);
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(ws) - begin + 1);
}

bool ParseDouble(const std::string& field, double* value) {
  if (field.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool ParseInt64(const std::string& field, long long* value) {
  if (field.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(field.c_str(), &end, 10);
  if (end != field.c_str() + field.size() || errno == ERANGE) return false;
  *value = v;
  return true;
}

bool ParseUint64(const std::string& field, unsigned long long* value) {
  if (field.empty() || field[0] == '-') return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(field.c_str(), &end, 10);
  if (end != field.c_str() + field.size() || errno == ERANGE) return false;
  *value = v;
  return true;
}

}  // namespace lvba
