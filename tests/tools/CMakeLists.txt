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
