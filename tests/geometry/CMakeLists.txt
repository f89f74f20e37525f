# Two suites: simplification / refinement / part generator, and everything else in geometry/.
file(GLOB QLOSS_GEOMETRY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
file(GLOB QLOSS_SIMPLIFY_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/test_simplify*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_refine*.cpp)
if(QLOSS_SIMPLIFY_TESTS)
  list(REMOVE_ITEM QLOSS_GEOMETRY_TESTS ${QLOSS_SIMPLIFY_TESTS})
  qloss_add_test(test_simplify LIBS qloss_geometry SOURCES ${QLOSS_SIMPLIFY_TESTS})
endif()
# Sharp edges and their metrics (test_sharp_*.cpp), with the ABC annotations when ../shared has them.
file(GLOB QLOSS_SHARP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_sharp*.cpp)
list(REMOVE_ITEM QLOSS_GEOMETRY_TESTS ${QLOSS_SHARP_TESTS})
qloss_add_test(test_sharp LIBS qloss_geometry SOURCES ${QLOSS_SHARP_TESTS})
if(QLOSS_GEOMETRY_TESTS)
  qloss_add_test(test_geometry LIBS qloss_geometry qloss_parts SOURCES ${QLOSS_GEOMETRY_TESTS})
endif()
