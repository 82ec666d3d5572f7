"""Reports: plots, the MR/building case plots, the vehicle family report, HTML pages."""
