# Firmware unit tests (CMocka) and damperctl-fw command-line tests; run with ctest.
find_path(CMOCKA_INCLUDE_DIR cmocka.h)
find_library(CMOCKA_LIBRARY cmocka)
if(NOT CMOCKA_INCLUDE_DIR OR NOT CMOCKA_LIBRARY)
  message(FATAL_ERROR "CMocka not found (Debian: libcmocka-dev; `make deps` installs it)")
endif()

add_library(fw_test_fixture STATIC fixture_gains.c)
target_link_libraries(fw_test_fixture PUBLIC damperctl_fw_core)
target_compile_options(fw_test_fixture PRIVATE ${DAMPERCTL_WARNINGS} -pedantic)

# name -> sources; every test links the core, the fixture gains and CMocka
function(fw_unit_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE fw_test_fixture damperctl_fw_core ${CMOCKA_LIBRARY})
  target_compile_options(${name} PRIVATE ${DAMPERCTL_WARNINGS})
  add_test(NAME ${name} COMMAND ${name})
endfunction()

fw_unit_test(fw_test_ss_controller test_ss_controller.c)
fw_unit_test(fw_test_controller test_controller.c)
fw_unit_test(fw_test_supervisor test_supervisor.c)
fw_unit_test(fw_test_siphash test_siphash.c)
target_link_libraries(fw_test_siphash PRIVATE damperctl_auth)
fw_unit_test(fw_test_app test_app.c)
fw_unit_test(fw_test_preview test_preview.c)
fw_unit_test(fw_test_hal_lcm test_hal_lcm.c)
fw_unit_test(fw_test_rt_posix test_rt_posix.c)
target_link_libraries(fw_test_rt_posix PRIVATE damperctl_rt_posix)
# real-time mode: SCHED_FIFO/mlockall message and the --latency-json file (private namespace for LCM)
add_test(NAME fw_realtime_latency_json
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../../scripts/netns-run sh ${CMAKE_CURRENT_SOURCE_DIR}/rt_latency_check.sh
          $<TARGET_FILE:damperctl-fw> ${CMAKE_CURRENT_BINARY_DIR}/rt_latency.json)
target_link_libraries(fw_test_hal_lcm PRIVATE damperctl_fw_hal_lcm)

# the authenticated run's tags: the host's (damperctl.sil.auth, generated at build time) against
# the firmware's, forged SENSORS through the LCM HAL
set(AUTH_VECTORS_DIR ${CMAKE_CURRENT_BINARY_DIR}/auth_vectors)
add_custom_command(OUTPUT ${AUTH_VECTORS_DIR}/auth_vectors.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AUTH_VECTORS_DIR}
  COMMAND ${DAMPERCTL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen_auth_vectors.py --out ${AUTH_VECTORS_DIR}/auth_vectors.h
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_auth_vectors.py ${PROJECT_SOURCE_DIR}/host/damperctl/sil/auth.py
          ${PROJECT_SOURCE_DIR}/host/damperctl/sil/siphash.py
  COMMENT "damperctl.sil.auth: message tag vectors"
  VERBATIM)
add_custom_target(run_auth_vectors DEPENDS ${AUTH_VECTORS_DIR}/auth_vectors.h)
fw_unit_test(fw_test_auth test_auth.c)
target_include_directories(fw_test_auth PRIVATE ${AUTH_VECTORS_DIR})
target_link_libraries(fw_test_auth PRIVATE damperctl_fw_hal_lcm)
add_dependencies(fw_test_auth run_auth_vectors)

# CLI: exit codes and messages (no LCM traffic: all exit before lcm_create).
# fw_cli_check EXPECTED_RC REGEX ARGS...: passes when rc matches and output matches REGEX.
set(FW_CLI_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.sh)
function(fw_cli_test name rc regex)
  add_test(NAME ${name} COMMAND sh ${FW_CLI_CHECK} ${rc} ${regex} $<TARGET_FILE:damperctl-fw> ${ARGN})
endfunction()
fw_cli_test(fw_cli_help 0 "usage: damperctl-fw" --help)
fw_cli_test(fw_cli_list 0 "nx=[0-9]+ ny=[0-9]+ nu=[0-9]+" --list)
fw_cli_test(fw_cli_unknown_option 2 "--bogus" --bogus --controller passive)
fw_cli_test(fw_cli_unknown_controller 2 "no_such_design" --controller no_such_design)
fw_cli_test(fw_cli_bad_mode 2 "--mode 'warp'" --controller passive --mode warp)
fw_cli_test(fw_cli_bad_status_every 2 "--status-every '-3'" --controller passive --status-every -3)
fw_cli_test(fw_cli_missing_value 2 "--lcm-url: missing value" --controller passive --lcm-url)
fw_cli_test(fw_cli_missing_controller 2 "--controller" --mode lockstep)
# the run's key file (posix/key_file.c): missing, or readable by others (a checked-in file, 0644)
fw_cli_test(fw_cli_auth_key_missing 2 "--auth-key-file '/nonexistent/k': cannot be opened"
            --controller passive --auth-key-file /nonexistent/k)
fw_cli_test(fw_cli_auth_key_loose 2 "--auth-key-file '.*README.md': (is readable or writable by group or others|is not 24 bytes)"
            --controller passive --auth-key-file ${PROJECT_SOURCE_DIR}/README.md)

# The core must stay portable: cross-compile and link it for the Cortex-M4F target
# (skipped when arm-none-eabi-gcc is not installed; `scripts/setup-deps.sh`).
find_program(ARM_NONE_EABI_GCC arm-none-eabi-gcc)
if(ARM_NONE_EABI_GCC)
  add_test(NAME fw_core_cortex_m4
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cortex_m4_check.sh ${ARM_NONE_EABI_GCC}
            ${CMAKE_CURRENT_SOURCE_DIR}/../../firmware/core ${CMAKE_CURRENT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/cortex_m4 ${CMAKE_CURRENT_SOURCE_DIR}/../../auth)
else()
  message(STATUS "arm-none-eabi-gcc not found: skipping fw_core_cortex_m4")
endif()

# Golden-log regression (issue 6): every tests/golden/*.lcmlog replays bit for bit through the current
# core and designs (damperctl-fw-replay; exit 3 = stale log: `make golden`), and an altered gain makes
# the replay fail: the first stored entry of quarter_hinf's A (row 0 of its first 2x2 block) x (1 + 1e-6),
# about 16 float32 ulps.
set(FW_GOLDEN_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../golden)
add_test(NAME fw_golden_replay
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/golden_replay.sh all $<TARGET_FILE:damperctl-fw-replay> ${FW_GOLDEN_DIR})
add_test(NAME fw_golden_altered_gain_fails
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/golden_replay.sh perturbed $<TARGET_FILE:damperctl-fw-replay>
          ${FW_GOLDEN_DIR}/quarter_hinf__hinf.lcmlog "A:0:0:*1.000001")
add_test(NAME fw_replay_cli_usage
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.sh 2 "missing LOG" $<TARGET_FILE:damperctl-fw-replay>)
