// ply_header.cpp: PLY header parsing and plausibility checks (see ply_header.h).
#include "geometry/ply_header.h"

#include <climits>

#include "geometry/text_cursor.h"

namespace qloss {
namespace {

struct TypeName {
  std::string_view name;
  PlyType type;
};

constexpr TypeName kTypeNames[] = {
    {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::Uint8},
    {"uint8", PlyType::Uint8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
    {"ushort", PlyType::Uint16}, {"uint16", PlyType::Uint16},   {"int", PlyType::Int32},
    {"int32", PlyType::Int32},   {"uint", PlyType::Uint32},     {"uint32", PlyType::Uint32},
    {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
    {"float64", PlyType::Float64}};

std::vector<std::string_view> words_of(std::string_view line) {
  std::vector<std::string_view> words;
  TextCursor split{line, ""};
  for (std::string_view w = split.token(); !w.empty(); w = split.token()) words.push_back(w);
  return words;
}

PlyType parse_type(std::string_view word, const TextCursor& in) {
  for (const TypeName& t : kTypeNames)
    if (t.name == word) return t.type;
  in.fail("expected a PLY type (char uchar short ushort int uint float double, or int8 ... float64), "
          "found ",
          quoted(word));
}

PlyFormat parse_format(const std::vector<std::string_view>& words, const TextCursor& in) {
  if (words.size() != 3) in.fail("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
  if (words[1] == "ascii") return PlyFormat::Ascii;
  if (words[1] == "binary_little_endian") return PlyFormat::BinaryLittleEndian;
  if (words[1] == "binary_big_endian") return PlyFormat::BinaryBigEndian;
  in.fail("expected the format ascii, binary_little_endian or binary_big_endian, found ", quoted(words[1]));
}

PlyProperty parse_property(const std::vector<std::string_view>& words, const TextCursor& in) {
  PlyProperty p;
  if (words.size() == 3) {
    p.type = parse_type(words[1], in);
    p.name = words[2];
    return p;
  }
  if (words.size() != 5 || words[1] != "list")
    in.fail("expected 'property <type> <name>' or 'property list <count type> <item type> <name>'");
  p.is_list = true;
  p.count_type = parse_type(words[2], in);
  p.type = parse_type(words[3], in);
  p.name = words[4];
  return p;
}

// Fewest bytes one element can occupy in the body.
uint64_t least_bytes(const PlyElement& e, PlyFormat format) {
  uint64_t bytes = 0;
  for (const PlyProperty& p : e.properties)
    bytes += format == PlyFormat::Ascii ? 2 : ply_type_size(p.is_list ? p.count_type : p.type);
  return bytes;
}

// Refuses a header whose elements cannot fit in the body, before anything is allocated for them.
void check_counts_fit(const PlyHeader& h, uint64_t body_bytes, const std::string& path) {
  uint64_t left = body_bytes + (h.format == PlyFormat::Ascii ? 1 : 0);  // last value needs no separator
  for (const PlyElement& e : h.elements) {
    const uint64_t each = least_bytes(e, h.format);
    if (each > 0 && uint64_t(e.count) > left / each)
      fail(path, ":", e.line, ": element '", e.name, "' declares ", e.count, " items of at least ", each,
           " bytes each, but only ", left, " bytes of the body are left for them");
    left -= uint64_t(e.count) * each;
  }
}

}  // namespace

int ply_type_size(PlyType type) {
  switch (type) {
    case PlyType::Int8: case PlyType::Uint8: return 1;
    case PlyType::Int16: case PlyType::Uint16: return 2;
    case PlyType::Int32: case PlyType::Uint32: case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 0;
}

int PlyElement::find(std::string_view property_name) const {
  for (size_t k = 0; k < properties.size(); ++k)
    if (properties[k].name == property_name) return int(k);
  return -1;
}

PlyHeader read_ply_header(std::string_view bytes, const std::string& path, uint64_t file_size) {
  TextCursor in{bytes, path};
  if (in.rest_of_line() != "ply") in.fail("expected 'ply' as the first line (not a PLY file?)");
  PlyHeader h;
  bool has_format = false;
  while (true) {
    if (in.remaining() == 0) in.fail("expected 'end_header' before the end of the file");
    const std::vector<std::string_view> words = words_of(in.rest_of_line());
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    if (keyword == "end_header") break;
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      h.format = parse_format(words, in);
      has_format = true;
    } else if (keyword == "element") {
      if (words.size() != 3) in.fail("expected 'element <name> <count>'");
      int64_t count = 0;
      if (!parse_int64(words[2], count) || count < 0 || count > INT_MAX)
        in.fail("expected an element count in [0, ", INT_MAX, "], found ", quoted(words[2]));
      h.elements.push_back({std::string(words[1]), count, {}, in.token_line});
    } else if (keyword == "property") {
      if (h.elements.empty()) in.fail("expected 'element' before the first 'property'");
      h.elements.back().properties.push_back(parse_property(words, in));
    } else {
      in.fail("expected a header line (format, element, property, comment, end_header), found ",
              quoted(keyword));
    }
  }
  if (!has_format) in.fail("expected a 'format' line in the header");
  h.body_offset = in.pos;
  h.body_line = in.line;
  check_counts_fit(h, (file_size > 0 ? file_size : bytes.size()) - h.body_offset, path);
  return h;
}

}  // namespace qloss
