# tools/: the qloss command. Fully static by default (QLOSS_STATIC): one file to copy anywhere.
add_library(qloss_tools STATIC
  cli.cpp
  memory.cpp
  bench.cpp
)
target_link_libraries(qloss_tools PUBLIC qloss_nn qloss_losses)

add_executable(qloss main.cpp)
target_link_libraries(qloss PRIVATE qloss_tools)
if(QLOSS_STATIC)
  target_link_options(qloss PRIVATE -static)
endif()
set_target_properties(qloss PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
