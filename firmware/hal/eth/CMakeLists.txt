# CAN frames in Ethernet packets (the PIL image's fast link, eth_can_port.h); portable, host-tested.
add_library(damperctl_fw_hal_eth STATIC eth_can_port.c)
target_include_directories(damperctl_fw_hal_eth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(damperctl_fw_hal_eth PUBLIC damperctl_fw_hal_can)
set_target_properties(damperctl_fw_hal_eth PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(damperctl_fw_hal_eth PRIVATE
  ${DAMPERCTL_FW_WARNINGS} -pedantic -Wdouble-promotion -Wshadow -Wconversion)
