# gaitc: the command line over the host stages (compile, info, export, motion, dynamics, import-mtn).
if(DEFINED GAIT_BIOLOID_MODEL_DIR)
  set(gaitc_model_dir "${GAIT_BIOLOID_MODEL_DIR}")
else()
  set(gaitc_model_dir "${PROJECT_SOURCE_DIR}/models/bioloid_typea")
endif()

add_executable(gaitc
  src/main.cpp src/arguments.cpp src/console.cpp src/inputs.cpp
  src/compile_command.cpp src/info_command.cpp src/export_command.cpp src/motion_command.cpp src/dynamics_command.cpp src/import_mtn_command.cpp src/capture_summary.cpp
  src/filter_report.cpp src/check_report.cpp src/check_command.cpp)
target_link_libraries(gaitc PRIVATE gait_common gait_robot gait_motion gait_capture gait_retarget gait_filter gait_dynamics gait_roboplus gait_table gait_physics gait_host_warnings)
# The default robot is the project's model, found through the source tree the binary was built from.
# The version of `gaitc --version`: the project's (top CMakeLists.txt), which gaittool reads too.
target_compile_definitions(gaitc PRIVATE GAITC_VERSION="${PROJECT_VERSION}")
target_compile_definitions(gaitc PRIVATE
  GAIT_DEFAULT_URDF="${gaitc_model_dir}/bioloid_typea.urdf"
  GAIT_DEFAULT_SERVO_MAP="${gaitc_model_dir}/servo_map.csv")
# The plots of a filter report come from tools/plot_filter_report.py, run with the project venv's Python
# (tools/install-deps makes it). At run time GAITC_PYTHON and GAITC_PLOT_SCRIPT override these.
set(GAIT_PLOT_PYTHON "${PROJECT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH
    "Python with matplotlib that gaitc runs to plot a filter report")
set(GAIT_PLOT_SCRIPT "${PROJECT_SOURCE_DIR}/tools/plot_filter_report.py" CACHE FILEPATH
    "the script that draws a filter report's PNG plots and index.html")
target_compile_definitions(gaitc PRIVATE
  GAITC_DEFAULT_PYTHON="${GAIT_PLOT_PYTHON}"
  GAITC_DEFAULT_PLOT_SCRIPT="${GAIT_PLOT_SCRIPT}")
