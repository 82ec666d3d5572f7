# CMake on its own (issue 12): a fresh build folder, configured with nothing but the lcm wheel's
# prefix (CMAKE_PREFIX_PATH), finds lcm through its lcmConfig.cmake, runs lcm-gen from CMake and
# builds the firmware SIL program and the log replay tool (C only, so it stays quick); the warning
# options do what CMakeLists.txt says. The full stand-alone build: `make check-cmake` (CI).
get_filename_component(DAMPERCTL_LCM_PREFIX "${lcm_DIR}/../../.." ABSOLUTE)
add_test(NAME cmake_standalone_configure
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/standalone.sh ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fresh
          ${DAMPERCTL_LCM_PREFIX} damperctl-fw damperctl-fw-replay)
set_tests_properties(cmake_standalone_configure PROPERTIES TIMEOUT 600 RUN_SERIAL ON)
