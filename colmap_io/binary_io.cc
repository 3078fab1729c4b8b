#include "colmap_io/binary_io.h"
#include "util/readable_file.h"

#include <cerrno>
#include <fstream>
#include <iterator>

namespace lvba {

BinaryReader::BinaryReader(std::string path) : path_(std::move(path)) {
  RequireReadableFile(path_, "the file");
  std::ifstream file(path_, std::ios::binary);
  if (!file) throw IoError(path_ + ": cannot open for reading (" + std::strerror(errno) + ")");
  data_.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

std::string BinaryReader::ReadNulTerminated(const char* field) {
  const char* begin = data_.data() + offset_;
  const void* end = std::memchr(begin, '\0', remaining());
  if (end == nullptr) Fail(std::string("unterminated ") + field + " (no NUL before end of file)");
  std::string s(begin, static_cast<const char*>(end));
  offset_ += s.size() + 1;
  return s;
}

void BinaryReader::CheckCount(uint64_t count, size_t min_record_bytes, const char* what) const {
  if (min_record_bytes > 0 && count > remaining() / min_record_bytes) {
    Fail("claims " + std::to_string(count) + " " + what + " but only " +
         std::to_string(remaining()) + " bytes remain (truncated or corrupt file)");
  }
}

void BinaryReader::ExpectEnd() const {
  if (remaining() != 0) {
    Fail(std::to_string(remaining()) + " unexpected bytes after the last record");
  }
}

void BinaryReader::Fail(const std::string& message) const {
  throw FormatError(path_ + ": at byte " + std::to_string(offset_) + ": " + message);
}

void BinaryReader::Require(size_t bytes, const char* field) const {
  if (remaining() < bytes) {
    Fail(std::string("file ends while reading ") + field + " (truncated file)");
  }
}

}  // namespace lvba
