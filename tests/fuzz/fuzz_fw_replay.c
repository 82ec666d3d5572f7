/* libFuzzer: damperctl-fw-replay's log decode (collect_event: SENSORS, COMMANDS, RUN_INFO,
 * CONTROLLER_STATUS events, strings validated before LCM decodes them) and the replay over what
 * it collected. Input: events [channel selector 1 byte][length 2 bytes big-endian][bytes]. */
#define DAMPERCTL_FW_REPLAY_NO_MAIN
#include "../../tools/damperctl_fw_replay.c"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    if (freopen("/dev/null", "w", stdout) == NULL) abort();   /* the replay's report */
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const channels[] = {"SENSORS", "COMMANDS", "RUN_INFO", "CONTROLLER_STATUS", "OTHER"};
    collected_t c;
    options_t opt;
    size_t pos = 0;
    int64_t k = 0;
    memset(&opt, 0, sizeof opt);
    opt.log_path = "fuzz.lcmlog";
    opt.tol_ulp = 4;
    opt.tol_abs = 1e-6;
    opt.max_print = 2;
    opt.stale_check = true;
    opt.quiet = true;
    collect_init(&c);
    while (pos + 3 <= size) {
        const char *ch = channels[data[pos] % 5];
        size_t n = ((size_t)data[pos + 1] << 8) | data[pos + 2];
        pos += 3;
        if (n > size - pos) n = size - pos;
        if (!collect_event(&c, opt.log_path, k++, ch, data + pos, (int32_t)n, true)) abort();
        pos += n;
    }
    if (!c.ri.present) opt.controller = (size & 1) ? "passive" : (fw_n_designs ? fw_designs[0]->name : "passive");
    (void)replay(&opt, &c);
    collect_free(&c);
    return 0;
}
