# Run after each build of the test binary (cmake -P): lists its tests and writes a CTest
# file with one case per GoogleTest suite, and a second case for a suite's tests that
# match the slow patterns (labelled "slow"). One process per suite rather than per test:
# each process loads some 260 shared libraries (OpenImageIO's) and the OpenCL and Vulkan
# drivers, about 0.3 s before its first test, 80 s over the suite when each test had
# its own. A failure is reported by the suite's case; its output names the test.
#
# In: TEST_EXE, OUT (the CTest file to write), SLOW (gtest patterns joined by ':'),
# TIMEOUT (seconds a case may take).
execute_process(COMMAND "${TEST_EXE}" --gtest_list_tests OUTPUT_VARIABLE listing
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${TEST_EXE} --gtest_list_tests failed (${rc}): ${err}")
endif()

# gtest patterns ('*' and '?') as regular expressions.
string(REPLACE ":" ";" slow_patterns "${SLOW}")
set(slow_regexes "")
foreach(p IN LISTS slow_patterns)
  string(REGEX REPLACE "([][.+^$(){}|\\\\])" "\\\\\\1" r "${p}")
  string(REPLACE "*" ".*" r "${r}")
  string(REPLACE "?" "." r "${r}")
  list(APPEND slow_regexes "^${r}$")
endforeach()

# Suite lines end in '.', test lines are indented; either may carry "  # GetParam() = ...".
string(REPLACE "\n" ";" lines "${listing}")
set(suites "")
set(suite "")
foreach(line IN LISTS lines)
  string(REGEX REPLACE " *#.*$" "" line "${line}")
  if(line MATCHES "^([^ ].*)\\.$")
    set(suite "${CMAKE_MATCH_1}")
    list(APPEND suites "${suite}")
    set(fast_${suite} "")
    set(slow_${suite} "")
  elseif(line MATCHES "^  +([^ ]+)$" AND NOT suite STREQUAL "")
    set(name "${suite}.${CMAKE_MATCH_1}")
    set(is_slow FALSE)
    foreach(r IN LISTS slow_regexes)
      if(name MATCHES "${r}")
        set(is_slow TRUE)
      endif()
    endforeach()
    if(is_slow)
      string(APPEND slow_${suite} ":${name}")
    else()
      string(APPEND fast_${suite} ":${name}")
    endif()
  endif()
endforeach()

set(text "# Written by tests/add_suites.cmake from ${TEST_EXE} --gtest_list_tests\n")
foreach(suite IN LISTS suites)
  foreach(kind fast slow)
    set(filter "${${kind}_${suite}}")
    if(filter STREQUAL "")
      continue()
    endif()
    string(SUBSTRING "${filter}" 1 -1 filter)
    set(case "${suite}")
    set(labels "")
    if(kind STREQUAL "slow")
      set(case "${suite}.slow")
      set(labels "LABELS slow")
    endif()
    string(APPEND text "add_test([=[${case}]=] [=[${TEST_EXE}]=] [=[--gtest_filter=${filter}]=])\n"
           "set_tests_properties([=[${case}]=] PROPERTIES ENVIRONMENT RASTERGI_VALIDATION=1 "
           "RUN_SERIAL TRUE TIMEOUT ${TIMEOUT} ${labels})\n")
  endforeach()
endforeach()
file(WRITE "${OUT}" "${text}")
