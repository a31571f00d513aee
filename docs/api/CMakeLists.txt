# The library reference: Doxygen over include/particles/ (Doxyfile.in). `cmake --build BUILD
# --target api_docs` writes BUILD/docs/api/html/index.html; the ctest test
# Docs.DoxygenPublicHeaders runs the same with warnings as errors (tests/CMakeLists.txt).
set(PARTICLES_DOXYGEN_OUT ${CMAKE_CURRENT_BINARY_DIR})
configure_file(Doxyfile.in ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile @ONLY)
find_program(DOXYGEN doxygen)
if(DOXYGEN)
  add_custom_target(api_docs COMMAND ${DOXYGEN} ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} COMMENT "Doxygen: docs/api/html/index.html" VERBATIM)
endif()
set(PARTICLES_DOXYFILE ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile PARENT_SCOPE)
