/* ROAD_PREVIEW message -> the firmware core's preview frame (firmware/core/preview.h): the one
 * conversion the LCM HAL (hal_lcm.c) and the in-process SIL (sil/inproc_main.cpp) both use. */
#ifndef DAMPERCTL_PREVIEW_MSG_H
#define DAMPERCTL_PREVIEW_MSG_H

#include "damperctl_msgs_road_preview_t.h"
#include "preview.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Fills `frame` from a decoded message; heights outside n_tracks x n_points are 0 (nothing stale
 * can leak in). Returns 0, or -1 (frame untouched) when n_tracks or n_points is outside
 * 0..FW_PREVIEW_MAX_TRACKS resp. 0..FW_PREVIEW_MAX_POINTS. */
int fw_preview_frame_from_msg(const damperctl_msgs_road_preview_t *msg, fw_preview_frame_t *frame);

#ifdef __cplusplus
}
#endif

#endif
