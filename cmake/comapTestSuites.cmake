# comap_add_suite_tests(<program> <sources>...): one ctest test "<program>:<suite>" per doctest suite
# (a line TEST_SUITE("name") in the sources), not per test case, and a last one running whatever no
# suite holds, so that no test case goes unrun. Per suite, not per case: each start of a sanitized
# test binary costs half a second, 664 of them five minutes of CPU; per suite, not one test for
# the program: ctest runs the suites on both cores.
function(comap_add_suite_tests program)
  set(suites "")
  foreach(source IN LISTS ARGN)
    file(STRINGS "${source}" suite_lines REGEX "^TEST_SUITE\\(\"[^\"]+\"\\)")
    foreach(line IN LISTS suite_lines)
      string(REGEX REPLACE "^TEST_SUITE\\(\"([^\"]+)\"\\).*" "\\1" suite "${line}")
      list(APPEND suites "${suite}")
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES suites)
  foreach(suite IN LISTS suites)
    add_test(NAME "${program}:${suite}" COMMAND ${program} "--test-suite=${suite}" --no-intro --no-version)
  endforeach()
  list(JOIN suites "," all_suites)
  add_test(NAME "${program}:outside any suite" COMMAND ${program} "--test-suite-exclude=${all_suites}" --no-intro)
endfunction()
