add_executable(particles
  main.cpp
  bash_completion.cpp
  option_suggestions.cpp
  build_info.cpp
  run_command.cpp
  run_metrics.cpp
  progress_log.cpp
  resource_limits.cpp
  info_command.cpp
  export_command.cpp
  terminal.cpp
  render_command.cpp
  sweep_command.cpp
  sweep/sweep_plan.cpp
  sweep/run_record.cpp
  sweep/sweep_worker.cpp
  sweep/final_metrics.cpp
  sweep/child_process.cpp
  scale_command.cpp
  scale/scaling_model.cpp
  scale/scale_runner.cpp
  scale/machine_info.cpp
  accuracy/accuracy_command.cpp
  accuracy/study.cpp
  accuracy/scenarios.cpp
  accuracy/reference.cpp
  accuracy/report.cpp
)
target_include_directories(particles PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(particles PRIVATE particles::core particles::h5md CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
# The plot scripts: installed, share/particles/scripts beside the binary's bin/ (cmake/install.cmake);
# else those of the source tree, found by a build tree anywhere (apps/plot_scripts.hpp).
file(RELATIVE_PATH particles_scripts_from_bin /root/${CMAKE_INSTALL_BINDIR} /root/${CMAKE_INSTALL_DATADIR}/particles/scripts)
target_compile_definitions(particles PRIVATE PARTICLES_SOURCE_SCRIPTS="${PROJECT_SOURCE_DIR}/scripts"
  PARTICLES_INSTALLED_SCRIPTS="${particles_scripts_from_bin}")
# `render` needs particles::render (OSMesa); with PARTICLES_WITH_RENDER=OFF the command is absent.
if(TARGET particles::render)
  target_link_libraries(particles PRIVATE particles::render)
  target_compile_definitions(particles PRIVATE PARTICLES_HAVE_RENDER=1)
endif()

# The man page (help2man, from the binary's own --help) and the bash completion (the binary's
# hidden --bash-completion): built with the binary, installed by cmake/install.cmake.
find_program(HELP2MAN help2man)
if(NOT HELP2MAN)
  message(FATAL_ERROR "the man page needs help2man (Debian: help2man; scripts/setup-system.sh installs it)")
endif()
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/particles.1
  COMMAND ${CMAKE_COMMAND} -DPARTICLES=$<TARGET_FILE:particles> -DHELP2MAN=${HELP2MAN}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/particles.1 -P ${PROJECT_SOURCE_DIR}/cmake/man_page.cmake
  DEPENDS particles ${PROJECT_SOURCE_DIR}/cmake/man_page.cmake VERBATIM)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/particles.bash-completion
  COMMAND particles --bash-completion > ${CMAKE_CURRENT_BINARY_DIR}/particles.bash-completion
  DEPENDS particles)
add_custom_target(particles_docs ALL
  DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/particles.1 ${CMAKE_CURRENT_BINARY_DIR}/particles.bash-completion)
