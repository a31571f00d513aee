# The Python module `particles` (docs/python.md): pybind11 bindings of the libraries, built into
# BUILD/python/particles/ (PYTHONPATH=BUILD/python) and installed into the prefix's
# PARTICLES_PYTHON_INSTALL_DIR. Its pytest suite runs under ctest (Python.*) with /usr/bin/python3.
# NO_EXTRAS: none of pybind11's LTO and strip steps, which a 2-core build pays for at every link.
pybind11_add_module(particles_python MODULE NO_EXTRAS
  src/module.cpp
  src/errors.cpp
  src/scene.cpp
  src/simulation.cpp
  src/trajectory_observer.cpp
)
set(particles_python_package ${CMAKE_CURRENT_BINARY_DIR}/particles)
set_target_properties(particles_python PROPERTIES
  OUTPUT_NAME _particles
  LIBRARY_OUTPUT_DIRECTORY ${particles_python_package}
  CXX_VISIBILITY_PRESET hidden)
target_include_directories(particles_python PRIVATE src)
target_link_libraries(particles_python PRIVATE particles::h5md)
if(TARGET particles::render)
  target_sources(particles_python PRIVATE src/render.cpp)
  target_link_libraries(particles_python PRIVATE particles::render)
  target_compile_definitions(particles_python PRIVATE PARTICLES_PYTHON_RENDER=1)
endif()

# The pure-Python part beside the extension, copied at configure time (configure_file reruns
# CMake when one changes).
set(particles_python_sources __init__.py scene.py toml_text.py render.py tools.py)
foreach(file IN LISTS particles_python_sources)
  configure_file(particles/${file} ${particles_python_package}/${file} COPYONLY)
endforeach()

set(PARTICLES_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
  "where `cmake --install` puts the package, under the prefix (Debian's layout for /usr/bin/python3)")
if(BUILD_SHARED_LIBS)
  # The installed module finds the installed shared libraries wherever the prefix is.
  file(RELATIVE_PATH particles_lib_from_python /root/${PARTICLES_PYTHON_INSTALL_DIR}/particles /root/${CMAKE_INSTALL_LIBDIR})
  set_target_properties(particles_python PROPERTIES INSTALL_RPATH "$ORIGIN/${particles_lib_from_python}")
endif()
install(TARGETS particles_python LIBRARY DESTINATION ${PARTICLES_PYTHON_INSTALL_DIR}/particles)
list(TRANSFORM particles_python_sources PREPEND particles/)
install(FILES ${particles_python_sources} DESTINATION ${PARTICLES_PYTHON_INSTALL_DIR}/particles)

if(BUILD_TESTING AND NOT BUILD_SHARED_LIBS)
  # One ctest case per test file, so ctest -j spreads them; python3-pytest, numpy and h5py are
  # Debian's (scripts/setup-system.sh), hence /usr/bin/python3 by name.
  set(particles_python_env
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "PARTICLES_BINARY=$<TARGET_FILE:particles>"
    "PARTICLES_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "OMP_WAIT_POLICY=passive" "MPLBACKEND=Agg"
    "PYTHONDONTWRITEBYTECODE=1")
  file(GLOB particles_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test IN LISTS particles_python_tests)
    get_filename_component(name ${test} NAME_WE)
    string(REGEX REPLACE "^test_" "" name ${name})
    add_test(NAME Python.${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test})
    set_tests_properties(Python.${name} PROPERTIES ENVIRONMENT "${particles_python_env}" TIMEOUT 300)
  endforeach()
  add_test(NAME Install.PythonModuleMatchesParticlesRun
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/python_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
            ${CMAKE_COMMAND} ${PARTICLES_PYTHON_INSTALL_DIR})
  set_tests_properties(Install.PythonModuleMatchesParticlesRun PROPERTIES TIMEOUT 120 ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()
