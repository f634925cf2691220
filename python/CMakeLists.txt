# The Python package slambot: the compiled _slambot next to the package's Python files, in
# build/python/slambot, so that PYTHONPATH=build/python imports the build tree's module.
set(SLAMBOT_PY_DIR ${CMAKE_BINARY_DIR}/python/slambot)
pybind11_add_module(_slambot NO_EXTRAS slambot_module.cpp)  # no LTO: the static libraries are not LTO objects
target_link_libraries(_slambot PRIVATE sim)
target_include_directories(_slambot PRIVATE ${CMAKE_BINARY_DIR}/generated)
set_target_properties(_slambot PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SLAMBOT_PY_DIR})
file(GLOB SLAMBOT_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slambot/*.py)
set(SLAMBOT_PY_COPIES)
foreach(f ${SLAMBOT_PY_FILES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${SLAMBOT_PY_DIR}/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${SLAMBOT_PY_DIR}/${n}
                     DEPENDS ${f} COMMENT "python/slambot/${n}")
  list(APPEND SLAMBOT_PY_COPIES ${SLAMBOT_PY_DIR}/${n})
endforeach()
add_custom_target(slambot_python ALL DEPENDS ${SLAMBOT_PY_COPIES} _slambot)
add_dependencies(_slambot slambot_media)

# Installed where Debian's interpreter looks for a prefix's packages (/usr/local/lib/python3.X/dist-packages).
set(SLAMBOT_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "Where `cmake --install` puts the Python package slambot (relative to the prefix)")
install(TARGETS _slambot LIBRARY DESTINATION ${SLAMBOT_PYTHON_INSTALL_DIR}/slambot)
install(FILES ${SLAMBOT_PY_FILES} DESTINATION ${SLAMBOT_PYTHON_INSTALL_DIR}/slambot)
