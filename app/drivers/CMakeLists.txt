# r3m_run_drivers: runs made of many stylizations, driven by the CLI (batch
# manifests, the remeshing ablation). They use the engine's public headers
# only; nothing in the engine or the viewer uses them.
add_library(r3m_run_drivers STATIC src/batch.cpp src/ablation.cpp)
r3m_target_defaults(r3m_run_drivers)
target_include_directories(r3m_run_drivers PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(r3m_run_drivers PUBLIC r3m::engine PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
