add_executable(mjbench main.cc render_command.cc)
target_link_libraries(mjbench PRIVATE mjbench_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
