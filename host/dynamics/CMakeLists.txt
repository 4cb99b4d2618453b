# gait_dynamics: a floating-base rigid-body model (host/robot builds it from the URDF), Newton-Euler, CRBA,
# kinematics, Jacobians, centre of mass, and the contact-constrained inverse dynamics of the paper.
# The algorithms are header templates (any scalar, e.g. Eigen::AutoDiffScalar); only the support-mode
# names are compiled. It knows no file format and no robot.
add_library(gait_dynamics src/support.cpp)
add_library(gait::dynamics ALIAS gait_dynamics)
target_include_directories(gait_dynamics PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(gait_dynamics PUBLIC Eigen3::Eigen)
target_compile_features(gait_dynamics PUBLIC cxx_std_17)
target_link_libraries(gait_dynamics PRIVATE gait_host_warnings)
