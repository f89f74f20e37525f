// replay_corpus.cpp: runs every file of the seed corpus through its reader, without libFuzzer.
//
//   fuzz_replay CORPUS_DIR TARGET...   (TARGET: obj ply off stl safetensors sample config)
//
// Each file of CORPUS_DIR/TARGET/ goes through the same entry function as the fuzzer
// (fuzz_entries.h), so every input that once crashed or hung stays a regression test in the normal
// build. Exit 0 when all returned normally; a crash, an escaped exception or an abort fails.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <typeinfo>
#include <vector>

#include "tests/fuzz/fuzz_entries.h"

namespace fs = std::filesystem;

static int replay(const fs::path& dir, const qloss::fuzz::Target& target) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "%s: no seed files\n", dir.c_str());
    return 1;
  }
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), {}};
    try {
      target.entry(bytes);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s escaped the reader: %s\n", f.c_str(), typeid(e).name(), e.what());
      return 1;
    }
  }
  std::printf("%s: %zu files replayed\n", target.name, files.size());
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_replay CORPUS_DIR TARGET...\n");
    return 2;
  }
  int failed = 0;
  for (int i = 2; i < argc; ++i) {
    const auto& all = qloss::fuzz::targets();
    const auto t = std::find_if(all.begin(), all.end(), [&](const auto& t) { return std::strcmp(t.name, argv[i]) == 0; });
    if (t == all.end()) {
      std::fprintf(stderr, "fuzz_replay: unknown target '%s'\n", argv[i]);
      return 2;
    }
    failed += replay(fs::path(argv[1]) / t->name, *t);
  }
  return failed ? 1 : 0;
}
