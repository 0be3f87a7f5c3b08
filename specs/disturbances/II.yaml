name: II
type: II
trigger: stage_start
description: move a part that has not been used yet
displacement_m: [0.04, 0.08]
