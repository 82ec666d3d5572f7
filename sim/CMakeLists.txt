# damperctl simulator: the plant library, the LCM simulator, the MR characterisation and the LCM
# round-trip probe (docs/INTERFACES.md). It builds without firmware/ (the in-process SIL, which links
# both, is in sil/); the message tags of the authenticated run are auth/, shared with the firmware.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)  # Debian: nlohmann-json3-dev

set(DAMPERCTL_SIM_WARNINGS ${DAMPERCTL_WARNINGS})  # -Werror only with DAMPERCTL_WERROR (CMakePresets.json)

# Eigen is confined to plant_sim.cpp and road.cpp (slow to compile), JSON to plant_file.cpp and
# batch.cpp.
add_library(damperctl_sim STATIC
  actuator.cpp
  batch.cpp
  ground_motion.cpp
  mr_characterize.cpp
  plant_file.cpp
  plant_sim.cpp
  preview.cpp
  road.cpp
  rto.cpp
  sim_app.cpp)
target_include_directories(damperctl_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/logfmt)
target_link_libraries(damperctl_sim
  PUBLIC damperctl_msgs_c
  PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(damperctl_sim PRIVATE ${DAMPERCTL_SIM_WARNINGS})

find_package(Threads REQUIRED)
add_executable(damperctl-sim main.cpp log_writer.cpp period_log.cpp)
target_link_libraries(damperctl-sim PRIVATE damperctl_sim lcm_shared Threads::Threads damperctl_rt_posix
                      damperctl_auth)
target_compile_options(damperctl-sim PRIVATE ${DAMPERCTL_SIM_WARNINGS})

# MR damper characterisation (the device alone under an imposed stroke): CSV for plots.
add_executable(damperctl-mr-char mr_char_main.cpp)
target_link_libraries(damperctl-mr-char PRIVATE damperctl_sim)
target_compile_options(damperctl-mr-char PRIVATE ${DAMPERCTL_SIM_WARNINGS})

add_executable(damperctl-lcm-pingpong pingpong.cpp)
target_include_directories(damperctl-lcm-pingpong PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(damperctl-lcm-pingpong PRIVATE damperctl_msgs_c lcm_shared)
target_compile_options(damperctl-lcm-pingpong PRIVATE ${DAMPERCTL_SIM_WARNINGS})
