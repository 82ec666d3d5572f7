#define _POSIX_C_SOURCE 200809L
#include "fw_posix.h"

#include <string.h>

const fw_gains_t *fw_posix_find_design(const char *name)
{
    unsigned i;
    for (i = 0; i < fw_n_designs; i++) {
        if (strcmp(fw_designs[i]->name, name) == 0) {
            return fw_designs[i];
        }
    }
    return NULL;
}

const fw_preview_gains_t *fw_posix_find_preview(const char *design)
{
    unsigned i;
    for (i = 0; i < fw_n_previews; i++) {
        if (strcmp(fw_previews[i]->design, design) == 0) {
            return fw_previews[i];
        }
    }
    return NULL;
}

const char *fw_posix_output_kind_name(uint8_t output_kind)
{
    switch (output_kind) {
    case FW_OUTPUT_FORCE:
        return "force";
    case FW_OUTPUT_CLIPPED_VOLTAGE:
        return "clipped_voltage";
    case FW_OUTPUT_CONSTANT_VOLTAGE:
        return "constant_voltage";
    case FW_OUTPUT_MODIFIED_CLIPPED_VOLTAGE:
        return "modified_clipped_voltage";
    case FW_OUTPUT_OUT_OF_TREE:
        return "out_of_tree";
    default:
        return "invalid";
    }
}

void fw_posix_block_stop_signals(void (*handler)(int), sigset_t *wait_mask)
{
    sigset_t stop_signals;
    struct sigaction sa;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    sigprocmask(SIG_BLOCK, &stop_signals, wait_mask);
    sigdelset(wait_mask, SIGINT);
    sigdelset(wait_mask, SIGTERM);
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: interrupt the wait */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}
