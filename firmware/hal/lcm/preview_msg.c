#include "preview_msg.h"

int fw_preview_frame_from_msg(const damperctl_msgs_road_preview_t *msg, fw_preview_frame_t *frame)
{
    int i, j;
    if (msg->n_tracks < 0 || msg->n_tracks > FW_PREVIEW_MAX_TRACKS || msg->n_points < 0 ||
        msg->n_points > FW_PREVIEW_MAX_POINTS) {
        return -1;
    }
    frame->utime = msg->utime;
    frame->measured_utime = msg->measured_utime;
    frame->valid = msg->valid;
    frame->speed_mps = msg->speed_mps;
    frame->start_m = msg->start_m;
    frame->spacing_m = msg->spacing_m;
    frame->n_tracks = msg->n_tracks;
    frame->n_points = msg->n_points;
    for (i = 0; i < FW_PREVIEW_MAX_TRACKS; i++) {
        for (j = 0; j < FW_PREVIEW_MAX_POINTS; j++) {
            frame->height[i][j] =
                (i < msg->n_tracks && j < msg->n_points) ? msg->height[i][j] : 0.0f;
        }
    }
    return 0;
}
