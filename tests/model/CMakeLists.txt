# Robot model checks: the URDF parses with urdfdom's own checker, and its mass properties, geometry and
# servo map pass test_bioloid_model.py (standard-library Python, no venv needed).
find_program(CHECK_URDF_EXECUTABLE check_urdf REQUIRED DOC "urdfdom's URDF checker (Debian liburdfdom-tools)")

set(BIOLOID_TYPEA_DIR "${GAIT_BIOLOID_MODEL_DIR}")

add_test(NAME model.bioloid_typea.check_urdf COMMAND ${CHECK_URDF_EXECUTABLE} "${BIOLOID_TYPEA_DIR}/bioloid_typea.urdf")
add_test(NAME model.bioloid_typea.properties
         COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/test_bioloid_model.py" -v)
set_tests_properties(model.bioloid_typea.properties PROPERTIES
                     ENVIRONMENT "BIOLOID_MODEL_DIR=${BIOLOID_TYPEA_DIR};PYTHONDONTWRITEBYTECODE=1")
