# gait_dynamics: the robot's rigid-body model from its URDF (urdfdom), floating-base Newton-Euler, CRBA,
# kinematics, Jacobians, centre of mass, and the contact-constrained inverse dynamics of the paper.
# The algorithms are header templates (any scalar, e.g. Eigen::AutoDiffScalar); only URDF loading and the
# Bioloid names are compiled.
add_library(gait_dynamics src/urdf_model.cpp src/biped.cpp)
add_library(gait::dynamics ALIAS gait_dynamics)
target_include_directories(gait_dynamics PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_include_directories(gait_dynamics SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(gait_dynamics PUBLIC Eigen3::Eigen PRIVATE ${urdfdom_LIBRARIES})
target_compile_features(gait_dynamics PUBLIC cxx_std_17)
target_link_libraries(gait_dynamics PRIVATE gait_host_warnings)
