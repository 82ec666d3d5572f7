# damperctl firmware: portable core, generated designs, LCM HAL, SIL executable.

# Portable core: strict C99, no LCM, no OS. The same flags are used for the
# Cortex-M4F cross build, so keep this warning-clean.
set(FW_STRICT_C_FLAGS ${DAMPERCTL_FW_WARNINGS} -pedantic -Wdouble-promotion -Wshadow -Wconversion)

add_library(damperctl_fw_core STATIC
  core/controller.c
  core/fw_app.c
  core/preview.c
  core/ss_controller.c
  core/supervisor.c)
target_include_directories(damperctl_fw_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
set_target_properties(damperctl_fw_core PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)   # -std=c99, not gnu99
target_compile_options(damperctl_fw_core PRIVATE ${FW_STRICT_C_FLAGS})
find_library(MATH_LIBRARY m)
if(MATH_LIBRARY)
  target_link_libraries(damperctl_fw_core PUBLIC ${MATH_LIBRARY})
endif()

# Designs written by `damperctl gains` (fw_designs.c + <design>_gains.h in FW_GEN_DIR).
if(NOT EXISTS ${FW_GEN_DIR}/fw_designs.c)
  message(FATAL_ERROR "${FW_GEN_DIR}/fw_designs.c is missing: run `make gains` first")
endif()
add_library(damperctl_fw_gen STATIC ${FW_GEN_DIR}/fw_designs.c)
target_include_directories(damperctl_fw_gen PRIVATE ${FW_GEN_DIR})
target_link_libraries(damperctl_fw_gen PUBLIC damperctl_fw_core)
set_target_properties(damperctl_fw_gen PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
# warnings shown but not fatal: this is generated data, its style belongs to the generator
target_compile_options(damperctl_fw_gen PRIVATE -Wall -Wextra -pedantic)

# ROAD_PREVIEW message -> preview frame: the LCM HAL's and the in-process SIL's one conversion.
add_library(damperctl_fw_preview_msg STATIC hal/lcm/preview_msg.c)
target_include_directories(damperctl_fw_preview_msg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/hal/lcm)
target_link_libraries(damperctl_fw_preview_msg PUBLIC damperctl_fw_core damperctl_msgs_c)
set_target_properties(damperctl_fw_preview_msg PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_compile_options(damperctl_fw_preview_msg PRIVATE ${DAMPERCTL_FW_WARNINGS})

# LCM HAL (Linux SIL only: POSIX + liblcm).
add_library(damperctl_fw_hal_lcm STATIC hal/lcm/hal_lcm.c)
target_include_directories(damperctl_fw_hal_lcm PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/hal ${CMAKE_CURRENT_SOURCE_DIR}/hal/lcm)
target_link_libraries(damperctl_fw_hal_lcm PUBLIC damperctl_fw_core damperctl_fw_preview_msg damperctl_auth damperctl_msgs_c lcm_shared)
target_compile_options(damperctl_fw_hal_lcm PRIVATE ${DAMPERCTL_FW_WARNINGS})

# POSIX glue shared by the Linux firmware programs (design lookup, stop signals).
add_library(damperctl_fw_posix STATIC hal/posix/fw_posix.c)
target_include_directories(damperctl_fw_posix PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/hal/posix)
target_link_libraries(damperctl_fw_posix PUBLIC damperctl_fw_core damperctl_fw_gen)
set_target_properties(damperctl_fw_posix PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_compile_options(damperctl_fw_posix PRIVATE ${DAMPERCTL_FW_WARNINGS})

# damperctl_rt_posix (SCHED_FIFO, mlockall, wake-up latency): posix/, shared with the simulator.
add_executable(damperctl-fw main_sil.c)
target_link_libraries(damperctl-fw PRIVATE damperctl_fw_hal_lcm damperctl_fw_posix damperctl_fw_gen damperctl_fw_core
                      damperctl_rt_posix)
target_compile_options(damperctl-fw PRIVATE ${DAMPERCTL_FW_WARNINGS})
