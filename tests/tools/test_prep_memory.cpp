// test_prep_memory.cpp: qloss prep refuses a mesh that cannot fit in the memory available before
// it reads it, naming the estimate and the available memory, instead of being killed (issue #30).
//
// The big mesh is a binary STL of 10 million triangles made in the test: an 84-byte header and a
// sparse file of 500 MB (all-zero triangles, no disk space, written at once), which prep never
// reads. Its estimate (tools/prep/prep_memory.h) is over 2 GB. The memory available is lowered for
// the child that runs qloss: under RLIMIT_AS of 1 GiB (setrlimit in the child, as `prlimit --as`),
// or by --max-memory, which the AddressSanitizer build can test too (ASan reserves terabytes of
// address space, so RLIMIT_AS breaks it: that case skips there, exit 77). A normal part under
// the same limit still prepares.
#include <doctest/doctest.h>

#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "geometry/parts/parts.h"
#include "geometry/write_obj.h"
#include "tests/tools/run_qloss.h"
#include "tools/memory.h"

namespace qloss::test {

namespace fs = std::filesystem;

static bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A binary STL of `triangles` all-zero triangles, as a sparse file.
static void sparse_stl(const std::string& path, uint32_t triangles) {
  {
    std::ofstream out(path, std::ios::binary);
    out << std::string(80, ' ');
    for (int b = 0; b < 4; ++b) out.put(char((triangles >> (8 * b)) & 0xff));
  }
  fs::resize_file(path, 84 + 50 * uint64_t(triangles));
}

// The folder of the two meshes, and the flags that prepare them quickly.
static std::string two_meshes(const std::string& dir) {
  sparse_stl(dir + "/big.stl", 10000000);
  MatrixX3d V;
  MatrixX3i F;
  make_part(default_part_recipes(1, 1)[0], V, F);
  write_obj(dir + "/part.obj", V, F);
  return " --vertices 300 --min-vertices 0 --metro-samples 100 --threads 1";
}

// The big mesh refused before it was read, the part prepared: exit 1 (a named file failed).
static void check_refused(const Ran& r, const std::string& dir, const std::string& out, const std::string& bound) {
  CHECK_MESSAGE(r.code == 1, r.output);
  CHECK_MESSAGE(contains(r.output, "failed: " + dir + "/big.stl: needs about "), r.output);
  CHECK_MESSAGE(contains(r.output, "(10000000 triangles, 30000000 stored vertices, a 500 MB file), more than the "),
                r.output);
  CHECK_MESSAGE(contains(r.output, bound), r.output);
  CHECK_MESSAGE(contains(r.output, "refused before reading it"), r.output);
  CHECK(fs::exists(out + "/samples/part_c0.safetensors"));
  CHECK(contains(bytes_of(out + "/manifest.tsv"), dir + "/big.stl\t-\tfailed:"));
}

TEST_CASE("memory: available_memory is the smallest of its bounds, and names each") {
  const AvailableMemory capped = available_memory(1000);
  CHECK(capped.bytes == 1000);
  CHECK_MESSAGE(contains(capped.detail, "--max-memory 1 kB"), capped.detail);
  const AvailableMemory free = available_memory();
  CHECK(free.bytes > 1000);
  CHECK_MESSAGE(contains(free.detail, "MemAvailable "), free.detail);
#if !defined(__SANITIZE_ADDRESS__)  // ASan's own allocations would fail under the data limit
  const Ran limited = run_forked([] {
    const rlimit r{rlim_t(1) << 30, rlim_t(1) << 30};
    ::setrlimit(RLIMIT_DATA, &r);
    const AvailableMemory m = available_memory();
    std::printf("%s\n", m.detail.c_str());
    return m.bytes < (int64_t(1) << 30) && contains(m.detail, "RLIMIT_DATA 1.07 GB with ") ? 0 : 1;
  });
  CHECK_MESSAGE(limited.code == 0, limited.output);
#endif
}

TEST_CASE("memory: under RLIMIT_AS a mesh that cannot fit is refused before it is read, and a normal one prepares") {
#if defined(__SANITIZE_ADDRESS__)
  return skip("AddressSanitizer reserves terabytes of address space, which RLIMIT_AS forbids (the --max-memory case "
              "tests the refusal in this build)");
#endif
  const std::string dir = temp_dir("prep_rlimit"), flags = two_meshes(dir);
  const auto limit = [] {
    const rlimit r{rlim_t(1) << 30, rlim_t(1) << 30};
    ::setrlimit(RLIMIT_AS, &r);
  };
  const Ran both = run_qloss("prep " + dir + "/big.stl " + dir + "/part.obj --out " + dir + "/both" + flags, "", limit);
  check_refused(both, dir, dir + "/both", "RLIMIT_AS 1.07 GB with ");
  const Ran part = run_qloss("prep " + dir + "/part.obj --out " + dir + "/part" + flags, "", limit);
  CHECK_MESSAGE(part.code == 0, part.output);
  CHECK(bytes_of(dir + "/part/samples/part_c0.safetensors") == bytes_of(dir + "/both/samples/part_c0.safetensors"));
}

TEST_CASE("memory: --max-memory states the memory available: the big mesh is refused, a normal one prepares") {
  const std::string dir = temp_dir("prep_max_memory"), flags = two_meshes(dir);
  const Ran both = run_qloss("prep " + dir + "/big.stl " + dir + "/part.obj --out " + dir + "/both --max-memory 300M" + flags);
  check_refused(both, dir, dir + "/both", "--max-memory 300 MB");
  // Without a limit the estimate fits this machine only when it has over 2 GB available: not
  // checked. A folder input that is refused does not fail the run (it was not named).
  fs::create_directories(dir + "/folder");
  fs::rename(dir + "/big.stl", dir + "/folder/big.stl");
  fs::rename(dir + "/part.obj", dir + "/folder/part.obj");
  const Ran folder = run_qloss("prep " + dir + "/folder --out " + dir + "/folder_out --max-memory 0.3G" + flags);
  CHECK_MESSAGE(folder.code == 0, folder.output);
  CHECK_MESSAGE(contains(folder.output, "big.stl: needs about "), folder.output);
}

}  // namespace qloss::test
