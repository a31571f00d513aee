add_executable(particles
  main.cpp
  run_command.cpp
  info_command.cpp
  export_command.cpp
  terminal.cpp
  render_command.cpp
  sweep_command.cpp
  sweep/sweep_plan.cpp
  sweep/run_record.cpp
  sweep/sweep_worker.cpp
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
target_link_libraries(particles PRIVATE particles::core particles::h5md CLI11::CLI11 fmt::fmt)
# The plot scripts of the source tree, found by a build tree anywhere (apps/plot_scripts.hpp).
target_compile_definitions(particles PRIVATE PARTICLES_SOURCE_SCRIPTS="${PROJECT_SOURCE_DIR}/scripts")
# `render` needs particles::render (OSMesa); with PARTICLES_WITH_RENDER=OFF the command is absent.
if(TARGET particles::render)
  target_link_libraries(particles PRIVATE particles::render)
  target_compile_definitions(particles PRIVATE PARTICLES_HAVE_RENDER=1)
endif()
