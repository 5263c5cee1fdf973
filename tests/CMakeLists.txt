# One GoogleTest binary; every tests/*_test.cpp is part of it and each test suite is a
# CTest case (tests/add_suites.cmake says why). Tests that run the rastergi binary get its
# path in RASTERGI_BIN.
find_package(GTest REQUIRED)
file(GLOB RG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(APPEND RG_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_scenes.cpp)
add_executable(rastergi_tests ${RG_TEST_SOURCES} test_main.cpp)
target_compile_options(rastergi_tests PRIVATE ${RG_WARNINGS})
target_link_libraries(rastergi_tests PRIVATE rg_cli GTest::gtest GTest::gmock)
target_compile_definitions(rastergi_tests PRIVATE
  RASTERGI_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RASTERGI_BIN="$<TARGET_FILE:rastergi>")
add_dependencies(rastergi_tests rastergi)
if(RASTERGI_SANITIZE)
  target_sources(rastergi_tests PRIVATE sanitizer_options.cpp)
endif()
# The slowest tests (about 40 s to 4 min each under ASan on 2 cores) run in a case of
# their own per suite ("Suite.slow") with the label "slow", so that the sanitizer run can
# leave them out with `ctest -LE slow`.
set(RG_SLOW_TESTS Bvh.HundredThousandTriangleSoupMatchesBruteForce
    Knn.NeighbourSetsEqualBruteForceOverAMillionPhotons
    Render.CornellCausticsTermsMatchReference DirectLight.ReportsDeviceTimesOnCornellScenes
    Render.SelectiveAaLowersTheErrorOnEdgePixels Render.PeelAndListsAgree
    FinalGather.PeelAndListsAgreeOnCornellScenes Render.IndirectConvergesWithDirectionsAndResolution
    Render.CornellBoxTermsMatchReference Render.CornersWhereFloorMeetsWallsMatchReference
    Render.IrradianceCacheGathersAFewRecordsAndLosesNoAccuracy
    Render.BlockContactEdgesMatchReference Render.CornellBoxDirectMatchesReferenceAndFallsWithS
    Photons.FurnaceIrradianceWithinTwoPercentEverywhere HardScene.* Scenes/HardScene.*
    Bench.TraceIsValidAndCsvHasARowPerStage Bench.SweepErrorsMatchCompare
    Bench.SweepTasksGiveTheInProcessRows Scenes/ExternalScene.*
    CyclesPeer.RendersTheCornellScenesAsTheStoredReferencesWithinNoise
    CyclesPeer.TintedSpecularsAndAWideImageAsOurPathTracer)
list(JOIN RG_SLOW_TESTS ":" RG_SLOW_FILTER)
# Lavapipe and PoCL each use every core; tests that run both in parallel only thrash, so
# every case runs serially. A case is a whole suite: the longest (Render.slow) took 100 s
# on a 2-core machine.
set(RG_SUITES_FILE ${CMAKE_CURRENT_BINARY_DIR}/rastergi_suites.cmake)
add_custom_command(TARGET rastergi_tests POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DTEST_EXE=$<TARGET_FILE:rastergi_tests> -DOUT=${RG_SUITES_FILE}
          "-DSLOW=${RG_SLOW_FILTER}" -DTIMEOUT=1800 -P ${CMAKE_CURRENT_SOURCE_DIR}/add_suites.cmake
  BYPRODUCTS ${RG_SUITES_FILE} VERBATIM)
# Before the first build there is no list: ctest then says so in a failing case.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/rastergi_suites_include.cmake
  "if(EXISTS [=[${RG_SUITES_FILE}]=])\n  include([=[${RG_SUITES_FILE}]=])\nelse()\n"
  "  add_test(rastergi_tests_NOT_BUILT [=[${CMAKE_COMMAND}]=] -E false)\nendif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
  ${CMAKE_CURRENT_BINARY_DIR}/rastergi_suites_include.cmake)

# The layering rule (tests/check_layers.cmake) over the real tree, and over a two-layer
# fixture with one include across the rule, which it must refuse.
add_test(NAME Layers.IncludeOnlyWhatTheyLink
  COMMAND ${CMAKE_COMMAND} -DLAYERS=${CMAKE_BINARY_DIR}/layers.txt -DROOT=${CMAKE_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME Layers.CheckRefusesAnIncludeOfALayerNotLinked
  COMMAND ${CMAKE_COMMAND} -DLAYERS=${CMAKE_CURRENT_SOURCE_DIR}/layers_fixture/layers.txt
          -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers_fixture -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(Layers.CheckRefusesAnIncludeOfALayerNotLinked PROPERTIES
  PASS_REGULAR_EXPRESSION "lower/low.h \\(low\\): #include \"upper/up.h\" is in upper, which low does not link")

# The Dask driver (bench/distributed/dask_driver.py reference) against the single run, where
# Debian's python3-distributed is installed (.ci/packages lists it). Slow under ASan.
find_program(RG_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(RG_DEBIAN_PYTHON)
  execute_process(COMMAND ${RG_DEBIAN_PYTHON} -c "import distributed"
                  RESULT_VARIABLE RG_NO_DASK OUTPUT_QUIET ERROR_QUIET)
endif()
if(RG_DEBIAN_PYTHON AND RG_NO_DASK EQUAL 0)
  add_test(NAME Distributed.DaskReferenceMergesToTheSingleRunsBytes
    COMMAND ${RG_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/distributed/dask_reference_test.py
            $<TARGET_FILE:rastergi> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/dask_reference)
  set_tests_properties(Distributed.DaskReferenceMergesToTheSingleRunsBytes PROPERTIES
    LABELS "dask;slow" RUN_SERIAL TRUE TIMEOUT 600)
else()
  message(STATUS "python3-distributed not found: the Dask reference test is not built")
endif()
add_test(NAME Distributed.SlurmScriptsParse
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/distributed/slurm_reference_test.py
          ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_reference)
