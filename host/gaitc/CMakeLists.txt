# gaitc: the command line over the host stages (compile, info, export, motion).
if(DEFINED GAIT_BIOLOID_MODEL_DIR)
  set(gaitc_model_dir "${GAIT_BIOLOID_MODEL_DIR}")
else()
  set(gaitc_model_dir "${PROJECT_SOURCE_DIR}/models/bioloid_typea")
endif()

add_executable(gaitc
  src/main.cpp src/arguments.cpp src/console.cpp src/inputs.cpp
  src/compile_command.cpp src/info_command.cpp src/export_command.cpp src/motion_command.cpp src/dynamics_command.cpp src/capture_summary.cpp)
target_link_libraries(gaitc PRIVATE gait_common gait_robot gait_motion gait_capture gait_retarget gait_filter gait_dynamics gait_table gait_host_warnings)
# The default robot is the project's model, found through the source tree the binary was built from.
target_compile_definitions(gaitc PRIVATE
  GAIT_DEFAULT_URDF="${gaitc_model_dir}/bioloid_typea.urdf"
  GAIT_DEFAULT_SERVO_MAP="${gaitc_model_dir}/servo_map.csv")
