"""damperctl CAN host side: the DBC codec (cantools), frame transports and the CAN<->LCM bridge."""
