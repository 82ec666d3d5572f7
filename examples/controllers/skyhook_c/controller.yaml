# An out-of-tree controller (docs/CONTROLLERS.md): `damperctl try --controller examples/controllers/skyhook_c`
name: skyhook_c           # the firmware's design name (a lower-case C identifier)
plant: quarter_car        # sim/plants/quarter_car.json: measurements body_acc [m/s^2], susp_travel [m]; one force actuator
source: controller.c
ny: 2                     # checked against the plant: the sizes this file is written for
nu: 1
u_max: [3000.0]           # [N] force limit (the firmware clamps to +-u_max)
description: skyhook on an estimated body velocity (leaky integral of the body acceleration)
