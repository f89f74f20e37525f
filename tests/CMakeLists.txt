# One doctest executable per folder of the tree; ctest runs every test case on its own.
find_package(doctest REQUIRED)
include(doctest)

add_library(qloss_test_main STATIC test_main.cpp)
target_link_libraries(qloss_test_main PUBLIC doctest::doctest)
target_compile_definitions(qloss_test_main PUBLIC
  QLOSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  QLOSS_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared")
# The suites' precompiled headers (QLOSS_PCH, top-level CMakeLists.txt) add doctest's. test_main.cpp
# includes doctest a second time with DOCTEST_CONFIG_IMPLEMENT, which doctest's header is made for:
# its implementation half is outside its include guard.
if(QLOSS_PCH)
  target_link_libraries(qloss_test_main PUBLIC qloss_core_base)
  target_precompile_headers(qloss_test_main PRIVATE ${QLOSS_PCH_HEADERS} <doctest/doctest.h>)
endif()

# qloss_add_test(NAME LIBS lib... SOURCES file...)
function(qloss_add_test name)
  cmake_parse_arguments(T "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE qloss_test_main ${T_LIBS})
  if(QLOSS_PCH)
    target_precompile_headers(${name} REUSE_FROM qloss_test_main)
  endif()
  doctest_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES SKIP_RETURN_CODE 77)  # test_util.h: skip()
endfunction()

add_subdirectory(core)
add_subdirectory(nn)
add_subdirectory(geometry)
add_subdirectory(losses)
add_subdirectory(tools)
add_subdirectory(fuzz)

# ctest splits a discovered test name at ';' (a CMake list), and the halves then match no doctest
# case and run nothing: every TEST_CASE name must be free of ';'.
add_test(NAME "tests: no TEST_CASE name holds a semicolon"
         COMMAND sh -c "! grep -rn --include=*.cpp 'TEST_CASE(\"[^\"]*;' '${CMAKE_CURRENT_SOURCE_DIR}'")

# The plain path a reader follows (docs/READING.md) keeps to its budget, and the page quotes its
# current count (docs/CONTRIBUTING.md, "Two tiers").
add_test(NAME "docs: the plain path keeps to its 3,500 lines and docs/READING.md quotes its count"
         COMMAND bash "${CMAKE_SOURCE_DIR}/tools/scripts/reading_path.sh" --check)
