#pragma once
// Small helpers for the line-oriented text formats we read (COLMAP .txt, TUM, our folder format):
// they keep the file name and line number so parse errors can say exactly where they are.

#include <fstream>
#include <string>
#include <vector>

namespace lvba {

class TextLineReader {
 public:
  // Throws IoError when the file cannot be opened.
  explicit TextLineReader(std::string path);

  // Next line (trailing '\r' removed). Returns false at end of file.
  bool NextLine(std::string* line);
  // Next line that is neither empty (after trimming) nor a '#' comment.
  bool NextDataLine(std::string* line);

  const std::string& path() const { return path_; }
  long line_number() const { return line_number_; }

  // Throws FormatError "path:line: message".
  [[noreturn]] void Fail(const std::string& message) const;

 private:
  std::string path_;
  std::ifstream stream_;
  long line_number_ = 0;
};

// Splits on runs of spaces and tabs.
std::vector<std::string> SplitFields(const std::string& line);
std::string Trim(const std::string& s);

// Strict numeric parsing: the whole field must be a number (and finite for doubles).
bool ParseDouble(const std::string& field, double* value);
bool ParseInt64(const std::string& field, long long* value);
bool ParseUint64(const std::string& field, unsigned long long* value);

}  // namespace lvba
