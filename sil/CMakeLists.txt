# Where plant and firmware meet: damperctl-sil-inproc, the plant loop of damperctl-sim with the
# firmware core and the generated designs linked in (no LCM transport; docs/INTERFACES.md).
add_executable(damperctl-sil-inproc inproc_main.cpp)
target_link_libraries(damperctl-sil-inproc PRIVATE damperctl_sim damperctl_fw_core damperctl_fw_gen damperctl_fw_preview_msg)
target_compile_options(damperctl-sil-inproc PRIVATE ${DAMPERCTL_WARNINGS})
