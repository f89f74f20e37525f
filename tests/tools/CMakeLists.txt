# The qloss command as a user runs it: exit codes, messages, the static binary.
add_test(NAME "qloss: --help exits 0" COMMAND qloss --help)
set_tests_properties("qloss: --help exits 0" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss")
add_test(NAME "qloss: --version prints the version" COMMAND qloss --version)
set_tests_properties("qloss: --version prints the version" PROPERTIES PASS_REGULAR_EXPRESSION "^qloss ${PROJECT_VERSION}")
foreach(args "--bogus" "frobnicate" "")
  add_test(NAME "qloss: '${args}' is a usage error (exit 2)"
           COMMAND sh -c "$<TARGET_FILE:qloss> ${args} 2>&1; test $? -eq 2")
  set_tests_properties("qloss: '${args}' is a usage error (exit 2)" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss")
endforeach()
if(QLOSS_STATIC)
  add_test(NAME "qloss: the binary is statically linked" COMMAND file -L $<TARGET_FILE:qloss>)
  set_tests_properties("qloss: the binary is statically linked" PROPERTIES PASS_REGULAR_EXPRESSION "statically linked")
endif()

qloss_add_test(test_train LIBS qloss_tools SOURCES test_train.cpp)
qloss_add_test(test_render LIBS qloss_tools SOURCES test_render.cpp)

# qloss prep: the pipeline in-process, then the command's usage errors and a failing named file.
qloss_add_test(test_prep LIBS qloss_tools SOURCES test_prep.cpp)
foreach(args "" "--out x" "a.obj --synthetic 3 --out x" "--synthetic 0 --out x" "a.obj --out x --vertices 2")
  set(prep_test "qloss prep: '${args}' is a usage error (exit 2)")
  add_test(NAME "${prep_test}" COMMAND sh -c "$<TARGET_FILE:qloss> prep ${args} 2>&1; test $? -eq 2")
  set_tests_properties("${prep_test}" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss prep")
endforeach()
set(prep_test "qloss prep: a missing named file fails (exit 1) and is named")
add_test(NAME "${prep_test}" COMMAND sh -c "$<TARGET_FILE:qloss> prep no-such-mesh.obj --out prep_missing 2>&1; test $? -eq 1")
set_tests_properties("${prep_test}" PROPERTIES PASS_REGULAR_EXPRESSION "failed: no-such-mesh.obj")
# qloss render: a usage error exits 2, a missing metrics.csv exits 1 naming the file.
add_test(NAME "qloss render: no mode is a usage error (exit 2)"
         COMMAND sh -c "$<TARGET_FILE:qloss> render --out x.png 2>&1; test $? -eq 2")
set_tests_properties("qloss render: no mode is a usage error (exit 2)" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss render")
add_test(NAME "qloss render: a missing metrics.csv fails (exit 1)"
         COMMAND sh -c "$<TARGET_FILE:qloss> render --curves no_such_metrics.csv --out x.png 2>&1; test $? -eq 1")
set_tests_properties("qloss render: a missing metrics.csv fails (exit 1)" PROPERTIES PASS_REGULAR_EXPRESSION "no_such_metrics.csv")
