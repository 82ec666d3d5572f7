"""Software in the loop: scenarios, the runner, LCM I/O, RUN_INFO, metrics from logs, bench, PIL."""
