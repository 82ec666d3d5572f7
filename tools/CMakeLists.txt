# Host-side LCM tools.
add_executable(damperctl-logger damperctl_logger.c)
target_link_libraries(damperctl-logger PRIVATE lcm_shared)
target_compile_options(damperctl-logger PRIVATE ${DAMPERCTL_WARNINGS})
set_target_properties(damperctl-logger PROPERTIES C_STANDARD 99)
find_package(Threads REQUIRED)
target_link_libraries(damperctl-logger PRIVATE Threads::Threads)

# Golden-log regression of the firmware core (issue 6): replays a log's SENSORS through the
# LCM HAL decoder into the core + generated designs, compares with the logged COMMANDS.
add_executable(damperctl-fw-replay damperctl_fw_replay.c)
target_link_libraries(damperctl-fw-replay PRIVATE damperctl_fw_hal_lcm damperctl_fw_posix damperctl_fw_gen damperctl_fw_core
  damperctl_msgs_c lcm_shared)
target_compile_options(damperctl-fw-replay PRIVATE ${DAMPERCTL_WARNINGS})
set_target_properties(damperctl-fw-replay PROPERTIES C_STANDARD 99)
