# Cortex-M4F images, cross-compiled by a nested CMake project (cross/) with arm-none-eabi-gcc:
# ExternalProject, output in ${CMAKE_BINARY_DIR}/fw_target/ (damperctl_stm32f407.{elf,bin,map},
# damperctl_mps2_pil.elf, damperctl_mps2_bench.elf). Skipped (with a note) without the toolchain;
# `scripts/setup-deps.sh` installs it.
find_program(ARM_NONE_EABI_GCC arm-none-eabi-gcc)
find_program(QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT ARM_NONE_EABI_GCC)
  message(STATUS "arm-none-eabi-gcc not found: the Cortex-M4F images (make flash) are not built")
  return()
endif()
include(ExternalProject)
set(FW_TARGET_DIR ${CMAKE_BINARY_DIR}/fw_target CACHE INTERNAL "")
ExternalProject_Add(damperctl_fw_target
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/cross
  BINARY_DIR ${FW_TARGET_DIR}
  CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/cross/arm-none-eabi.cmake
             -DFW_GEN_DIR=${FW_GEN_DIR} -DDAMPERCTL_PYTHON=${DAMPERCTL_PYTHON}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  USES_TERMINAL_BUILD ON)

set(FW_TARGET_IMAGES ${FW_TARGET_DIR}/damperctl_stm32f407.elf ${FW_TARGET_DIR}/damperctl_mps2_pil.elf
    ${FW_TARGET_DIR}/damperctl_mps2_bench.elf)
add_test(NAME fw_target_size_budget
  COMMAND ${DAMPERCTL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/size_report.py ${FW_TARGET_IMAGES})
if(QEMU_SYSTEM_ARM)
  # the PIL image under QEMU: configuration, samples -> commands, E2E rejects counted on target
  add_test(NAME fw_target_pil_smoke
    COMMAND ${DAMPERCTL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/flash/pil_smoke.py ${FW_TARGET_DIR}/damperctl_mps2_pil.elf)
  # instruction counts from the QEMU trace: every design, twice, identical
  add_test(NAME fw_target_cost_deterministic
    COMMAND ${DAMPERCTL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/target_cost.py --check-deterministic --no-accuracy
            --image ${FW_TARGET_DIR}/damperctl_mps2_bench.elf --json ${CMAKE_CURRENT_BINARY_DIR}/target_cost.json)
  # the STM32F407 image itself boots into its real-time loop (QEMU netduinoplus2, an STM32F405)
  add_test(NAME fw_target_stm32_boots
    COMMAND ${DAMPERCTL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/flash/stm32_boot.py
            ${FW_TARGET_DIR}/damperctl_stm32f407.elf)
  set_tests_properties(fw_target_pil_smoke fw_target_cost_deterministic fw_target_stm32_boots PROPERTIES TIMEOUT 120)
else()
  message(STATUS "qemu-system-arm not found: skipping the QEMU target tests")
endif()
