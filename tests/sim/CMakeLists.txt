# Simulator tests (GoogleTest from Debian's googletest/libgtest-dev). No test times anything.
find_package(GTest REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
include(GoogleTest)

set(SIM_TEST_FIXTURES ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
# the ground-motion records the project ships (data/ground_motion/README.md)
set(DAMPERCTL_GROUND_MOTION ${CMAKE_SOURCE_DIR}/data/ground_motion)

foreach(name plant_file road integrator session devices ground rto actuator preview)
  add_executable(sim_${name}_test test_${name}.cpp)
  target_link_libraries(sim_${name}_test PRIVATE damperctl_sim GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(sim_${name}_test PRIVATE SIM_TEST_FIXTURES="${SIM_TEST_FIXTURES}"
                             DAMPERCTL_GROUND_MOTION="${DAMPERCTL_GROUND_MOTION}")
  target_compile_options(sim_${name}_test PRIVATE ${DAMPERCTL_WARNINGS})
  gtest_discover_tests(sim_${name}_test TEST_PREFIX "sim." DISCOVERY_MODE PRE_TEST)
endforeach()

# Scenario events and overrides (Eigen for the reference eigenvalues and the periodogram).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_executable(sim_scenario_test test_scenario.cpp)
target_link_libraries(sim_scenario_test PRIVATE damperctl_sim GTest::gtest_main Eigen3::Eigen)
target_compile_definitions(sim_scenario_test PRIVATE SIM_TEST_FIXTURES="${SIM_TEST_FIXTURES}")
target_compile_options(sim_scenario_test PRIVATE ${DAMPERCTL_WARNINGS})
gtest_discover_tests(sim_scenario_test TEST_PREFIX "sim." DISCOVERY_MODE PRE_TEST)

# A stand-in firmware for the lockstep protocol tests over LCM.
add_executable(sim_fake_fw fake_fw.cpp)
target_include_directories(sim_fake_fw PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../sim)
target_link_libraries(sim_fake_fw PRIVATE damperctl_msgs_c lcm_shared)
target_compile_options(sim_fake_fw PRIVATE ${DAMPERCTL_WARNINGS})

# Command line (no LCM): plant file errors exit 2 naming the key; --dump-road rows.
add_test(NAME sim_cli_plant_error
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh plant_error $<TARGET_FILE:damperctl-sim> ${SIM_TEST_FIXTURES})
add_test(NAME sim_cli_dump_road
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh dump_road $<TARGET_FILE:damperctl-sim> ${SIM_TEST_FIXTURES})
add_test(NAME sim_cli_usage
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh usage $<TARGET_FILE:damperctl-sim> ${SIM_TEST_FIXTURES})
add_test(NAME sim_cli_earthquake
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh earthquake $<TARGET_FILE:damperctl-sim> ${SIM_TEST_FIXTURES})
add_test(NAME sim_cli_mr_char
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh mr_char $<TARGET_FILE:damperctl-mr-char> ${SIM_TEST_FIXTURES})

# Lockstep protocol over LCM, in a private network namespace (skipped where none can be made).
add_test(NAME sim_lockstep_lcm
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../../scripts/netns-run sh ${CMAKE_CURRENT_SOURCE_DIR}/lockstep_test.sh
          $<TARGET_FILE:damperctl-sim> $<TARGET_FILE:sim_fake_fw> ${SIM_TEST_FIXTURES})
set_tests_properties(sim_lockstep_lcm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)

if(TARGET damperctl-sil-inproc)
  add_test(NAME sim_inproc_passive
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh inproc $<TARGET_FILE:damperctl-sil-inproc> ${SIM_TEST_FIXTURES})
endif()

# Anti-windup through the firmware core and the plant (issue 9): the generated quarter_hinf gains.
if(TARGET damperctl_fw_gen)
  add_executable(sim_antiwindup_test test_antiwindup.cpp)
  target_include_directories(sim_antiwindup_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../sim)
  target_link_libraries(sim_antiwindup_test PRIVATE damperctl_sim damperctl_fw_gen damperctl_fw_core GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(sim_antiwindup_test PRIVATE DAMPERCTL_PLANTS="${CMAKE_SOURCE_DIR}/sim/plants")
  target_compile_options(sim_antiwindup_test PRIVATE ${DAMPERCTL_WARNINGS})
  gtest_discover_tests(sim_antiwindup_test TEST_PREFIX "sim." DISCOVERY_MODE PRE_TEST)
endif()
