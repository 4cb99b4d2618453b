# Robot models are data: nothing to build. This file names them for the targets that read them (added
# before host/ and tests/, which use these paths); tests/model/ checks them.
set(GAIT_BIOLOID_MODEL_DIR "${CMAKE_CURRENT_SOURCE_DIR}/bioloid_typea" CACHE INTERNAL "the Bioloid Type A model folder")
set(GAIT_BIOLOID_URDF "${GAIT_BIOLOID_MODEL_DIR}/bioloid_typea.urdf" CACHE INTERNAL "the Bioloid Type A URDF")
