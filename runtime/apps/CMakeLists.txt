# The `attslam` command line. Subcommands live one per file (cmd_<name>.cc) and are listed in main.cc; they
# form a small library so tests can drive them in-process as well as through the binary.
add_library(attslam_cli STATIC
  cli.cc
  cmd_info.cc
  cmd_synth.cc
  cmd_eval.cc
  cmd_orb.cc
  cmd_ba.cc
  cmd_run.cc
  cmd_model.cc
  cmd_model_score.cc
)
target_link_libraries(attslam_cli PUBLIC attslam::runtime CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json attslam_warnings)
target_compile_definitions(attslam_cli PRIVATE
  ATTSLAM_VERSION="${PROJECT_VERSION}" ATTSLAM_BUILD_TYPE="$<IF:$<CONFIG:>,unknown,$<CONFIG>>")

add_executable(attslam main.cc)
target_link_libraries(attslam PRIVATE attslam_cli attslam_warnings)
target_compile_definitions(attslam PRIVATE ATTSLAM_VERSION="${PROJECT_VERSION}")
install(TARGETS attslam RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
