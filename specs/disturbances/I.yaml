name: I
type: I
trigger: approach
description: move the part of the current action while the robot approaches it
displacement_m: [0.04, 0.08]
