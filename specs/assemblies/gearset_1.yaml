name: gearset_1
scene: gearset
description: the first step of the canonical assembly
steps:
  - {skill: insert, part: gear1, target: shaft1}
