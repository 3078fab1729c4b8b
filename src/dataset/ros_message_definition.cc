#include "dataset/ros_message_definition.h"

#include <cstring>
#include <sstream>

#include "util/error.h"
#include "util/text_lines.h"

namespace lvba {
namespace {

// Size in bytes of a fixed-size primitive; 0 for string, -1 for a non-primitive.
int PrimitiveSize(const std::string& type) {
  static const std::map<std::string, int> sizes = {
      {"bool", 1},    {"int8", 1},   {"uint8", 1},   {"byte", 1},    {"char", 1},    {"int16", 2},
      {"uint16", 2},  {"int32", 4},  {"uint32", 4},  {"int64", 8},   {"uint64", 8},  {"float32", 4},
      {"float64", 8}, {"time", 8},   {"duration", 8}, {"string", 0}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? -1 : it->second;
}

std::string PackageOf(const std::string& type) {
  const size_t slash = type.find('/');
  return slash == std::string::npos ? "" : type.substr(0, slash);
}

const char* kHeaderDefinition = "uint32 seq\ntime stamp\nstring frame_id\n";

void Need(const std::string& type, size_t size, size_t offset, size_t bytes) {
  if (offset + bytes > size) {
    throw FormatError(type + ": message ends after " + std::to_string(size) + " bytes, inside a field (needs " +
                      std::to_string(offset + bytes) + ")");
  }
}

template <typename T>
T Read(const std::string& type, const uint8_t* data, size_t size, size_t* offset) {
  Need(type, size, *offset, sizeof(T));
  T value;
  std::memcpy(&value, data + *offset, sizeof(T));
  *offset += sizeof(T);
  return value;
}

RosValue Number(double number) {
  RosValue v;
  v.number = number;
  return v;
}

template <typename T>
RosValue Integer(T value) {
  RosValue v = Number(static_cast<double>(value));
  v.integer = static_cast<uint64_t>(value);
  v.is_integer = true;
  return v;
}

}  // namespace

const RosValue& RosValue::Field(const std::string& name, const std::string& type) const {
  for (const auto& [field_name, value] : fields) {
    if (field_name == name) return value;
  }
  throw FormatError(type + ": the message has no field '" + name + "'");
}

bool RosValue::HasField(const std::string& name) const {
  for (const auto& field : fields) {
    if (field.first == name) return true;
  }
  return false;
}

RosMessageDefinition::RosMessageDefinition(const std::string& type, const std::string& definition_text) : type_(type) {
  std::istringstream in(definition_text);
  std::string line, current = type;
  std::map<std::string, std::vector<std::pair<int, std::string>>> lines;  // type -> (line number, text)
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string trimmed = Trim(line.substr(0, line.find('#')));
    if (trimmed.empty()) continue;
    if (trimmed.find_first_not_of('=') == std::string::npos) continue;  // section separator
    if (trimmed.rfind("MSG:", 0) == 0) {
      current = Trim(trimmed.substr(4));
      lines[current];
      continue;
    }
    lines[current].push_back({number, trimmed});
  }
  if (!lines.count("std_msgs/Header")) {
    std::istringstream header(kHeaderDefinition);
    int n = 0;
    while (std::getline(header, line)) lines["std_msgs/Header"].push_back({++n, line});
  }
  for (const auto& [message_type, message_lines] : lines) {
    Layout& layout = layouts_[message_type];
    for (const auto& [line_number, text] : message_lines) {
      const std::string where = type + " definition, line " + std::to_string(line_number);
      const std::vector<std::string> tokens = SplitFields(text);
      if (text.find('=') != std::string::npos) continue;  // a constant
      if (tokens.size() != 2) throw FormatError(where + ": expected 'type name', found '" + text + "'");
      Field field;
      field.name = tokens[1];
      std::string base = tokens[0];
      const size_t bracket = base.find('[');
      if (bracket != std::string::npos) {
        if (base.back() != ']') throw FormatError(where + ": malformed array type '" + base + "'");
        const std::string length = base.substr(bracket + 1, base.size() - bracket - 2);
        field.is_array = true;
        if (!length.empty()) {
          long long n = 0;
          if (!ParseInt64(length, &n) || n < 0) throw FormatError(where + ": bad array length '" + length + "'");
          field.fixed_length = static_cast<int>(n);
        }
        base = base.substr(0, bracket);
      }
      if (PrimitiveSize(base) < 0) {
        if (base == "Header") {
          base = "std_msgs/Header";
        } else if (base.find('/') == std::string::npos) {
          base = PackageOf(message_type) + "/" + base;
        }
      }
      field.type = base;
      layout.push_back(field);
    }
  }
  for (const auto& [message_type, layout] : layouts_) {
    for (const Field& field : layout) {
      if (PrimitiveSize(field.type) < 0 && !layouts_.count(field.type)) {
        throw FormatError(type + " definition: field '" + field.name + "' of " + message_type + " has type " +
                          field.type + ", which the definition does not include");
      }
    }
  }
}

std::vector<std::string> RosMessageDefinition::FieldNames() const {
  std::vector<std::string> names;
  for (const Field& field : layouts_.at(type_)) names.push_back(field.name);
  return names;
}

RosValue RosMessageDefinition::Decode(const uint8_t* data, size_t size) const {
  size_t offset = 0;
  RosValue value = DecodeMessage(type_, data, size, &offset);
  if (offset != size) {
    throw FormatError(type_ + ": " + std::to_string(size - offset) + " bytes left over after the message (" +
                      std::to_string(size) + " bytes); the definition does not match the data");
  }
  return value;
}

RosValue RosMessageDefinition::DecodeMessage(const std::string& type, const uint8_t* data, size_t size,
                                             size_t* offset) const {
  RosValue message;
  message.kind = RosValue::Kind::kMessage;
  for (const Field& field : layouts_.at(type)) {
    if (!field.is_array) {
      message.fields.emplace_back(field.name, DecodeField(field, data, size, offset));
      continue;
    }
    RosValue array;
    array.kind = RosValue::Kind::kArray;
    const uint32_t count =
        field.fixed_length >= 0 ? static_cast<uint32_t>(field.fixed_length) : Read<uint32_t>(type_, data, size, offset);
    const int element_size = PrimitiveSize(field.type);
    if (element_size > 0) Need(type_, size, *offset, size_t(count) * element_size);  // before reserving
    array.elements.reserve(element_size > 0 ? count : std::min<uint32_t>(count, 1u << 16));
    Field element = field;
    element.is_array = false;
    for (uint32_t i = 0; i < count; ++i) array.elements.push_back(DecodeField(element, data, size, offset));
    message.fields.emplace_back(field.name, std::move(array));
  }
  return message;
}

RosValue RosMessageDefinition::DecodeField(const Field& field, const uint8_t* data, size_t size, size_t* offset) const {
  const std::string& t = field.type;
  if (t == "bool" || t == "uint8" || t == "byte" || t == "char") return Integer(Read<uint8_t>(type_, data, size, offset));
  if (t == "int8") return Integer(Read<int8_t>(type_, data, size, offset));
  if (t == "int16") return Integer(Read<int16_t>(type_, data, size, offset));
  if (t == "uint16") return Integer(Read<uint16_t>(type_, data, size, offset));
  if (t == "int32") return Integer(Read<int32_t>(type_, data, size, offset));
  if (t == "uint32") return Integer(Read<uint32_t>(type_, data, size, offset));
  if (t == "int64") return Integer(Read<int64_t>(type_, data, size, offset));
  if (t == "uint64") return Integer(Read<uint64_t>(type_, data, size, offset));
  if (t == "float32") return Number(Read<float>(type_, data, size, offset));
  if (t == "float64") return Number(Read<double>(type_, data, size, offset));
  if (t == "time" || t == "duration") {
    const int64_t sec = t == "time" ? int64_t(Read<uint32_t>(type_, data, size, offset)) : Read<int32_t>(type_, data, size, offset);
    const int64_t nsec = t == "time" ? int64_t(Read<uint32_t>(type_, data, size, offset)) : Read<int32_t>(type_, data, size, offset);
    RosValue v = Number(double(sec) + double(nsec) * 1e-9);
    v.integer = static_cast<uint64_t>(sec * 1000000000LL + nsec);  // nanoseconds, exact
    v.is_integer = true;
    return v;
  }
  if (t == "string") {
    const uint32_t length = Read<uint32_t>(type_, data, size, offset);
    Need(type_, size, *offset, length);
    RosValue v;
    v.kind = RosValue::Kind::kString;
    v.text.assign(reinterpret_cast<const char*>(data + *offset), length);
    *offset += length;
    return v;
  }
  return DecodeMessage(t, data, size, offset);
}

}  // namespace lvba
