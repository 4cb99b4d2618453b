# gait_roboplus: the stock motions. Reads RoboPlus Motion (.mtn) files and plays a chain of their pages
# through a model of the stock motion engine (the DARwIn-OP Action engine's interpolation), giving goal
# positions per 8 ms tick that the table stage turns into a gait table.
add_library(gait_roboplus STATIC src/mtn.cpp src/action_engine.cpp)
target_include_directories(gait_roboplus PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(gait_roboplus PUBLIC gait_common PRIVATE gait_host_warnings)
