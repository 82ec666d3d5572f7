cmake_minimum_required(VERSION 3.20)
project(damperctl C CXX)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Given by the top-level Makefile (see docs/INTERFACES.md).
set(LCM_INCLUDE_DIR "" CACHE PATH "lcm headers (from the lcm wheel)")
set(LCM_LIBRARY "" CACHE FILEPATH "liblcm.so (from the lcm wheel)")
set(LCMGEN_DIR "" CACHE PATH "lcm-gen output (build/lcmgen)")
set(FW_GEN_DIR "" CACHE PATH "generated gain headers (firmware/gen)")
foreach(v LCM_INCLUDE_DIR LCM_LIBRARY LCMGEN_DIR FW_GEN_DIR)
  if(NOT ${v})
    message(FATAL_ERROR "${v} is not set: build through the top-level Makefile (make build)")
  endif()
endforeach()

# lcm-gen C bindings, encode/decode only (header-only lcm_coretypes.h, no liblcm needed).
file(GLOB LCMGEN_C_SOURCES CONFIGURE_DEPENDS ${LCMGEN_DIR}/c/*.c)
add_library(damperctl_msgs_c STATIC ${LCMGEN_C_SOURCES})
target_include_directories(damperctl_msgs_c PUBLIC ${LCMGEN_DIR}/c ${LCM_INCLUDE_DIR})
set_target_properties(damperctl_msgs_c PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(lcm_shared SHARED IMPORTED)
set_target_properties(lcm_shared PROPERTIES IMPORTED_LOCATION ${LCM_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${LCM_INCLUDE_DIR})

# Second build folder build/asan (make test, make fuzz): clang with ASan + UBSan on every host
# target (the ctest suite runs again there) and the libFuzzer harnesses of tests/fuzz.
option(DAMPERCTL_SANITIZE "ASan + UBSan on every host target, libFuzzer harnesses (clang)" OFF)
if(DAMPERCTL_SANITIZE)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DAMPERCTL_SANITIZE needs clang (libFuzzer): CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g
                      -fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=address,undefined)
endif()

enable_testing()
add_subdirectory(firmware)
add_subdirectory(sim)
add_subdirectory(tests/firmware)
add_subdirectory(tests/sim)
add_subdirectory(tools)
# flash build (issue 5): CAN definition and code generation, CAN HALs, Cortex-M4F images, their tests
add_subdirectory(can)
add_subdirectory(firmware/hal/can)
add_subdirectory(firmware/hal/uart)
add_subdirectory(firmware/hal/socketcan)
add_subdirectory(firmware/target)
add_subdirectory(tests/flash)
add_subdirectory(tests/fuzz)
