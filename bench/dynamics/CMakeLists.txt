# host/dynamics benchmark (not a test) against Pinocchio's C++, which the venv's `pin` wheel ships under
# site-packages/cmeel.prefix (tools/install-deps installs it). Skipped, with a note, when the venv lacks it.
file(GLOB GAIT_PINOCCHIO_PREFIX LIST_DIRECTORIES true
     "${CMAKE_SOURCE_DIR}/.venv/lib/python3*/site-packages/cmeel.prefix")
find_library(GAIT_PINOCCHIO_LIBRARY pinocchio_default PATHS ${GAIT_PINOCCHIO_PREFIX} PATH_SUFFIXES lib NO_DEFAULT_PATH)
if(NOT GAIT_PINOCCHIO_LIBRARY)
  message(STATUS "bench_dynamics: skipped (no Pinocchio C++ in .venv; run tools/install-deps)")
  return()
endif()

add_executable(bench_dynamics bench_dynamics.cpp)
target_include_directories(bench_dynamics SYSTEM PRIVATE "${GAIT_PINOCCHIO_PREFIX}/include")
# The wheel's Pinocchio with Debian's Eigen: Boost.MPL limits and its precompiled instantiations.
target_compile_definitions(bench_dynamics PRIVATE BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
                           BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
                           "GAIT_BIOLOID_URDF=\"${GAIT_BIOLOID_URDF}\""
                           "GAIT_BIOLOID_SERVO_MAP=\"${GAIT_BIOLOID_MODEL_DIR}/servo_map.csv\"")
target_link_libraries(bench_dynamics PRIVATE gait_dynamics gait_robot "${GAIT_PINOCCHIO_LIBRARY}")
set_target_properties(bench_dynamics PROPERTIES BUILD_RPATH "${GAIT_PINOCCHIO_PREFIX}/lib")
