# gait_filter: the dynamics filter (paper §3.4, eq. 21) — the step problem (clamped cubic B-splines of
# the leg joints, eq. 21's cost, the contact and servo constraints at collocation points, exact AutoDiff
# gradients), its solution with NLopt's SLSQP, and the dense 1 kHz check of the played table.
add_library(gait_filter STATIC src/bspline.cpp src/step_problem.cpp src/solve.cpp src/reference.cpp
            src/stride_table.cpp src/dense_check.cpp src/filter.cpp
            src/stride_support.cpp)
target_include_directories(gait_filter PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(gait_filter PUBLIC gait_dynamics gait_retarget gait_robot Eigen3::Eigen
                      gait_shared PRIVATE gait_table NLopt::nlopt gait_host_warnings)
