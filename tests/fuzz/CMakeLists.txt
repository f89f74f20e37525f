# tests/fuzz: every reader's fuzz entry (fuzz_entries.h). The normal build replays the committed
# seed corpus through them (ctest "fuzz corpus: <target>"); with -DQLOSS_FUZZ=ON (clang) it also
# builds one libFuzzer binary per format, fuzz_<target>. See README.md.
add_library(qloss_fuzz_entries STATIC fuzz_entries.cpp)
target_link_libraries(qloss_fuzz_entries PUBLIC qloss_tools)

add_executable(fuzz_replay replay_corpus.cpp)
target_link_libraries(fuzz_replay PRIVATE qloss_fuzz_entries)
add_executable(fuzz_seeds make_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE qloss_fuzz_entries)

foreach(target obj ply off stl safetensors sample config)
  add_test(NAME "fuzz corpus: ${target}" COMMAND fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${target})
  set_tests_properties("fuzz corpus: ${target}" PROPERTIES TIMEOUT 300)
  if(QLOSS_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE qloss_fuzz_entries)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

qloss_add_test(test_hostile_inputs LIBS qloss_fuzz_entries SOURCES test_hostile_inputs.cpp)
