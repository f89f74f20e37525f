#!/bin/sh
# link_quiet.sh COMMAND...: runs the static link of `qloss` (CMake's RULE_LAUNCH_LINK, see
# tools/CMakeLists.txt) and drops one linker warning from its output, passing on everything else
# and the exit code. The warning: libgomp.a's gomp_target_init calls dlopen, for which ld warns
# "Using 'dlopen' in statically linked applications requires at runtime the shared libraries from
# the glibc version used for linking". That code loads OpenMP offloading plugins on the first
# `#pragma omp target`; qloss has none, so it never runs.
err=$(mktemp) || exit 1
"$@" 2>"$err"
rc=$?
grep -v -e "warning: Using 'dlopen' in statically linked applications" \
  -e "libgomp\.a(target\.o): in function .gomp_target_init" "$err" >&2
rm -f "$err"
exit $rc
