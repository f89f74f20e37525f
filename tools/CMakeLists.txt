# tools/: the qloss command. Fully static by default (QLOSS_STATIC): one file to copy anywhere.
add_executable(qloss main.cpp)
target_link_libraries(qloss PRIVATE qloss_nn)
if(QLOSS_STATIC)
  target_link_options(qloss PRIVATE -static)
endif()
set_target_properties(qloss PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
