// safetensors.h: reading and writing checkpoint files in the safetensors format.
//
// Format (https://github.com/huggingface/safetensors, "Format" section of the README):
//   bytes [0, 8)        N, the header length, an unsigned 64-bit little-endian integer
//   bytes [8, 8 + N)    the header, UTF-8 JSON, padded at the end with spaces (0x20)
//   bytes [8 + N, end)  the data buffer: every tensor's elements, row-major, little-endian
// The header is an object: "__metadata__" maps strings to strings, and every other key names a
// tensor {"dtype": "F32", "shape": [2, 3], "data_offsets": [begin, end]}, with offsets in bytes
// from the start of the data buffer. The tensors cover the buffer exactly: no gaps, no overlaps.
//
// qloss adds an integrity check that other readers ignore: the metadata "qloss.checksum" holds
// the CRC-32 (IEEE 802.3, lowercase hex) of a canonical form of the rest of the header followed
// by the data buffer, and "qloss.checksum_kind" = "crc32" marks it. A file with either key must
// have both and a matching checksum, so any single flipped bit of a file written here is refused
// (two markers: one flip cannot erase both). Files without them (Python, numpy) load as usual.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace qloss {

// A tensor to write: dtype "F32" (data points to float) or "I64" (to int64_t), numel elements.
struct ArrayView {
  std::string name;
  std::string dtype;
  std::vector<int64_t> shape;  // [] for a scalar; a dim of 0 for an empty tensor
  const void* data;
};

// A tensor read back: f32 holds the elements when dtype is "F32", i64 when it is "I64".
struct Array {
  std::string dtype;
  std::vector<int64_t> shape;
  std::vector<float> f32;
  std::vector<int64_t> i64;
  int64_t numel() const;  // product of shape; 1 for a scalar
};

struct SafetensorsFile {
  std::map<std::string, Array> arrays;
  std::map<std::string, std::string> metadata;  // without the qloss.checksum* keys
};

// Writes the arrays in the given order, atomically: to path + ".tmp", flushed and fsynced, then
// renamed over path, then the folder is fsynced (core/io/atomic_file.h). Metadata keys starting "qloss.checksum" are
// reserved.
void save_safetensors(const std::string& path, const std::vector<ArrayView>& arrays,
                      const std::map<std::string, std::string>& metadata);

SafetensorsFile load_safetensors(const std::string& path);

// The whole file's bytes in, every check of the format applied; `what` names it in errors.
SafetensorsFile parse_safetensors(std::string_view bytes, const std::string& what);

}  // namespace qloss
