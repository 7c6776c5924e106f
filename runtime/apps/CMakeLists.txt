# The `attslam` command line. Subcommands live one per file (cmd_<name>.cc) and are listed in main.cc; they form
# the top layer, attslam_apps, so tests can drive them in-process as well as through the binary.
attslam_add_layer(apps
  SOURCES
    child_process.cc
    cli.cc
    cmd_info.cc
    cmd_synth.cc
    cmd_eval.cc
    cmd_orb.cc
    cmd_ba.cc
    cmd_compare.cc
    cmd_report.cc
    cmd_run.cc
    cmd_model.cc
    cmd_model_score.cc
    cmd_saliency.cc
    compare_plan.cc
    model_files.cc
  LAYERS core eval frontend io report saliency slam synth
  PUBLIC_LIBS CLI11::CLI11
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(attslam_apps PRIVATE
  ATTSLAM_SOURCE_MODEL_DIR="${PROJECT_SOURCE_DIR}/quantized_models/salnavnet"
  ATTSLAM_VERSION="${PROJECT_VERSION}" ATTSLAM_BUILD_TYPE="$<IF:$<CONFIG:>,unknown,$<CONFIG>>")

add_executable(attslam main.cc)
target_link_libraries(attslam PRIVATE attslam_apps attslam_warnings)
target_compile_definitions(attslam PRIVATE ATTSLAM_VERSION="${PROJECT_VERSION}")
install(TARGETS attslam RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The shipped lite SalNavNet models, where DefaultModelDir() (model_files.h) looks in an installed tree.
install(FILES ${PROJECT_SOURCE_DIR}/quantized_models/salnavnet/salnavnet_lite_int8.safetensors
              ${PROJECT_SOURCE_DIR}/quantized_models/salnavnet/salnavnet_lite_f32.safetensors
        DESTINATION ${CMAKE_INSTALL_DATADIR}/attslam/salnavnet)
