# Tests of the motion and retarget stages: the .mot reader, the built-in walk, the stride extraction,
# the periodic spline and the retarget onto the project's robot model.
if(DEFINED GAIT_BIOLOID_MODEL_DIR)
  set(test_model_dir "${GAIT_BIOLOID_MODEL_DIR}")
else()
  set(test_model_dir "${PROJECT_SOURCE_DIR}/models/bioloid_typea")
endif()

add_executable(test_motion
  test_mot_reader.cpp test_builtin_walk.cpp test_stride.cpp test_periodic_spline.cpp test_retarget.cpp)
target_link_libraries(test_motion PRIVATE gait_motion gait_retarget gait_robot gait_common Eigen3::Eigen
                                          GTest::gtest_main gait_host_warnings)
target_compile_definitions(test_motion PRIVATE
  GAIT_REFERENCE_DIR="${GAIT_REFERENCE_DIR}"
  GAIT_MODEL_DIR="${test_model_dir}"
  GAIT_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
include(GoogleTest)
gtest_discover_tests(test_motion)

# The committed built-in walk is what the committed script makes from the reference data: regenerate it
# into the build tree and compare byte for byte.
if(EXISTS "${GAIT_VENV_PYTHON}")
  add_test(NAME motion.builtin_walk_is_regenerated_by_its_script
           COMMAND "${CMAKE_COMMAND}"
                   "-DPYTHON=${GAIT_VENV_PYTHON}"
                   "-DSCRIPT=${PROJECT_SOURCE_DIR}/tools/make_builtin_walk.py"
                   "-DIK=${GAIT_REFERENCE_DIR}/data/opensim/subject01_walk1_ik.mot"
                   "-DGRF=${GAIT_REFERENCE_DIR}/data/opensim/subject01_walk1_grf.mot"
                   "-DCOMMITTED=${PROJECT_SOURCE_DIR}/models/reference_walk/builtin_walk.csv"
                   "-DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/builtin_walk.regenerated.csv"
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/compare_regenerated_walk.cmake")
endif()
