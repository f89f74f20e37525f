// ply_header.h: the header of a PLY file (Turk, "The PLY polygon file format", 1994).
//
//   ply
//   format ascii 1.0 | binary_little_endian 1.0 | binary_big_endian 1.0
//   comment ... | obj_info ...                      (ignored)
//   element <name> <count>
//   property <type> <name>                          (a scalar)
//   property list <count type> <item type> <name>  (a list: a count, then that many items)
//   end_header
//
// Types: char uchar short ushort int uint float double, or int8 uint8 int16 uint16 int32
// uint32 float32 float64. read_ply_header also checks that the body can hold what the header
// declares (at least the fixed bytes of every element in binary, at least 2 bytes per value in
// ASCII), so no reader allocates for counts that the file cannot contain.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace qloss {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };
enum class PlyType { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

int ply_type_size(PlyType type);  // bytes of one binary value

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;        // the scalar type, or a list's item type
  bool is_list = false;
  PlyType count_type = PlyType::Uint8;    // a list's length type
};

struct PlyElement {
  std::string name;
  int64_t count = 0;
  std::vector<PlyProperty> properties;
  int64_t line = 0;  // header line that declares it, for messages

  // Index of the property called `name`, or -1.
  int find(std::string_view property_name) const;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;  // first byte after the "end_header" line
  int64_t body_line = 0;   // its line number, for ASCII bodies
};

// Parses and checks the header at the start of `bytes` (the whole file read from `path`, or only
// its beginning when file_size, the size of the whole file, is given).
PlyHeader read_ply_header(std::string_view bytes, const std::string& path, uint64_t file_size = 0);

}  // namespace qloss
