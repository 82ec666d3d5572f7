# Host-side LCM tools.
add_executable(damperctl-logger damperctl_logger.c)
target_link_libraries(damperctl-logger PRIVATE lcm_shared)
target_compile_options(damperctl-logger PRIVATE -Wall -Wextra -Werror)
set_target_properties(damperctl-logger PROPERTIES C_STANDARD 99)
find_package(Threads REQUIRED)
target_link_libraries(damperctl-logger PRIVATE Threads::Threads)
