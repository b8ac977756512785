// PLY (ascii, binary_little_endian, binary_big_endian): the "vertex" element's x, y, z, optional
// radius or diameter, and every other scalar property as an attribute. Other elements (faces,
// ...) before the vertices are skipped, those after them are never read. Binary bodies are decoded
// column by column in chunks of records, with the type and byte order dispatched once per chunk.
#include <bit>
#include <type_traits>
#include <cstring>

#include "base/InputError.h"
#include "scene/ColumnNames.h"
#include "scene/Fields.h"
#include "scene/FileReader.h"
#include "scene/FormatLoaders.h"
#include "scene/SceneBuilder.h"

namespace vicinity {

namespace {

enum class Encoding { Ascii, BinaryLittleEndian, BinaryBigEndian };
enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

struct Property {
  std::string name;
  Type type = Type::Float32;
  bool is_list = false;
  Type count_type = Type::UInt8;
  std::size_t offset = 0;  // within a record, for elements without lists
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  std::size_t stride = 0;  // record size in bytes, when there are no list properties
  bool has_lists = false;
  std::uint64_t header_line = 0;
};

struct Header {
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  std::uint64_t body_offset = 0;
};

std::size_t type_size(Type t) {
  switch (t) {
    case Type::Int8: case Type::UInt8: return 1;
    case Type::Int16: case Type::UInt16: return 2;
    case Type::Int32: case Type::UInt32: case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 0;
}

std::optional<Type> parse_type(std::string_view name) {
  static constexpr std::pair<std::string_view, Type> kNames[] = {
      {"char", Type::Int8},     {"int8", Type::Int8},     {"uchar", Type::UInt8},   {"uint8", Type::UInt8},
      {"short", Type::Int16},   {"int16", Type::Int16},   {"ushort", Type::UInt16}, {"uint16", Type::UInt16},
      {"int", Type::Int32},     {"int32", Type::Int32},   {"uint", Type::UInt32},   {"uint32", Type::UInt32},
      {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64}, {"float64", Type::Float64}};
  for (const auto& [n, t] : kNames)
    if (n == name) return t;
  return std::nullopt;
}

Header parse_header(LineReader& reader) {
  const std::string& path = reader.path();
  std::string_view line;
  if (!reader.next(line) || trim(line) != "ply") throw InputError(path + ": not a PLY file (the first line must be 'ply')");
  Header header;
  bool have_format = false;
  std::vector<std::string_view> tok;
  constexpr std::uint64_t kMaxHeaderLines = 100000;
  for (;;) {
    if (!reader.next(line)) throw InputError(InputLocation::at_line(path, reader.line_number()), "header has no 'end_header' line");
    const auto where = [&](std::string field = {}) { return InputLocation::at_line(path, reader.line_number(), std::move(field)); };
    if (reader.line_number() > kMaxHeaderLines) throw InputError(where(), "header longer than 100000 lines");
    split_fields(line, ' ', tok);
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") break;
    if (tok[0] == "format") {
      if (tok.size() != 3 || tok[2] != "1.0") throw InputError(where("format"), "expected 'format <encoding> 1.0'");
      if (tok[1] == "ascii") header.encoding = Encoding::Ascii;
      else if (tok[1] == "binary_little_endian") header.encoding = Encoding::BinaryLittleEndian;
      else if (tok[1] == "binary_big_endian") header.encoding = Encoding::BinaryBigEndian;
      else throw InputError(where("format"), "unknown encoding " + quoted_field(tok[1]));
      have_format = true;
    } else if (tok[0] == "element") {
      std::int64_t count = -1;
      if (tok.size() != 3 || !parse_integer(tok[2], count) || count < 0)
        throw InputError(where("element"), "expected 'element <name> <count>'");
      header.elements.push_back({std::string(tok[1]), static_cast<std::uint64_t>(count), {}, 0, false, reader.line_number()});
    } else if (tok[0] == "property") {
      if (header.elements.empty()) throw InputError(where("property"), "property before any element");
      Element& element = header.elements.back();
      Property p;
      if (tok.size() == 5 && tok[1] == "list") {
        const auto ct = parse_type(tok[2]), it = parse_type(tok[3]);
        if (!ct || !it) throw InputError(where("property"), "unknown type in " + quoted_field(line));
        p = {std::string(tok[4]), *it, true, *ct, 0};
        element.has_lists = true;
      } else if (tok.size() == 3) {
        const auto t = parse_type(tok[1]);
        if (!t) throw InputError(where("property"), "unknown type " + quoted_field(tok[1]));
        p = {std::string(tok[2]), *t, false, Type::UInt8, element.stride};
        element.stride += type_size(*t);
      } else {
        throw InputError(where("property"), "expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      element.properties.push_back(std::move(p));
    } else {
      throw InputError(where(), "unknown header line " + quoted_field(line));
    }
  }
  if (!have_format) throw InputError(path + ": PLY header has no 'format' line");
  header.body_offset = reader.offset_after_line();
  return header;
}

template <typename T>
T load_as(const unsigned char* p, bool swap) {
  if constexpr (sizeof(T) == 1) {
    return static_cast<T>(*p);
  } else {
    using Bits = std::conditional_t<sizeof(T) == 2, std::uint16_t, std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    Bits bits;
    std::memcpy(&bits, p, sizeof bits);
    if (swap) {
      if constexpr (sizeof(T) == 2) bits = __builtin_bswap16(bits);
      else if constexpr (sizeof(T) == 4) bits = __builtin_bswap32(bits);
      else bits = __builtin_bswap64(bits);
    }
    return std::bit_cast<T>(bits);
  }
}

// Calls f(T{}) with the C++ type for a PLY type.
template <typename F>
void with_ctype(Type t, F&& f) {
  switch (t) {
    case Type::Int8: f(std::int8_t{}); break;
    case Type::UInt8: f(std::uint8_t{}); break;
    case Type::Int16: f(std::int16_t{}); break;
    case Type::UInt16: f(std::uint16_t{}); break;
    case Type::Int32: f(std::int32_t{}); break;
    case Type::UInt32: f(std::uint32_t{}); break;
    case Type::Float32: f(float{}); break;
    case Type::Float64: f(double{}); break;
  }
}

// Decodes one property of n records into dst[i * dst_stride].
template <typename Out>
void decode_column(const unsigned char* records, std::size_t stride, const Property& p, bool swap, std::size_t n,
                   Out* dst, std::size_t dst_stride) {
  with_ctype(p.type, [&](auto tag) {
    using T = decltype(tag);
    const unsigned char* src = records + p.offset;
    if (swap) {
      for (std::size_t i = 0; i < n; ++i) dst[i * dst_stride] = static_cast<Out>(load_as<T>(src + i * stride, true));
    } else {
      for (std::size_t i = 0; i < n; ++i) dst[i * dst_stride] = static_cast<Out>(load_as<T>(src + i * stride, false));
    }
  });
}

std::uint64_t read_list_count(BinaryReader& in, Type count_type, bool swap, bool& ok) {
  unsigned char buf[8];
  ok = in.read(buf, type_size(count_type));
  std::uint64_t count = 0;
  if (ok) with_ctype(count_type, [&](auto tag) {
      using T = decltype(tag);
      const T v = load_as<T>(buf, swap);
      if constexpr (std::is_floating_point_v<T>) count = v >= 0 && v < 1e18 ? static_cast<std::uint64_t>(v) : 0;
      else if constexpr (std::is_signed_v<T>) count = v < 0 ? 0 : static_cast<std::uint64_t>(v);
      else count = v;
    });
  return count;
}

void skip_binary_element(BinaryReader& in, const Element& e, bool swap) {
  const auto truncated = [&] {
    return InputError(InputLocation::at_byte(in.path(), in.offset(), e.name),
                      "file ends inside the " + std::to_string(e.count) + " '" + e.name + "' elements declared at line " +
                          std::to_string(e.header_line));
  };
  if (!e.has_lists) {
    if (e.stride != 0 && e.count > (in.file_size() - in.offset()) / e.stride) throw truncated();
    in.skip(e.count * e.stride);
    return;
  }
  for (std::uint64_t i = 0; i < e.count; ++i) {
    for (const Property& p : e.properties) {
      bool ok = true;
      const std::uint64_t items = p.is_list ? read_list_count(in, p.count_type, swap, ok) : 1;
      if (!ok || !in.skip(items * type_size(p.type))) throw truncated();
    }
  }
}

struct VertexRoles {
  int position[3];
  RadiusColumn radius;
  std::vector<int> attributes;
};

VertexRoles assign_roles(const Element& vertex, const std::string& path, ColumnLayout& layout) {
  std::vector<std::string> names;
  for (const Property& p : vertex.properties) names.push_back(p.name);
  if (auto dup = duplicate_name(names))
    throw InputError(InputLocation::at_line(path, vertex.header_line, *dup), "vertex property declared twice");
  VertexRoles roles{{find_column(names, {"x"}), find_column(names, {"y"}), find_column(names, {"z"})},
                    find_radius_column(names), {}};
  for (int axis = 0; axis < 3; ++axis) {
    const int c = roles.position[axis];
    if (c < 0 || vertex.properties[static_cast<std::size_t>(c)].is_list)
      throw InputError(InputLocation::at_line(path, vertex.header_line, std::string(1, "xyz"[axis])),
                       "the vertex element has no scalar property '" + std::string(1, "xyz"[axis]) + "'");
  }
  if (roles.radius.index >= 0 && vertex.properties[static_cast<std::size_t>(roles.radius.index)].is_list)
    roles.radius = {};
  layout.has_radius = roles.radius.index >= 0;
  if (layout.has_radius) layout.radius_field = names[static_cast<std::size_t>(roles.radius.index)];
  for (int c = 0; c < static_cast<int>(names.size()); ++c) {
    if (c == roles.position[0] || c == roles.position[1] || c == roles.position[2] || c == roles.radius.index ||
        vertex.properties[static_cast<std::size_t>(c)].is_list)
      continue;
    roles.attributes.push_back(c);
    layout.attribute_names.push_back(names[static_cast<std::size_t>(c)]);
  }
  return roles;
}

void load_binary_vertices(BinaryReader& in, const Element& vertex, const VertexRoles& roles, bool swap,
                          SceneBuilder& builder) {
  const std::string& path = in.path();
  for (const Property& p : vertex.properties)
    if (p.is_list)
      throw InputError(InputLocation::at_line(path, vertex.header_line, p.name),
                       "list properties in the vertex element are not supported in binary PLY");
  const std::uint64_t available = in.file_size() - in.offset();
  if (vertex.stride == 0 || vertex.count > available / vertex.stride)
    throw InputError(InputLocation::at_byte(path, in.offset(), "vertex"),
                     "header declares " + std::to_string(vertex.count) + " vertices of " + std::to_string(vertex.stride) +
                         " bytes but only " + std::to_string(available) + " bytes follow (truncated file?)");

  constexpr std::size_t kChunk = 8192;
  const std::size_t n_attr = roles.attributes.size();
  std::vector<unsigned char> records(kChunk * vertex.stride);
  std::vector<double> pos(kChunk * 3), radius(kChunk, 0.0);
  std::vector<float> attributes(kChunk * n_attr);
  for (std::uint64_t done = 0; done < vertex.count;) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, vertex.count - done));
    const std::uint64_t chunk_offset = in.offset();
    if (!in.read(records.data(), n * vertex.stride))
      throw InputError(InputLocation::at_byte(path, chunk_offset, "vertex"), "file ends inside the vertex data");
    for (int axis = 0; axis < 3; ++axis)
      decode_column(records.data(), vertex.stride, vertex.properties[static_cast<std::size_t>(roles.position[axis])], swap,
                    n, pos.data() + axis, 3);
    if (roles.radius.index >= 0) {
      decode_column(records.data(), vertex.stride, vertex.properties[static_cast<std::size_t>(roles.radius.index)], swap, n,
                    radius.data(), 1);
      if (roles.radius.is_diameter)
        for (std::size_t i = 0; i < n; ++i) radius[i] *= 0.5;
    }
    for (std::size_t a = 0; a < n_attr; ++a)
      decode_column(records.data(), vertex.stride, vertex.properties[static_cast<std::size_t>(roles.attributes[a])], swap, n,
                    attributes.data() + a, n_attr);
    for (std::size_t i = 0; i < n; ++i)
      builder.add(pos.data() + 3 * i, radius[i], attributes.data() + i * n_attr,
                  RecordRef::byte(chunk_offset + i * vertex.stride));
    done += n;
  }
}

void load_ascii_vertices(LineReader& reader, const Element& vertex, const VertexRoles& roles, SceneBuilder& builder) {
  const std::string& path = reader.path();
  std::vector<std::string_view> tok;
  std::vector<double> values(vertex.properties.size());
  std::vector<float> attributes(roles.attributes.size());
  std::string_view line;
  for (std::uint64_t v = 0; v < vertex.count; ++v) {
    if (!reader.next(line))
      throw InputError(InputLocation::at_line(path, reader.line_number() + 1, "vertex"),
                       "file ends after " + std::to_string(v) + " of the " + std::to_string(vertex.count) +
                           " vertices the header declares");
    split_fields(line, ' ', tok);
    std::size_t t = 0;
    for (std::size_t p = 0; p < vertex.properties.size(); ++p) {
      const Property& prop = vertex.properties[p];
      const auto where = InputLocation::at_line(path, reader.line_number(), prop.name);
      if (t >= tok.size()) throw InputError(where, "missing value (line has " + std::to_string(tok.size()) + " fields)");
      if (prop.is_list) {
        std::int64_t items = 0;
        if (!parse_integer(tok[t], items) || items < 0) throw InputError(where, "bad list length " + quoted_field(tok[t]));
        if (static_cast<std::uint64_t>(items) > tok.size() - t - 1) throw InputError(where, "list longer than the line");
        t += 1 + static_cast<std::size_t>(items);
        continue;
      }
      if (!parse_number(tok[t], values[p])) throw InputError(where, "not a number: " + quoted_field(tok[t]));
      ++t;
    }
    if (t != tok.size())
      throw InputError(InputLocation::at_line(path, reader.line_number()),
                       "expected " + std::to_string(t) + " values, found " + std::to_string(tok.size()));
    const double pos[3] = {values[static_cast<std::size_t>(roles.position[0])], values[static_cast<std::size_t>(roles.position[1])],
                           values[static_cast<std::size_t>(roles.position[2])]};
    double r = roles.radius.index >= 0 ? values[static_cast<std::size_t>(roles.radius.index)] : 0.0;
    if (roles.radius.is_diameter) r *= 0.5;
    for (std::size_t a = 0; a < attributes.size(); ++a)
      attributes[a] = static_cast<float>(values[static_cast<std::size_t>(roles.attributes[a])]);
    builder.add(pos, r, attributes.data(), RecordRef::line(reader.line_number()));
  }
}

}  // namespace

Scene load_ply(const std::string& path, const LoadOptions& options) {
  LineReader reader(path, 0, 1u << 16);
  const Header header = parse_header(reader);
  std::size_t vertex_index = header.elements.size();
  for (std::size_t i = 0; i < header.elements.size(); ++i)
    if (header.elements[i].name == "vertex") { vertex_index = i; break; }
  if (vertex_index == header.elements.size()) throw InputError(path + ": PLY header has no 'vertex' element");
  const Element& vertex = header.elements[vertex_index];

  static constexpr const char* kEncodingNames[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  ColumnLayout layout;
  const VertexRoles roles = assign_roles(vertex, path, layout);
  SceneBuilder builder(path, std::string("ply ") + kEncodingNames[static_cast<int>(header.encoding)], options,
                       std::move(layout));
  // The shortest record an encoding allows bounds how many vertices the file can hold.
  const std::uint64_t min_record = header.encoding == Encoding::Ascii ? 2 * vertex.properties.size() : vertex.stride;
  builder.declare_count(vertex.count, reader.file_size() / std::max<std::uint64_t>(min_record, 1),
                        RecordRef::line(vertex.header_line));

  if (header.encoding == Encoding::Ascii) {
    for (std::size_t i = 0; i < vertex_index; ++i) {
      const Element& e = header.elements[i];
      if (reader.skip(e.count) != e.count)
        throw InputError(InputLocation::at_line(path, reader.line_number() + 1, e.name),
                         "file ends inside the '" + e.name + "' elements");
    }
    load_ascii_vertices(reader, vertex, roles, builder);
  } else {
    const bool swap = (header.encoding == Encoding::BinaryBigEndian) != (std::endian::native == std::endian::big);
    BinaryReader in(path, header.body_offset);
    for (std::size_t i = 0; i < vertex_index; ++i) skip_binary_element(in, header.elements[i], swap);
    load_binary_vertices(in, vertex, roles, swap, builder);
  }
  return std::move(builder).finish();
}

}  // namespace vicinity
