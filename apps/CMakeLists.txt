add_executable(particles
  main.cpp
  run_command.cpp
  info_command.cpp
  terminal.cpp
  render_command.cpp
  sweep_command.cpp
  scale_command.cpp
)
target_include_directories(particles PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(particles PRIVATE particles::core particles::h5md CLI11::CLI11 fmt::fmt)
