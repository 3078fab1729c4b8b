#include "lidar/point_cloud_formats.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "util/error.h"
#include "util/text_lines.h"
#include "util/readable_file.h"

namespace lvba {
namespace {

struct Field {
  std::string name;
  char type = 'F';  // F float, I signed, U unsigned
  int size = 4;
  int count = 1;
  size_t offset = 0;  // in a point record (binary) or token index (ascii)
};

std::vector<char> ReadAll(const std::string& path) {
  RequireReadableFile(path, "the scan");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw IoError(path + ": cannot open for reading");
  return std::vector<char>((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

// Reads one header line starting at *pos (up to '\n'); false at end of data.
bool HeaderLine(const std::vector<char>& data, size_t* pos, std::string* line) {
  if (*pos >= data.size()) return false;
  const void* end = std::memchr(data.data() + *pos, '\n', data.size() - *pos);
  const size_t stop = end ? static_cast<const char*>(end) - data.data() : data.size();
  *line = Trim(std::string(data.data() + *pos, stop - *pos));
  *pos = stop + 1;
  return true;
}

double DecodeValue(const char* p, char type, int size, bool big_endian) {
  char bytes[8];
  std::memcpy(bytes, p, size);
  if (big_endian) std::reverse(bytes, bytes + size);
  switch (type) {
    case 'F':
      if (size == 4) { float v; std::memcpy(&v, bytes, 4); return v; }
      { double v; std::memcpy(&v, bytes, 8); return v; }
    case 'I':
      if (size == 1) return static_cast<int8_t>(bytes[0]);
      if (size == 2) { int16_t v; std::memcpy(&v, bytes, 2); return v; }
      if (size == 4) { int32_t v; std::memcpy(&v, bytes, 4); return v; }
      { int64_t v; std::memcpy(&v, bytes, 8); return static_cast<double>(v); }
    default:
      if (size == 1) return static_cast<uint8_t>(bytes[0]);
      if (size == 2) { uint16_t v; std::memcpy(&v, bytes, 2); return v; }
      if (size == 4) { uint32_t v; std::memcpy(&v, bytes, 4); return v; }
      { uint64_t v; std::memcpy(&v, bytes, 8); return static_cast<double>(v); }
  }
}

bool ValidSize(char type, int size) {
  return type == 'F' ? (size == 4 || size == 8) : (size == 1 || size == 2 || size == 4 || size == 8);
}

// Indices of x, y, z and intensity (-1 when absent) among the fields.
struct XyzIndex {
  int x = -1, y = -1, z = -1, intensity = -1;
};
XyzIndex FindXyz(const std::vector<Field>& fields, const std::string& path) {
  XyzIndex index;
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string& n = fields[i].name;
    int* slot = n == "x" ? &index.x : n == "y" ? &index.y : n == "z" ? &index.z
              : (n == "intensity" || n == "scalar_intensity" || n == "reflectivity") ? &index.intensity : nullptr;
    if (slot != nullptr && *slot < 0) *slot = static_cast<int>(i);
  }
  if (index.x < 0 || index.y < 0 || index.z < 0) throw FormatError(path + ": the cloud has no x, y and z fields");
  return index;
}

void AddPoint(double x, double y, double z, double intensity, ScanReadResult* out) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    ++out->num_non_finite_dropped;
    return;
  }
  out->points.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z),
                         std::isfinite(intensity) ? static_cast<float>(intensity) : 0.0f});
}

// An ASCII value; "nan" (as PCL and drivers write for no return) reads as NaN.
double AsciiValue(const std::string& token, const std::string& path, const std::string& what) {
  if (token == "nan" || token == "NaN" || token == "-nan" || token == "nan(ind)") return std::nan("");
  double v;
  if (!ParseDouble(token, &v)) throw FormatError(path + ": " + what + ": '" + token + "' is not a number");
  return v;
}

// LZF decompression (the format of PCD's binary_compressed); throws on malformed input.
std::vector<char> LzfDecompress(const char* in, size_t in_size, size_t out_size, const std::string& path) {
  std::vector<char> out(out_size);
  size_t ip = 0, op = 0;
  auto fail = [&] { throw FormatError(path + ": corrupt binary_compressed data"); };
  while (ip < in_size) {
    const unsigned ctrl = static_cast<unsigned char>(in[ip++]);
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const size_t n = ctrl + 1;
      if (ip + n > in_size || op + n > out_size) fail();
      std::memcpy(out.data() + op, in + ip, n);
      ip += n, op += n;
    } else {  // back reference
      size_t length = ctrl >> 5;
      if (length == 7) {
        if (ip >= in_size) fail();
        length += static_cast<unsigned char>(in[ip++]);
      }
      length += 2;
      if (ip >= in_size) fail();
      const size_t distance = ((ctrl & 0x1f) << 8) + static_cast<unsigned char>(in[ip++]) + 1;
      if (distance > op || op + length > out_size) fail();
      for (size_t k = 0; k < length; ++k, ++op) out[op] = out[op - distance];
    }
  }
  if (op != out_size) fail();
  return out;
}

}  // namespace

ScanReadResult ReadPcd(const std::string& path) {
  const std::vector<char> data = ReadAll(path);
  size_t pos = 0;
  std::string line, data_kind;
  std::vector<Field> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  unsigned long long width = 0, height = 1, points = 0;
  bool have_points = false;
  long line_number = 0;
  auto fail = [&](const std::string& m) -> void { throw FormatError(WhereInFile(path, line_number, m)); };
  while (data_kind.empty() && HeaderLine(data, &pos, &line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = SplitFields(line);
    const std::string& key = f[0];
    if (key == "FIELDS") {
      for (size_t i = 1; i < f.size(); ++i) fields.push_back({f[i]});
    } else if (key == "SIZE" || key == "COUNT") {
      std::vector<int>& dst = key == "SIZE" ? sizes : counts;
      for (size_t i = 1; i < f.size(); ++i) {
        unsigned long long v;
        if (!ParseUint64(f[i], &v) || v == 0 || v > 1 << 20) fail(key + " values must be positive integers");
        dst.push_back(static_cast<int>(v));
      }
    } else if (key == "TYPE") {
      for (size_t i = 1; i < f.size(); ++i) {
        if (f[i].size() != 1 || std::string("FIU").find(f[i][0]) == std::string::npos) fail("TYPE must be F, I or U");
        types.push_back(f[i][0]);
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      unsigned long long v;
      if (f.size() != 2 || !ParseUint64(f[1], &v)) fail(key + " needs one non-negative integer");
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = v;
      have_points = have_points || key == "POINTS";
    } else if (key == "DATA") {
      if (f.size() != 2) fail("DATA needs ascii, binary or binary_compressed");
      data_kind = f[1];
    } else if (key != "VERSION" && key != "VIEWPOINT") {
      fail("unknown header line '" + key + "'");
    }
  }
  if (data_kind.empty()) throw FormatError(path + ": not a PCD file (no DATA line)");
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() ||
      (!counts.empty() && counts.size() != fields.size())) {
    throw FormatError(path + ": FIELDS, SIZE, TYPE and COUNT must list the same number of entries");
  }
  if (!have_points) points = width * height;
  if (points != width * height) throw FormatError(path + ": POINTS differs from WIDTH x HEIGHT");
  size_t step = 0, tokens = 0;
  for (size_t i = 0; i < fields.size(); ++i) {
    fields[i].size = sizes[i];
    fields[i].type = types[i];
    fields[i].count = counts.empty() ? 1 : counts[i];
    if (!ValidSize(types[i], sizes[i])) throw FormatError(path + ": field " + fields[i].name + " has an invalid SIZE for its TYPE");
    fields[i].offset = step;
    step += size_t(fields[i].size) * fields[i].count;
    tokens += fields[i].count;
  }
  const XyzIndex xyz = FindXyz(fields, path);
  ScanReadResult out;
  if (data_kind == "ascii") {
    std::istringstream body(std::string(data.data() + std::min(pos, data.size()), data.data() + data.size()));
    std::vector<size_t> token_of(fields.size());
    for (size_t i = 0, t = 0; i < fields.size(); t += fields[i].count, ++i) token_of[i] = t;
    for (unsigned long long p = 0; p < points; ++p) {
      if (!std::getline(body, line)) throw FormatError(path + ": has fewer points than POINTS = " + std::to_string(points));
      const std::vector<std::string> f = SplitFields(line);
      if (f.size() != tokens) throw FormatError(path + ": point " + std::to_string(p) + " has " + std::to_string(f.size()) + " values, expected " + std::to_string(tokens));
      auto value = [&](int field) {
        return field < 0 ? 0.0 : AsciiValue(f[token_of[field]], path, "point " + std::to_string(p));
      };
      AddPoint(value(xyz.x), value(xyz.y), value(xyz.z), value(xyz.intensity), &out);
    }
    return out;
  }
  if (data_kind != "binary" && data_kind != "binary_compressed") {
    throw FormatError(path + ": unsupported DATA '" + data_kind + "' (expected ascii, binary or binary_compressed)");
  }
  if (step != 0 && points > (data.size() + step) / step + (1u << 30)) throw FormatError(path + ": POINTS is implausibly large");
  std::vector<char> records;
  const char* base = nullptr;
  if (data_kind == "binary") {
    if (data.size() < pos || data.size() - pos < points * step) {
      throw FormatError(path + ": binary data is shorter than POINTS x point size (truncated file)");
    }
    base = data.data() + pos;
  } else {
    if (data.size() < pos + 8) throw FormatError(path + ": truncated binary_compressed header");
    uint32_t compressed, uncompressed;
    std::memcpy(&compressed, data.data() + pos, 4);
    std::memcpy(&uncompressed, data.data() + pos + 4, 4);
    if (uncompressed != points * step || compressed > data.size() - pos - 8) {
      throw FormatError(path + ": binary_compressed sizes disagree with the header");
    }
    // Decompressed data is field-major (all x, then all y, ...): re-interleave into records.
    const std::vector<char> planar = LzfDecompress(data.data() + pos + 8, compressed, uncompressed, path);
    records.resize(uncompressed);
    size_t plane = 0;
    for (const Field& field : fields) {
      const size_t bytes = size_t(field.size) * field.count;
      for (unsigned long long p = 0; p < points; ++p) {
        std::memcpy(records.data() + p * step + field.offset, planar.data() + plane + p * bytes, bytes);
      }
      plane += points * bytes;
    }
    base = records.data();
  }
  auto value = [&](const char* record, int field) {
    return field < 0 ? 0.0 : DecodeValue(record + fields[field].offset, fields[field].type, fields[field].size, false);
  };
  out.points.reserve(points);
  for (unsigned long long p = 0; p < points; ++p) {
    const char* record = base + p * step;
    AddPoint(value(record, xyz.x), value(record, xyz.y), value(record, xyz.z), value(record, xyz.intensity), &out);
  }
  return out;
}

ScanReadResult ReadPly(const std::string& path) {
  const std::vector<char> data = ReadAll(path);
  size_t pos = 0;
  std::string line, format;
  long line_number = 0;
  auto fail = [&](const std::string& m) -> void { throw FormatError(WhereInFile(path, line_number, m)); };
  if (!HeaderLine(data, &pos, &line) || line != "ply") throw FormatError(path + ": not a PLY file (no 'ply' magic)");
  ++line_number;
  std::vector<Field> fields;
  unsigned long long vertices = 0;
  bool in_vertex = false, seen_vertex = false, other_element_first = false, ended = false;
  // Bytes the binary body must hold: every element up to the first with list properties (whose
  // size depends on its data).
  unsigned long long element_count = 0, fixed_bytes = 0, element_step = 0;
  bool sized = true;
  auto close_element = [&] {
    if (sized && element_step > 0 && element_count > (1ull << 40) / element_step) sized = false;
    if (sized) fixed_bytes += element_count * element_step;
    element_count = element_step = 0;
  };
  while (HeaderLine(data, &pos, &line)) {
    ++line_number;
    const std::vector<std::string> f = SplitFields(line);
    if (f.empty() || f[0] == "comment" || f[0] == "obj_info") continue;
    if (f[0] == "end_header") {
      close_element();
      ended = true;
      break;
    }
    if (f[0] == "format") {
      if (f.size() != 3) fail("expected 'format <kind> 1.0'");
      format = f[1];
    } else if (f[0] == "element") {
      if (f.size() != 3) fail("expected 'element <name> <count>'");
      close_element();
      if (!ParseUint64(f[2], &element_count)) fail("element count must be a non-negative integer");
      in_vertex = f[1] == "vertex";
      if (in_vertex) {
        if (!ParseUint64(f[2], &vertices)) fail("vertex count must be a non-negative integer");
        seen_vertex = true;
      } else if (!seen_vertex) {
        other_element_first = true;
      }
    } else if (f[0] == "property") {
      if (f.size() >= 2 && f[1] == "list") {
        if (in_vertex) fail("vertex properties must be scalars ('property <type> <name>')");
        sized = false;
        continue;
      }
      if (f.size() != 3) fail("expected 'property <type> <name>'");
      static const std::vector<std::pair<std::string, std::pair<char, int>>> kTypes = {
          {"char", {'I', 1}}, {"int8", {'I', 1}}, {"uchar", {'U', 1}}, {"uint8", {'U', 1}},
          {"short", {'I', 2}}, {"int16", {'I', 2}}, {"ushort", {'U', 2}}, {"uint16", {'U', 2}},
          {"int", {'I', 4}}, {"int32", {'I', 4}}, {"uint", {'U', 4}}, {"uint32", {'U', 4}},
          {"float", {'F', 4}}, {"float32", {'F', 4}}, {"double", {'F', 8}}, {"float64", {'F', 8}}};
      Field field;
      field.name = f[2];
      bool known = false;
      for (const auto& [name, ts] : kTypes) {
        if (name == f[1]) field.type = ts.first, field.size = ts.second, known = true;
      }
      if (!known) fail("unknown property type '" + f[1] + "'");
      element_step += field.size;
      if (in_vertex) fields.push_back(field);
    } else {
      fail("unknown header line '" + f[0] + "'");
    }
  }
  if (!ended) throw FormatError(path + ": no end_header");
  if (!seen_vertex) throw FormatError(path + ": no vertex element");
  if (other_element_first) throw FormatError(path + ": elements before 'vertex' are not supported");
  size_t step = 0;
  for (Field& field : fields) field.offset = step, step += field.size;
  const XyzIndex xyz = FindXyz(fields, path);
  ScanReadResult out;
  if (format == "ascii") {
    std::istringstream body(std::string(data.data() + std::min(pos, data.size()), data.data() + data.size()));
    for (unsigned long long p = 0; p < vertices; ++p) {
      if (!std::getline(body, line)) throw FormatError(path + ": has fewer vertices than declared (" + std::to_string(vertices) + ")");
      const std::vector<std::string> f = SplitFields(line);
      if (f.size() < fields.size()) throw FormatError(path + ": vertex " + std::to_string(p) + " has too few values");
      auto value = [&](int i) { return i < 0 ? 0.0 : AsciiValue(f[i], path, "vertex " + std::to_string(p)); };
      AddPoint(value(xyz.x), value(xyz.y), value(xyz.z), value(xyz.intensity), &out);
    }
    return out;
  }
  const bool big_endian = format == "binary_big_endian";
  if (!big_endian && format != "binary_little_endian") throw FormatError(path + ": unsupported PLY format '" + format + "'");
  if (data.size() < pos || (data.size() - pos) / std::max<size_t>(step, 1) < vertices ||
      (sized && data.size() - pos < fixed_bytes)) {
    throw FormatError(path + ": binary data is shorter than the header says (truncated file)");
  }
  out.points.reserve(vertices);
  for (unsigned long long p = 0; p < vertices; ++p) {
    const char* record = data.data() + pos + p * step;
    auto value = [&](int i) { return i < 0 ? 0.0 : DecodeValue(record + fields[i].offset, fields[i].type, fields[i].size, big_endian); };
    AddPoint(value(xyz.x), value(xyz.y), value(xyz.z), value(xyz.intensity), &out);
  }
  return out;
}

}  // namespace lvba
