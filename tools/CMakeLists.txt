# tools/: the qloss command. Fully static by default (QLOSS_STATIC): one file to copy anywhere.
add_subdirectory(train)
add_subdirectory(render)
add_subdirectory(prep)
add_subdirectory(embedding)
add_subdirectory(experiment)
add_subdirectory(report)
if(QLOSS_BUILD_MPI)
  add_subdirectory(mpi)  # qloss-mpi, dynamically linked (tools/mpi/CMakeLists.txt)
endif()

# qloss_tools: the commands alone, each a thin layer over the libraries of the sub-folders.
add_library(qloss_tools STATIC
  cli.cpp
  commands.cpp
  memory.cpp
  bench.cpp
  bench_step.cpp
  render_cmd.cpp
  prep.cpp
  train.cpp
  eval_cmd.cpp
  experiment_cmd.cpp
  embed_cmd.cpp
  interpolate_cmd.cpp
  export_cmd.cpp
  report_cmd.cpp
)
target_link_libraries(qloss_tools PUBLIC qloss_train qloss_render qloss_prep qloss_embedding qloss_experiment qloss_report)

add_executable(qloss main.cpp)
target_link_libraries(qloss PRIVATE qloss_tools)
if(QLOSS_STATIC)
  target_link_options(qloss PRIVATE -static)
  # libgomp.a makes ld warn about dlopen in a static binary (its offloading plugins, never loaded:
  # qloss has no `omp target`); link_quiet.sh drops that one message and passes the rest.
  # Quoted: the checkout's path may hold a space.
  set_property(TARGET qloss PROPERTY RULE_LAUNCH_LINK "sh \"${CMAKE_CURRENT_SOURCE_DIR}/link_quiet.sh\"")
endif()
set_target_properties(qloss PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
