# Tests of the flash build's host-testable parts (CMocka): CAN codec against cantools vectors,
# CAN HAL + loop, SLIP/UART port, Ethernet packet port, SocketCAN port with mocked socket calls. The Python/LCM end-to-end
# tests (UDP tunnel, PIL) are pytest files in this folder.
find_path(CMOCKA_INCLUDE_DIR cmocka.h)
find_library(CMOCKA_LIBRARY cmocka)
if(NOT CMOCKA_INCLUDE_DIR OR NOT CMOCKA_LIBRARY)
  message(FATAL_ERROR "CMocka not found (Debian: libcmocka-dev; `make deps` installs it)")
endif()

# test vectors encoded by cantools (Python) at build time
set(CAN_VECTORS ${CMAKE_CURRENT_BINARY_DIR}/can_vectors.txt)
add_custom_command(OUTPUT ${CAN_VECTORS}
  COMMAND ${DAMPERCTL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen_vectors.py --out ${CAN_VECTORS}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_vectors.py ${DAMPERCTL_DBC}
          ${CMAKE_CURRENT_SOURCE_DIR}/../../can/damperctl_can/codec.py
  COMMENT "cantools: CAN test vectors"
  VERBATIM)
add_custom_target(fw_can_vectors ALL DEPENDS ${CAN_VECTORS})

function(flash_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../firmware)
  target_link_libraries(${name} PRIVATE ${CMOCKA_LIBRARY})
  target_compile_options(${name} PRIVATE ${DAMPERCTL_WARNINGS})
endfunction()

flash_test(fw_can_test_codec test_fw_can.c)
target_link_libraries(fw_can_test_codec PRIVATE damperctl_fw_hal_can)
add_dependencies(fw_can_test_codec fw_can_vectors)
add_test(NAME fw_can_codec COMMAND fw_can_test_codec ${CAN_VECTORS})

flash_test(fw_can_test_loop test_fw_can_loop.c ${CMAKE_CURRENT_SOURCE_DIR}/../firmware/fixture_gains.c)
target_link_libraries(fw_can_test_loop PRIVATE damperctl_fw_hal_can)
add_test(NAME fw_can_loop COMMAND fw_can_test_loop)

flash_test(fw_can_test_uart test_fw_can_uart.c)
target_link_libraries(fw_can_test_uart PRIVATE damperctl_fw_hal_uart)
add_test(NAME fw_can_uart COMMAND fw_can_test_uart)

flash_test(fw_can_test_eth test_fw_can_eth.c)
target_link_libraries(fw_can_test_eth PRIVATE damperctl_fw_hal_eth)
add_test(NAME fw_can_eth COMMAND fw_can_test_eth)

# the SocketCAN port compiled into the test, its libc socket calls wrapped at link time
flash_test(fw_socketcan_test test_fw_socketcan.c ${CMAKE_CURRENT_SOURCE_DIR}/../../firmware/hal/socketcan/can_socket.c)
target_include_directories(fw_socketcan_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../firmware/hal/socketcan)
target_compile_options(fw_socketcan_test PRIVATE -U_FORTIFY_SOURCE)
target_link_libraries(fw_socketcan_test PRIVATE damperctl_fw_hal_can)
target_link_options(fw_socketcan_test PRIVATE
  -Wl,--wrap=socket,--wrap=ioctl,--wrap=setsockopt,--wrap=bind,--wrap=close,--wrap=ppoll,--wrap=read,--wrap=write)
add_test(NAME fw_socketcan_port COMMAND fw_socketcan_test)

# damperctl-fw-can's key file (CAN frame tags): refused before any link is opened
add_test(NAME fw_can_cli_auth_key_missing COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../firmware/cli_check.sh 2
  "--auth-key-file /nonexistent/k: cannot be opened" $<TARGET_FILE:damperctl-fw-can> --udp 1:2 --auth-key-file /nonexistent/k)
add_test(NAME fw_can_cli_auth_key_loose COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/../firmware/cli_check.sh 2
  "--auth-key-file .*README.md: (is readable or writable by group or others|is not 24 bytes)"
  $<TARGET_FILE:damperctl-fw-can> --udp 1:2 --auth-key-file ${PROJECT_SOURCE_DIR}/README.md)
