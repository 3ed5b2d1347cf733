add_executable(mjbench main.cc render_command.cc tasks_command.cc demos_command.cc)
target_link_libraries(mjbench PRIVATE mjbench_tasks mjbench_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
