# damperctl Cortex-M4F images (cross build; started by firmware/target/CMakeLists.txt as an
# ExternalProject with arm-none-eabi.cmake, output in build/cmake/fw_target/):
#   damperctl_stm32f407.elf/.bin/.map  the flash image (STM32F407VG, bxCAN)
#   damperctl_mps2_pil.elf             the same firmware on QEMU's mps2-an386 (CAN frames in Ethernet
#                                      packets, or over UART0)
#   damperctl_mps2_bench.elf           instruction-count bench of every design (QEMU)
cmake_minimum_required(VERSION 3.20)
project(damperctl_target C)

set(FW_GEN_DIR "" CACHE PATH "generated gain headers (firmware/gen)")
set(DAMPERCTL_PYTHON "" CACHE FILEPATH "Python with cantools")
set(FW_TARGET_CONTROLLER "half_passenger_hinf" CACHE STRING
    "design the STM32F407 image runs from power-up (the largest design: the budget case)")
# flash / RAM budgets: common/sections.ld (64 KiB / 16 KiB; an image may set its own flash budget,
# fw_image FLASH_BUDGET), read back from each image by tools/size_report.py
foreach(v FW_GEN_DIR DAMPERCTL_PYTHON)
  if(NOT ${v})
    message(FATAL_ERROR "${v} is not set (build through the top-level project: make flash)")
  endif()
endforeach()

get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
# the power-up design must exist (a typo would silently give a passive ECU)
file(READ ${FW_GEN_DIR}/fw_designs.c FW_DESIGNS_C)
if(NOT FW_TARGET_CONTROLLER STREQUAL "passive" AND NOT FW_DESIGNS_C MATCHES "&${FW_TARGET_CONTROLLER}_gains,")
  message(FATAL_ERROR "FW_TARGET_CONTROLLER=${FW_TARGET_CONTROLLER} is not in ${FW_GEN_DIR}/fw_designs.c")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FW_GEN_DIR}/fw_designs.c)
set(FW ${ROOT}/firmware)
set(T ${FW}/target)

# cantools: C pack/unpack from the DBC, into this build tree
set(CAN_GEN ${CMAKE_BINARY_DIR}/can/gen)
add_custom_command(
  OUTPUT ${CAN_GEN}/damperctl.c ${CAN_GEN}/damperctl.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CAN_GEN}
  COMMAND ${DAMPERCTL_PYTHON} -m cantools generate_c_source --use-float ${ROOT}/can/damperctl.dbc -o ${CAN_GEN}
  DEPENDS ${ROOT}/can/damperctl.dbc
  COMMENT "cantools: C pack/unpack from can/damperctl.dbc (target)"
  VERBATIM)

set(CPU -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_C_FLAGS_RELEASE "")
set(CMAKE_BUILD_TYPE "")
add_compile_options(${CPU} -O2 -g -ffunction-sections -fdata-sections -fno-common -Wall -Wextra -Werror)
set(STRICT -pedantic -Wdouble-promotion -Wshadow -Wconversion)

include_directories(${FW}/core ${ROOT}/auth ${FW}/hal ${FW}/hal/can ${FW}/hal/uart ${FW}/hal/eth ${T}/common ${CAN_GEN})

# portable code, strict flags (as the host build)
add_library(t_core OBJECT ${FW}/core/controller.c ${FW}/core/fw_app.c ${FW}/core/preview.c ${FW}/core/ss_controller.c
  ${FW}/core/supervisor.c ${ROOT}/auth/siphash.c ${ROOT}/auth/run_auth.c ${FW}/hal/can/fw_can.c ${FW}/hal/can/hal_can.c ${FW}/hal/can/fw_can_loop.c
  ${CAN_GEN}/damperctl.h)
# -ffp-contract=fast: a * b + c as one fused multiply-add (vfma.f32), which ISO C mode (-std=c99)
# otherwise forbids; only the rounding of each multiply-add changes (float32_rel_error in
# out/bench/target_cost.json measures the result against float64).
# -fno-tree-loop-distribute-patterns: the zeroing of 1..3 unused outputs stays a few stores, not a
# call to the byte-wise memset of mini_libc.c.
target_compile_options(t_core PRIVATE ${STRICT} -ffp-contract=fast -fno-tree-loop-distribute-patterns)
# The processor-in-the-loop image is compared with SIL bit for bit (tests/flash: the x86 host build
# rounds every multiply and add): the same core sources without contraction (-ffp-contract=off).
add_library(t_core_exact OBJECT ${FW}/core/controller.c ${FW}/core/fw_app.c ${FW}/core/preview.c ${FW}/core/ss_controller.c
  ${FW}/core/supervisor.c ${ROOT}/auth/siphash.c ${ROOT}/auth/run_auth.c ${FW}/hal/can/fw_can.c ${FW}/hal/can/hal_can.c ${FW}/hal/can/fw_can_loop.c
  ${CAN_GEN}/damperctl.h)
target_compile_options(t_core_exact PRIVATE ${STRICT} -ffp-contract=off -fno-tree-loop-distribute-patterns)
add_library(t_uart OBJECT ${FW}/hal/uart/slip.c ${FW}/hal/uart/uart_can_port.c ${CAN_GEN}/damperctl.h)
target_compile_options(t_uart PRIVATE ${STRICT})
add_library(t_eth OBJECT ${FW}/hal/eth/eth_can_port.c ${CAN_GEN}/damperctl.h)
target_compile_options(t_eth PRIVATE ${STRICT})
# generated code: the generators' style, -Wall -Wextra -Werror
add_library(t_gen OBJECT ${FW_GEN_DIR}/fw_designs.c ${CAN_GEN}/damperctl.c)
target_include_directories(t_gen PRIVATE ${FW_GEN_DIR})
# startup and libc subset: no loop idioms turned into calls to the functions being defined
add_library(t_rt OBJECT ${T}/common/startup_cm4.c ${T}/common/mini_libc.c ${T}/common/systick.c)
target_compile_options(t_rt PRIVATE -fno-tree-loop-distribute-patterns -ffreestanding)

function(fw_image name ld)
  cmake_parse_arguments(I "" "FLASH_BUDGET" "SOURCES;OBJECTS;DEFINES" ${ARGN})
  add_executable(${name} ${I_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_compile_definitions(${name} PRIVATE ${I_DEFINES})
  foreach(o ${I_OBJECTS})
    target_sources(${name} PRIVATE $<TARGET_OBJECTS:${o}>)
  endforeach()
  # the budget symbol before the script, which reads it with DEFINED()
  if(I_FLASH_BUDGET)
    target_link_options(${name} PRIVATE -Wl,--defsym,DAMPERCTL_FLASH_BUDGET=${I_FLASH_BUDGET})
  endif()
  target_link_options(${name} PRIVATE ${CPU} -nostdlib -nostartfiles -Wl,--gc-sections
    -Wl,-T,${ld} -L${T}/common -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
  target_link_libraries(${name} PRIVATE gcc)
  set_target_properties(${name} PROPERTIES LINK_DEPENDS "${ld};${T}/common/sections.ld")
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}> ${CMAKE_CURRENT_BINARY_DIR}/${name}.bin
    COMMAND ${DAMPERCTL_PYTHON} ${T}/tools/size_report.py --quiet-if-ok $<TARGET_FILE:${name}>
    VERBATIM)
endfunction()

fw_image(damperctl_stm32f407 ${T}/stm32f407/stm32f407vg.ld
  SOURCES ${T}/common/target_main.c ${T}/stm32f407/board_stm32f407.c ${T}/stm32f407/bxcan.c
          ${T}/stm32f407/vectors_stm32f407.c
  OBJECTS t_core t_gen t_rt
  DEFINES FW_TARGET_CONTROLLER="${FW_TARGET_CONTROLLER}" FW_TARGET_MODE=FW_CAN_MODE_REALTIME
  # 96 KiB (of the part's 1 MiB) since 2026-12-22: the table of every shipped design (42, with the
  # benchmark's baselines) is 78.6 KiB, and a user's first design (damperctl try) must still fit; a
  # design table per image (the car's ECU need not carry the building's controllers) is the real fix
  FLASH_BUDGET 98304)
target_include_directories(damperctl_stm32f407 PRIVATE ${T}/stm32f407)

fw_image(damperctl_mps2_pil ${T}/mps2_an386/mps2_an386.ld
  SOURCES ${T}/common/target_main.c ${T}/mps2_an386/board_mps2.c ${T}/mps2_an386/semihost.c
          ${T}/mps2_an386/vectors_mps2.c ${T}/mps2_an386/lan9118.c
  OBJECTS t_core_exact t_uart t_eth t_gen t_rt
  DEFINES FW_TARGET_CONTROLLER="passive" FW_TARGET_MODE=FW_CAN_MODE_LOCKSTEP
  # never flashed: the flash image's firmware (96 KiB budget) plus the emulator board's two frame
  # links (LAN9118 packets, UART SLIP), the core without fused multiply-add (its specialized steps
  # are ~30 % larger), semihosting: 16 KiB above the flash image (the QEMU board has 4 MiB)
  FLASH_BUDGET 114688)
target_include_directories(damperctl_mps2_pil PRIVATE ${T}/mps2_an386)

fw_image(damperctl_mps2_bench ${T}/mps2_an386/mps2_an386.ld
  SOURCES ${T}/bench/bench_main.c ${T}/mps2_an386/semihost.c ${T}/mps2_an386/vectors_mps2.c
  OBJECTS t_core t_gen t_rt
  # never flashed (QEMU only): every design and the bench's own code and tables, 16 KiB above the
  # flash image's 96 KiB
  FLASH_BUDGET 114688)
target_include_directories(damperctl_mps2_bench PRIVATE ${T}/mps2_an386)
