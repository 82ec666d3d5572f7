"""Logs after the run: integrity (check-log), golden logs and the firmware replay."""
