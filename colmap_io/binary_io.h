#pragma once
// Little-endian binary reading and writing for COLMAP's .bin files. The reader holds the whole
// file and checks every read against its size, so a truncated or corrupt file gives a FormatError
// naming the file, the byte offset and the field, never a crash or a huge allocation.

#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "util/error.h"

namespace lvba {

class BinaryReader {
 public:
  // Reads the whole file; throws IoError when it cannot be opened.
  explicit BinaryReader(std::string path);

  template <typename T>
  T Read(const char* field) {
    static_assert(std::is_arithmetic<T>::value, "arithmetic types only");
    Require(sizeof(T), field);
    T value;
    std::memcpy(&value, data_.data() + offset_, sizeof(T));  // x86/ARM Linux are little-endian
    offset_ += sizeof(T);
    return value;
  }
  // A NUL-terminated string (COLMAP image names).
  std::string ReadNulTerminated(const char* field);
  // Checks that `count` records of at least `min_record_bytes` each can still follow, so a garbled
  // count is rejected before anything is allocated for it.
  void CheckCount(uint64_t count, size_t min_record_bytes, const char* what) const;
  // Throws unless every byte was consumed (trailing garbage means a wrong or corrupt file).
  void ExpectEnd() const;

  [[noreturn]] void Fail(const std::string& message) const;
  const std::string& path() const { return path_; }
  size_t remaining() const { return data_.size() - offset_; }

 private:
  void Require(size_t bytes, const char* field) const;

  std::string path_;
  std::vector<char> data_;
  size_t offset_ = 0;
};

template <typename T>
void WriteBinary(std::ostream& stream, T value) {
  static_assert(std::is_arithmetic<T>::value, "arithmetic types only");
  stream.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

}  // namespace lvba
