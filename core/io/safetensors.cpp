// safetensors.cpp: the safetensors writer and its validating reader (format in safetensors.h).
//
// The reader follows the checks of the reference implementation (safetensors/src/tensor.rs,
// Metadata::validate): header inside the file and starting with '{', known dtypes, offsets that
// match the shape, and a data buffer covered exactly once by the sorted tensors. Every number in
// the header is checked against the bytes that really exist before anything is allocated.
#include "core/io/safetensors.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/crc32.h"
#include "core/io/json.h"

namespace qloss {

// Elements are copied between memory and file as raw bytes, and the file is little-endian.
static_assert(std::endian::native == std::endian::little, "qloss needs a little-endian host");

namespace {

constexpr const char* kChecksumKey = "qloss.checksum";
constexpr const char* kKindKey = "qloss.checksum_kind";
constexpr const char* kKind = "crc32";

// One header entry; begin and end are byte offsets into the data buffer.
struct Entry {
  std::string dtype;
  std::vector<int64_t> shape;
  int64_t begin = 0, end = 0;
};

int64_t dtype_size(const std::string& dtype) {
  if (dtype == "F32") return 4;
  if (dtype == "I64") return 8;
  return 0;
}

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

// Checks the dims and returns the size in bytes of a tensor of this shape and dtype.
int64_t tensor_bytes(const std::vector<int64_t>& shape, int64_t element_size) {
  int64_t bytes = element_size;
  for (int64_t d : shape) {
    QLOSS_CHECK(d >= 0, "negative dimension in shape ", shape_text(shape));
    QLOSS_CHECK(d == 0 || bytes <= INT64_MAX / d, "shape ", shape_text(shape),
                " has more elements than fit in 2^63 bytes");
    bytes *= d;
  }
  return bytes;
}

Json entry_json(const Entry& e) {
  Json shape = Json::array();
  for (int64_t d : e.shape) shape.push_back(Json::integer(d));
  Json offsets = Json::array();
  offsets.push_back(Json::integer(e.begin)).push_back(Json::integer(e.end));
  Json v = Json::object();
  v.set("dtype", Json::string(e.dtype)).set("shape", shape).set("data_offsets", offsets);
  return v;
}

// What the checksum covers, before the data bytes: [[key, value] per metadata entry except the
// checksum, then [name, entry] per tensor], both sorted, as compact JSON. It is rebuilt from the
// parsed header, so it depends on what the header says and not on how it is spaced or ordered.
std::string canonical_header(const std::map<std::string, Entry>& entries,
                             const std::map<std::string, std::string>& metadata) {
  Json c = Json::array();
  for (const auto& [k, v] : metadata) {
    if (k == kChecksumKey) continue;
    Json pair = Json::array();
    c.push_back(pair.push_back(Json::string(k)).push_back(Json::string(v)));
  }
  for (const auto& [name, e] : entries) {
    Json pair = Json::array();
    c.push_back(pair.push_back(Json::string(name)).push_back(entry_json(e)));
  }
  return to_json(c);
}

std::string hex8(uint32_t x) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", x);
  return buf;
}

// ---- reading ----

Entry read_entry(const std::string& name, const Json& v, size_t buffer_size,
                 const std::string& what) try {
  QLOSS_CHECK(v.is_object(), "expected an object {dtype, shape, data_offsets}, found ",
              json_type_name(v.type()));
  for (const auto& [k, unused] : v.as_object())
    QLOSS_CHECK(k == "dtype" || k == "shape" || k == "data_offsets", "unexpected key '", k,
                "' (a tensor has dtype, shape and data_offsets)");
  Entry e;
  e.dtype = v.at("dtype").as_string();
  const int64_t element_size = dtype_size(e.dtype);
  QLOSS_CHECK(element_size > 0, "unsupported dtype '", e.dtype, "' (qloss reads F32 and I64)");
  for (const Json& d : v.at("shape").as_array()) e.shape.push_back(d.as_int64());
  const int64_t bytes = tensor_bytes(e.shape, element_size);
  const auto& offsets = v.at("data_offsets").as_array();
  QLOSS_CHECK(offsets.size() == 2, "expected data_offsets [begin, end], found ", offsets.size(),
              " numbers");
  e.begin = offsets[0].as_int64();
  e.end = offsets[1].as_int64();
  const std::string span =
      "data_offsets [" + std::to_string(e.begin) + ", " + std::to_string(e.end) + "]";
  QLOSS_CHECK(0 <= e.begin && e.begin <= e.end, span, " do not satisfy 0 <= begin <= end");
  QLOSS_CHECK(uint64_t(e.end) <= buffer_size, span, " end past the data buffer of ", buffer_size,
              " bytes");
  QLOSS_CHECK(e.end - e.begin == bytes, span, " hold ", e.end - e.begin, " bytes but shape ",
              shape_text(e.shape), " of ", e.dtype, " needs ", bytes);
  return e;
} catch (const Error& err) {
  fail(what, ": tensor '", name, "': ", err.what());
}

std::map<std::string, std::string> read_metadata(const Json& v, const std::string& what) try {
  std::map<std::string, std::string> metadata;
  for (const auto& [k, value] : v.as_object()) {
    QLOSS_CHECK(value.is_string(), "the value of '", k, "' must be a string, found ",
                json_type_name(value.type()));
    metadata[k] = value.as_string();
  }
  return metadata;
} catch (const Error& err) {
  fail(what, ": __metadata__: ", err.what());
}

// The spec's rule: sorted by offsets, each tensor starts where the previous one ended, and the
// last one ends at the end of the buffer. Empty tensors sit anywhere on that chain.
void check_coverage(const std::map<std::string, Entry>& entries, size_t buffer_size,
                    const std::string& what) {
  std::vector<std::pair<const Entry*, const std::string*>> order;
  for (const auto& [name, e] : entries) order.emplace_back(&e, &name);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return std::pair(a.first->begin, a.first->end) < std::pair(b.first->begin, b.first->end);
  });
  int64_t covered = 0;
  const std::string* previous = nullptr;
  for (const auto& [e, name] : order) {
    QLOSS_CHECK(e->begin >= covered, what, ": tensor '", *name, "' starts at data byte ", e->begin,
                " inside tensor '", *previous, "' (which ends at ", covered,
                "): tensors must not overlap");
    QLOSS_CHECK(e->begin == covered, what, ": data bytes [", covered, ", ", e->begin,
                ") belong to no tensor: the data buffer must have no gaps");
    covered = e->end;
    previous = name;
  }
  QLOSS_CHECK(uint64_t(covered) == buffer_size, what, ": data bytes [", covered, ", ", buffer_size,
              ") belong to no tensor: the data buffer must have no gaps");
}

// Verifies and removes the qloss.checksum keys, if the file has them.
void check_checksum(const std::map<std::string, Entry>& entries,
                    std::map<std::string, std::string>& metadata, std::string_view data,
                    const std::string& what) {
  const auto sum = metadata.find(kChecksumKey);
  const auto kind = metadata.find(kKindKey);
  if (sum == metadata.end() && kind == metadata.end()) return;
  QLOSS_CHECK(sum != metadata.end() && kind != metadata.end(), what,
              ": checksum missing: the metadata has only one of ", kChecksumKey, " and ", kKindKey,
              ", so the file is corrupt");
  QLOSS_CHECK(kind->second == kKind, what, ": unsupported ", kKindKey, " '", kind->second,
              "' (qloss knows ", kKind, ")");
  const std::string canonical = canonical_header(entries, metadata);
  const uint32_t crc =
      crc32_update(crc32_update(0, canonical.data(), canonical.size()), data.data(), data.size());
  QLOSS_CHECK(sum->second == hex8(crc), what,
              ": checksum mismatch: the file is corrupt (the header says ", sum->second,
              ", the contents give ", hex8(crc), ")");
  metadata.erase(sum);
  metadata.erase(kind);
}

}  // namespace

int64_t Array::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

SafetensorsFile parse_safetensors(std::string_view bytes, const std::string& what) {
  QLOSS_CHECK(bytes.size() >= 8, what,
              ": byte 0: expected the 8-byte header length, the file has only ", bytes.size(),
              " bytes");
  uint64_t n = 0;
  for (int k = 0; k < 8; ++k) n |= uint64_t(static_cast<unsigned char>(bytes[k])) << (8 * k);
  QLOSS_CHECK(n <= bytes.size() - 8, what, ": byte 0: the header length ", n,
              " runs past the end of the file (", bytes.size() - 8, " bytes follow)");
  const std::string_view header = bytes.substr(8, n);
  const size_t length = header.find_last_not_of(' ') + 1;  // without the padding; npos + 1 = 0
  QLOSS_CHECK(length > 0 && header[0] == '{', what,
              ": byte 8: expected the header to be a JSON object starting with '{'");
  QLOSS_CHECK(header[length - 1] == '}', what, ": byte ", 8 + length - 1,
              ": expected the header to end with '}' and only spaces after it");
  const Json h = parse_json(header.substr(0, length), what + " header", 8);
  const std::string_view data = bytes.substr(8 + n);

  SafetensorsFile file;
  std::map<std::string, Entry> entries;
  for (const auto& [key, value] : h.as_object()) {
    if (key == "__metadata__")
      file.metadata = read_metadata(value, what);
    else
      entries.emplace(key, read_entry(key, value, data.size(), what));
  }
  check_coverage(entries, data.size(), what);
  check_checksum(entries, file.metadata, data, what);

  for (const auto& [name, e] : entries) {
    Array& a = file.arrays[name];
    a.dtype = e.dtype;
    a.shape = e.shape;
    void* dst = nullptr;
    if (e.dtype == "F32") {
      a.f32.resize(size_t(a.numel()));
      dst = a.f32.data();
    } else {
      a.i64.resize(size_t(a.numel()));
      dst = a.i64.data();
    }
    if (e.end > e.begin) std::memcpy(dst, data.data() + e.begin, size_t(e.end - e.begin));
  }
  return file;
}

SafetensorsFile load_safetensors(const std::string& path) {
  // A pipe would block the open and a device may never end: only regular files are read.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  QLOSS_CHECK(!std::filesystem::is_directory(status), path, ": expected a file, found a directory");
  QLOSS_CHECK(!std::filesystem::exists(status) || std::filesystem::is_regular_file(status), path,
              ": expected a regular file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  QLOSS_CHECK(f, "cannot open '", path, "': ", std::strerror(errno));
  std::string bytes;
  char buf[1 << 16];
  size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.append(buf, got);
  const bool failed = std::ferror(f);
  const int err = errno;
  std::fclose(f);
  QLOSS_CHECK(!failed, "cannot read '", path, "': ", std::strerror(err));
  return parse_safetensors(bytes, path);
}

// ---- writing ----

void save_safetensors(const std::string& path, const std::vector<ArrayView>& arrays,
                      const std::map<std::string, std::string>& metadata) {
  Json meta = Json::object();
  for (const auto& [k, v] : metadata) {
    QLOSS_CHECK(k.rfind(kChecksumKey, 0) != 0, path, ": metadata key '", k, "' is reserved");
    meta.set(k, Json::string(v));
  }
  std::map<std::string, std::string> summed = metadata;
  summed[kKindKey] = kKind;
  meta.set(kKindKey, Json::string(kKind));

  std::map<std::string, Entry> entries;
  std::vector<const Entry*> order;  // entries in the order of `arrays`, as laid out in the file
  int64_t offset = 0;
  for (const ArrayView& a : arrays) {
    Entry e{a.dtype, a.shape, offset, offset};
    try {
      QLOSS_CHECK(a.name != "__metadata__", "the name is reserved");
      const int64_t element_size = dtype_size(a.dtype);
      QLOSS_CHECK(element_size > 0, "unsupported dtype '", a.dtype, "' (qloss writes F32, I64)");
      const int64_t bytes = tensor_bytes(a.shape, element_size);
      QLOSS_CHECK(bytes == 0 || a.data, "no data for ", bytes, " bytes");
      QLOSS_CHECK(bytes <= INT64_MAX - offset, "the file would exceed 2^63 bytes");
      e.end = offset + bytes;
    } catch (const Error& err) {
      fail(path, ": tensor '", a.name, "': ", err.what());
    }
    const auto [it, fresh] = entries.emplace(a.name, e);
    QLOSS_CHECK(fresh, path, ": tensor '", a.name, "' is given twice");
    order.push_back(&it->second);
    offset = e.end;
  }

  const std::string canonical = canonical_header(entries, summed);
  uint32_t crc = crc32_update(0, canonical.data(), canonical.size());
  for (size_t i = 0; i < arrays.size(); ++i)
    crc = crc32_update(crc, arrays[i].data, size_t(order[i]->end - order[i]->begin));
  meta.set(kChecksumKey, Json::string(hex8(crc)));

  Json header = Json::object();
  header.set("__metadata__", meta);
  for (size_t i = 0; i < arrays.size(); ++i) header.set(arrays[i].name, entry_json(*order[i]));
  std::string text = to_json(header);
  text.append((8 - text.size() % 8) % 8, ' ');  // the data buffer starts 8-byte aligned
  unsigned char length[8];
  for (int k = 0; k < 8; ++k)
    length[k] = static_cast<unsigned char>(uint64_t(text.size()) >> (8 * k));

  // A crash leaves the old file or the new one (core/io/atomic_file.h).
  AtomicFile f(path);
  f.write(length, 8);
  f.write(text.data(), text.size());
  for (size_t i = 0; i < arrays.size(); ++i) f.write(arrays[i].data, size_t(order[i]->end - order[i]->begin));
  f.commit();
}

}  // namespace qloss
