# CAN definition: can/damperctl.dbc -> C pack/unpack code, generated at build time by cantools
# (`python -m cantools generate_c_source --use-float`) into the build tree, never committed.
set(DAMPERCTL_PYTHON "${CMAKE_CURRENT_SOURCE_DIR}/../.venv/bin/python" CACHE FILEPATH
    "Python with cantools and python-can (the project's .venv)")
if(NOT EXISTS ${DAMPERCTL_PYTHON})
  message(FATAL_ERROR "${DAMPERCTL_PYTHON} missing: run `make venv` (cantools generates the CAN code)")
endif()
set(DAMPERCTL_DBC ${CMAKE_CURRENT_SOURCE_DIR}/damperctl.dbc CACHE INTERNAL "")
set(DAMPERCTL_CAN_GEN_DIR ${CMAKE_BINARY_DIR}/can/gen CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${DAMPERCTL_CAN_GEN_DIR}/damperctl.c ${DAMPERCTL_CAN_GEN_DIR}/damperctl.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${DAMPERCTL_CAN_GEN_DIR}
  COMMAND ${DAMPERCTL_PYTHON} -m cantools generate_c_source --use-float ${DAMPERCTL_DBC}
          -o ${DAMPERCTL_CAN_GEN_DIR}
  DEPENDS ${DAMPERCTL_DBC}
  COMMENT "cantools: C pack/unpack from can/damperctl.dbc"
  VERBATIM)
add_library(damperctl_can_gen STATIC ${DAMPERCTL_CAN_GEN_DIR}/damperctl.c)
target_include_directories(damperctl_can_gen PUBLIC ${DAMPERCTL_CAN_GEN_DIR})
set_target_properties(damperctl_can_gen PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  POSITION_INDEPENDENT_CODE ON)
target_compile_options(damperctl_can_gen PRIVATE ${DAMPERCTL_WARNINGS})
