# Host stages, in the order data flows through them (see the README's architecture section).
# Each folder is one stage with its own library; gaitc/ is the command line over all of them.
set(GAIT_HOST_STAGES common dynamics robot motion capture retarget filter roboplus table simbus physics gaitc)
foreach(stage IN LISTS GAIT_HOST_STAGES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()
