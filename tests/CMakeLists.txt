# One GoogleTest binary; every tests/*_test.cpp is part of it and each TEST is its own
# CTest case. Tests that run the rastergi binary get its path in RASTERGI_BIN.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB RG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(APPEND RG_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_scenes.cpp)
add_executable(rastergi_tests ${RG_TEST_SOURCES} test_main.cpp)
target_compile_options(rastergi_tests PRIVATE ${RG_WARNINGS})
target_link_libraries(rastergi_tests PRIVATE rastergi_core GTest::gtest GTest::gmock)
target_compile_definitions(rastergi_tests PRIVATE
  RASTERGI_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RASTERGI_BIN="$<TARGET_FILE:rastergi>")
add_dependencies(rastergi_tests rastergi)
# Lavapipe and PoCL each use every core; tests that run both in parallel only thrash.
gtest_discover_tests(rastergi_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "RASTERGI_VALIDATION=1" RUN_SERIAL TRUE TIMEOUT 600)
