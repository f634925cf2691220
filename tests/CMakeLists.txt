# One Catch2 (v2) binary with every test; ctest gets one entry per test case.
find_package(Catch2 2 REQUIRED)
# OpenCV (found in the top-level CMakeLists) only as a reference implementation:
# cv::projectPoints, the chessboard corner finder, PNG reading, reading videos back.
include(Catch)

file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(slambot_tests ${TEST_SOURCES})
target_link_libraries(slambot_tests PRIVATE sim slam_frontend viz box2d::box2d yaml-cpp Catch2::Catch2
  nlohmann_json::nlohmann_json ${OpenCV_LIBS} PkgConfig::LIBZIP)
target_include_directories(slambot_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(slambot_tests PRIVATE
  SLAMBOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SLAMBOT_BINARY="$<TARGET_FILE:slambot>")
add_dependencies(slambot_tests slambot)
# The default run leaves out [slow] tests; `tools/test --all` runs them too.
catch_discover_tests(slambot_tests TEST_SPEC "~[slow]" WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# Every file that run, mc (2 runs) and observe write for each committed scenario, hashed and
# compared with the fixture recorded before the estimator-interface refactor (a change of
# output must come with a new fixture and its reason in the commit).
add_test(NAME output_digests
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/output_digests --slambot $<TARGET_FILE:slambot>
          --check ${CMAKE_SOURCE_DIR}/tests/data/output_digests.txt)
# The Snakemake workflow of a sharded batch, locally, against one `slambot mc` (docs/montecarlo.md).
add_test(NAME workflow_snakemake_local
  COMMAND ${CMAKE_SOURCE_DIR}/tools/workflow/test_local $<TARGET_FILE:slambot>)
# find_package(slambot) from an install tree, by an outside project (tools/package/example).
add_test(NAME package_install COMMAND ${CMAKE_SOURCE_DIR}/tools/package/test ${CMAKE_BINARY_DIR})
# The Python package (python/, docs/python.md): its unit tests, and the example of docs/examples
# reproducing docs/results.md's "Dead reckoning against MonoSLAM" table row for row.
if(SLAMBOT_PYTHON)
  add_test(NAME python_bindings
    COMMAND ${Python_EXECUTABLE} -m unittest -v tests/python/test_bindings.py
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  add_test(NAME python_example_results
    COMMAND ${Python_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/python/check_example.py ${CMAKE_BINARY_DIR}/python_example
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(python_bindings python_example_results PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SLAMBOT_SOURCE=${CMAKE_SOURCE_DIR}")
endif()
# The growth-exponent plot of benchmark files (tools/plot/bench_scaling.py, docs/plots.md).
add_test(NAME bench_scaling_plot
  COMMAND /usr/bin/python3 -m unittest -v tests/tools/test_bench_scaling.py
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# The media plugin (render/gl/media_plugin.hpp) is loaded by the verbs that need it and no other.
add_test(NAME media_plugin_loading COMMAND ${CMAKE_SOURCE_DIR}/tools/check_media_loading $<TARGET_FILE:slambot>)
# Every Catch2 test case of the default run is registered under its own name: a name that
# catch_discover_tests mangles (a ';' cuts it) would register entries that run nothing and pass.
add_test(NAME catch_test_names
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/check_test_names ${CMAKE_BINARY_DIR} $<TARGET_FILE:slambot_tests>)
