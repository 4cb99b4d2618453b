# The tree's layering: no two modules of host/, firmware/ or shared/ include each other, directly or
# through others (standard-library Python).
add_test(NAME structure.no_include_circles
         COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/check_no_circles.py" "${PROJECT_SOURCE_DIR}")
set_tests_properties(structure.no_include_circles PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
