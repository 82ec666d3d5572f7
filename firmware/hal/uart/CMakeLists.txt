# SLIP-framed CAN frames over a byte stream (the PIL image's UART link); portable, host-tested.
add_library(damperctl_fw_hal_uart STATIC slip.c uart_can_port.c)
target_include_directories(damperctl_fw_hal_uart PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(damperctl_fw_hal_uart PUBLIC damperctl_fw_hal_can)
set_target_properties(damperctl_fw_hal_uart PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(damperctl_fw_hal_uart PRIVATE
  ${DAMPERCTL_FW_WARNINGS} -pedantic -Wdouble-promotion -Wshadow -Wconversion)
