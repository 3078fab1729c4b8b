#pragma once
// ROS1 messages decoded by the definition text a bag stores with every connection (its
// `message_definition` field: the type's .msg text, then each nested type after a "MSG: pkg/Type"
// line). This is how message types with no Debian package are read, livox_ros_driver/CustomMsg
// and livox_ros_driver2/CustomMsg above all, without their generated headers; the bag container
// itself is read by rosbag_storage.
//
// Serialisation (ROS1 wire format, little-endian): fields in definition order; a string is a
// uint32 length and its bytes; a variable-length array T[] a uint32 count and its elements; a
// fixed array T[N] just N elements; time and duration two 32-bit integers (sec, nsec); Header is
// std_msgs/Header (uint32 seq, time stamp, string frame_id). Constants ("type NAME=value") carry no
// data.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lvba {

// One decoded field: a number (all integer kinds keep their exact 64-bit value), a string, an
// array or a nested message.
struct RosValue {
  enum class Kind { kNumber, kString, kArray, kMessage };
  Kind kind = Kind::kNumber;
  double number = 0;      // kNumber; time/duration as seconds
  uint64_t integer = 0;   // kNumber of an integer type, exact (two's complement for signed)
  bool is_integer = false;
  std::string text;                                         // kString
  std::vector<RosValue> elements;                           // kArray
  std::vector<std::pair<std::string, RosValue>> fields;    // kMessage, in definition order

  // The field `name` of a message; throws FormatError naming `type` when it has none.
  const RosValue& Field(const std::string& name, const std::string& type) const;
  bool HasField(const std::string& name) const;
};

class RosMessageDefinition {
 public:
  // Parses the full definition text of `type` ("pkg/Name"). Throws FormatError naming the type
  // and the offending line (unknown field type, malformed line, missing nested definition).
  RosMessageDefinition(const std::string& type, const std::string& definition_text);

  // Decodes one serialised message; throws FormatError when the bytes end early or are left over.
  RosValue Decode(const uint8_t* data, size_t size) const;

  const std::string& type() const { return type_; }
  // Field names of the top-level message, in order (for error messages and checks).
  std::vector<std::string> FieldNames() const;

 private:
  struct Field {
    std::string type;  // a primitive name or a resolved "pkg/Name"
    std::string name;
    bool is_array = false;
    int fixed_length = -1;  // >= 0 for T[N]
  };
  using Layout = std::vector<Field>;

  RosValue DecodeMessage(const std::string& type, const uint8_t* data, size_t size, size_t* offset) const;
  RosValue DecodeField(const Field& field, const uint8_t* data, size_t size, size_t* offset) const;

  std::string type_;
  std::map<std::string, Layout> layouts_;  // by full type name
};

}  // namespace lvba
