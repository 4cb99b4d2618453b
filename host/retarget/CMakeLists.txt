# gait_retarget: human stride -> robot joint trajectories — the leg-joint mapping with signs from the
# URDF axes, the stride timing, clamping to joint limits, and the periodic cubic spline (paper eqs. 19-20).
add_library(gait_retarget STATIC src/periodic_spline.cpp src/retarget.cpp)
target_include_directories(gait_retarget PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(gait_retarget PUBLIC gait_common gait_motion gait_robot PRIVATE Eigen3::Eigen gait_host_warnings)
