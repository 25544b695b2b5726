# --version text and the installed data folder, shared by both executables.
add_subdirectory(common)
# Batch manifests and the remeshing ablation, driven by the CLI.
add_subdirectory(drivers)

# textr3mesh-cli: the headless tool. One source file per subcommand.
add_executable(textr3mesh-cli
  cli/main.cpp
  cli/cli_common.cpp
  cli/cmd_info.cpp
  cli/cmd_generate.cpp
  cli/cmd_remesh.cpp
  cli/cmd_clip.cpp
  cli/cmd_fetch_model.cpp
  cli/cmd_render.cpp
  cli/cmd_stylize.cpp
  cli/cmd_ablate.cpp
  cli/cmd_evaluate.cpp
  cli/cmd_batch.cpp)
r3m_target_defaults(textr3mesh-cli)
target_link_libraries(textr3mesh-cli PRIVATE r3m_app_common r3m_run_drivers r3m::engine CLI11::CLI11 fmt::fmt)

# textr3mesh: the GLFW + Dear ImGui viewer (app/viewer).
add_subdirectory(viewer)
