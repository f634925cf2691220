# Google Benchmark programs; each reports throughput against a baseline measured in the same run.
find_package(benchmark REQUIRED)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sim slam_frontend viz benchmark::benchmark ${OpenCV_LIBS})
  target_include_directories(${name} PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE SLAMBOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  add_dependencies(${name} slambot_media)  # loaded at run time by whatever renders or writes images
  if(name STREQUAL "bench_startup")  # spawns the slambot binary of this build
    target_compile_definitions(${name} PRIVATE SLAMBOT_BINARY="$<TARGET_FILE:slambot>")
    add_dependencies(${name} slambot)
  endif()
endforeach()
